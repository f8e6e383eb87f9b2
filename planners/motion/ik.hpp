// Complete inverse kinematics of one Panda (DESIGN §8): the closed form of
// core/panda_ik swept over a grid of q7, every branch inside the joint
// limits kept, ordered by distance to the current configuration.  Complete at
// the grid's resolution: an empty answer means no configuration with q7 on
// the grid reaches the pose inside the limits, not that a seed missed one.
// The solutions are exact (the closed form; no numerical refinement needed),
// so a grasp's tool centre point is where the grasp pose says.
#pragma once

#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "core/robots.hpp"
#include "core/panda.hpp"
#include "core/scene.hpp"

namespace duet {

struct IkOptions {
  double q7_step = 0.05;  // rad: the q7 grid spacing over its range (plus the current q7)
  // rad kept from every joint limit (the standby keeps panda::kStandbyLimitMargin)
  double limit_margin = panda::kPlanningLimitMargin;
};

/// One solution: the configuration, and which of the poses it reaches.
struct IkSolution {
  JointVector q{};
  int pose = 0;
  double distance2 = 0.0;  // squared joint-space distance to the current configuration
};

/// A solution check (collision test); true = acceptable.
using ConfigurationCheck = std::function<bool(const JointVector&)>;

class IkSolver {
 public:
  explicit IkSolver(const Scene& scene, IkOptions options = {});

  /// Every solution inside the limits for any of `poses` (world frame), on
  /// the q7 grid and at the current q7, nearest to `current` first (ties: the
  /// earlier pose, then the smaller q7).
  std::vector<IkSolution> solutions(int robot, std::span<const Eigen::Isometry3d> poses, const JointVector& current) const;

  /// The nearest solution that passes `check`, or nullopt.
  std::optional<JointVector> solve(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& current,
                                   const ConfigurationCheck& check = {}) const;

  /// Position (m) and angle (rad) error of configuration q for the target.
  std::pair<double, double> error(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& q) const;

  const IkOptions& options() const { return options_; }

 private:
  IkOptions options_;
  PerRobot<Eigen::Isometry3d> bases_inverse_;
  PerRobot<Eigen::Isometry3d> bases_;
  std::vector<double> q7_grid_;
};

}  // namespace duet
