// GREEDY (paper §IV-B2): the online variant of SEARCH.  The first task goes
// to the closer robot; afterwards the robot that did not do the last task,
// if it can access the next object; else the one that can; if none can, the
// closest accessible (robot, object) pair anywhere, after which the plan in
// use is recomputed.
#include "planners/allocation/common.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

class GreedyAllocator final : public PlanFollowingAllocator {
 protected:
  std::optional<Task> choose(const AllocationState& state, int object, const std::vector<int>& robots,
                             bool& recompute_after) override {
    const Clutter& clutter = *state.clutter;
    if (!robots.empty()) {
      if (state.tasks_done == 0) return Task{object, closest_robot(clutter, robots, object)};
      std::vector<int> others;  // robots that switch; with two robots, the one that is not ℓ
      for (int j : robots)
        if (j != state.last_robot) others.push_back(j);
      return Task{object, closest_robot(clutter, others.empty() ? robots : others, object)};
    }
    // No robot can access the next object: the closest accessible pair,
    // ties to the lower robot id, then the lower object id.
    std::optional<Task> best;
    double best_distance = 0.0;
    for (int j = 1; j <= state.robot_count(); ++j)
      for (int o = 0; o < clutter.object_count(); ++o) {
        if (state.removed.contains(o) || !clutter.can_access(j, o, state.removed, state.failed_of(j)))
          continue;
        const double d = robot_distance(clutter, j, o);
        if (!best || d < best_distance) {
          best = Task{o, j};
          best_distance = d;
        }
      }
    recompute_after = true;
    return best;  // nullopt if nothing is accessible at all: a recomputation decides
  }
};

}  // namespace

std::vector<ParameterSpec> greedy_parameters() { return {}; }

std::unique_ptr<Allocator> make_greedy(std::uint64_t, const ParameterValues&) { return std::make_unique<GreedyAllocator>(); }

}  // namespace duet
