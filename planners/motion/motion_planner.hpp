// Joint-space motion planning with OMPL 1.5.2 RRTConnect (DESIGN §8) for the
// robots that move in a step: 7 or 14 DOF (7 per moving arm), the other arms
// held where they are.
//
// Determinism: each query samples from its own seeded stream (our sampler,
// not OMPL's global generator), nearest neighbours are searched linearly (no
// random pivots), the budget is an iteration count, and shortcutting is
// greedy.  Same query and seed, same path, on any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planners/motion/collision_world.hpp"

namespace duet {

struct MotionPlannerOptions {
  int max_iterations = 4000;      // RRTConnect iterations (the deterministic budget)
  double time_limit_s = 10.0;     // wall-clock ceiling, a safety net only
  double resolution_m = 0.01;     // no robot point moves more than this between checks
  int shortcut_attempts = 8;      // shortcuts tried from each kept waypoint (farthest first)
  double range = 1.0;             // RRTConnect's extension length (rad, joint-space L2); 0: OMPL's default
};

struct MotionQuery {
  std::vector<int> robots;               // the moving robots, in id order
  std::vector<JointVector> start, goal;  // per moving robot
  std::vector<ArmPose> fixed;            // arms that stay where they are
  std::vector<Exemption> exempt;         // allowed hand contacts (pick approach, place retreat)
  std::uint64_t seed = 0;
};

/// A joint path: waypoints of the moving robots, concatenated per robot
/// (robot order of the query), the first the start and the last the goal.
struct JointPath {
  std::vector<int> robots;
  std::vector<std::vector<double>> waypoints;
};

struct MotionResult {
  bool success = false;
  JointPath path;
  int iterations = 0;        // RRTConnect iterations used
  std::string failure;       // "start in collision", "goal in collision", "no path in budget"
};

/// Upper bound of how far any point of an arm (a carried object included)
/// moves when its joints move by dq: sum over joints of lever_j |dq_j|.
double displacement_bound(const double* dq);

class MotionPlanner {
 public:
  MotionPlanner(const CollisionWorld& world, MotionPlannerOptions options = {});

  MotionResult plan(const MotionQuery& query) const;

  /// Whether the straight joint-space segment from a to b (all moving robots)
  /// is collision-free when checked every `resolution_m` of robot motion.
  bool segment_valid(const MotionQuery& query, const std::vector<double>& a, const std::vector<double>& b,
                     double resolution_m) const;

  /// The query's state test (all moving coordinates), for re-checking timed trajectories.
  std::function<bool(const double*)> state_check(const MotionQuery& query) const;

  const MotionPlannerOptions& options() const { return options_; }

 private:
  const CollisionWorld& world_;
  MotionPlannerOptions options_;
};

}  // namespace duet
