#include "planners/allocation/common.hpp"

namespace duet {

std::vector<int> accessing_robots(const AllocationState& state, int object) {
  std::vector<int> robots;
  for (int j = 1; j <= state.robot_count(); ++j)
    if (state.clutter->can_access(j, object, state.removed, state.failed_of(j))) robots.push_back(j);
  return robots;
}

double robot_distance(const Clutter& clutter, int robot, int object) {
  return distance(clutter.robot_node(robot), clutter.centre(object));
}

int closest_robot(const Clutter& clutter, const std::vector<int>& robots, int object) {
  int best = robots.front();
  for (int j : robots)
    if (robot_distance(clutter, j, object) < robot_distance(clutter, best, object)) best = j;
  return best;
}

std::vector<Plan> robot_plans(const AllocationState& state) {
  std::vector<Plan> plans;
  for (int j = 1; j <= state.robot_count(); ++j)
    if (auto p = plan_for_robot(*state.clutter, j, state.removed, state.failed_of(j)))
      plans.push_back(std::move(*p));
  return plans;
}

std::optional<Plan> best_plan(const AllocationState& state) {
  std::optional<Plan> best;
  for (Plan& p : robot_plans(state)) {
    if (!best || p.objects.size() < best->objects.size() ||
        (p.objects.size() == best->objects.size() && p.length < best->length))
      best = std::move(p);
  }
  return best;
}

int next_object(const Plan& plan, const ObjectSet& removed) {
  for (int o : plan.objects)
    if (!removed.contains(o)) return o;
  return -1;
}

Decision PlanFollowingAllocator::decide(const AllocationState& state) {
  Decision decision;
  if (state.replanning) plan_.reset();
  for (int round = 0; round < 2; ++round) {
    if (!plan_ || next_object(*plan_, state.removed) < 0) plan_ = best_plan(state);
    if (!plan_) return decision;  // no robot has a plan: the run fails
    const int object = next_object(*plan_, state.removed);
    bool recompute_after = false;
    if (auto task = choose(state, object, accessing_robots(state, object), recompute_after)) {
      if (recompute_after) plan_.reset();
      decision.tasks.push_back(*task);
      return decision;
    }
    plan_.reset();
    ++decision.plan_recomputations;
  }
  return decision;  // even a fresh plan's next object is inaccessible
}

}  // namespace duet
