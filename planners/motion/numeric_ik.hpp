// Numerical inverse kinematics of one Panda (the first version's IK):
// bounded nonlinear least squares over the templated forward kinematics,
// solved with Ceres from several deterministic seeds; the valid solution
// nearest the current configuration is kept.  The complete IK is
// planners/motion/ik; this one serves local solves that must follow the
// arm's branch continuously (straight lifts) and cross-checks.
#pragma once

#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <vector>

#include "core/robots.hpp"
#include "core/scene.hpp"
#include "planners/motion/ik.hpp"  // ConfigurationCheck

namespace duet {

struct NumericIkOptions {
  int random_seeds = 40;             // fixed pseudo-random seeds after the given ones
  double position_tolerance = 1e-3;  // m
  double angle_tolerance = 0.01;     // rad
  int max_iterations = 20;            // converged solves take about 8; stuck ones are cut short
  int enough_solutions = 3;          // stop after this many acceptable solutions
  double limit_margin = 0.0;         // rad kept from every joint limit
};


class NumericIkSolver {
 public:
  explicit NumericIkSolver(const Scene& scene, NumericIkOptions options = {});

  /// One local solve from `seed`: a joint-limited configuration whose TCP is
  /// at `tcp_world` within the tolerances, or nullopt.
  std::optional<JointVector> solve_from(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& seed) const;

  /// Solves from `current`, the standby configuration and the fixed seeds, in
  /// that order, until `enough_solutions` pass `check`; returns the one
  /// nearest to `current` (Euclidean in joint space; ties to the earlier seed).
  std::optional<JointVector> solve(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& current,
                                   const ConfigurationCheck& check = {}) const;

  /// Position (m) and angle (rad) error of configuration q for the target.
  std::pair<double, double> error(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& q) const;

 private:
  Scene scene_;
  NumericIkOptions options_;
  std::vector<JointVector> seeds_;
  PerRobot<Eigen::Isometry3d> bases_;
};

}  // namespace duet
