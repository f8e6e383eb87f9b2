// Pieces shared by the allocation methods (DESIGN §6, "Common").
#pragma once

#include <optional>
#include <vector>

#include "planners/allocation/allocator.hpp"

namespace duet {

/// A = {j : robot j can access o}, in robot id order.
std::vector<int> accessing_robots(const AllocationState& state, int object);

/// dist(j, o): Euclidean distance from R_j to c_o.
double robot_distance(const Clutter& clutter, int robot, int object);

/// argmin over `robots` of dist(j, o); ties to the lower robot id.  Non-empty input.
int closest_robot(const Clutter& clutter, const std::vector<int>& robots, int object);

/// The plan O_R^i of every robot in the state, in robot id order (missing plans skipped).
std::vector<Plan> robot_plans(const AllocationState& state);

/// The plan in use of the online methods: fewest objects, then shortest,
/// then the lower robot id.  nullopt if no robot has a plan.
std::optional<Plan> best_plan(const AllocationState& state);

/// The first object of `plan` not yet removed, or -1.
int next_object(const Plan& plan, const ObjectSet& removed);

/// The online methods' shared skeleton: keep the plan in use, recompute it
/// at the start, after a replan and when asked; subclasses choose the robot.
class PlanFollowingAllocator : public Allocator {
 public:
  Decision decide(const AllocationState& state) final;

 protected:
  /// Choose the task for `object`, the plan's next object, given A = `robots`
  /// (possibly empty).  Return nullopt to force a plan recomputation (counted
  /// in plan_recomputations); set `recompute_after` to drop the plan after
  /// this task (GREEDY's off-plan relocation).
  virtual std::optional<Task> choose(const AllocationState& state, int object,
                                     const std::vector<int>& robots, bool& recompute_after) = 0;

 private:
  std::optional<Plan> plan_;
};

}  // namespace duet
