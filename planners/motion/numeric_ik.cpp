#include "planners/motion/numeric_ik.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <limits>

#include "core/panda.hpp"
#include "core/random.hpp"

namespace duet {
namespace {

// Orientation residuals are the differences of the rotation matrices' columns,
// weighted so that 1 rad weighs about like 0.2 m.
constexpr double kRotationWeight = 0.2;

struct PoseResidual {
  Eigen::Vector3d position;
  Eigen::Matrix3d rotation;
  template <class T>
  bool operator()(const T* q, T* r) const {
    const panda::Transform<T> tcp = panda::tcp_pose(q);
    for (int i = 0; i < 3; ++i) r[i] = tcp.translation()(i) - T(position(i));
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) r[3 + 3 * c + i] = T(kRotationWeight) * (tcp.linear()(i, c) - T(rotation(i, c)));
    return true;
  }
};

}  // namespace

NumericIkSolver::NumericIkSolver(const Scene& scene, NumericIkOptions options) : scene_(scene), options_(options) {
  RandomStream rng(0x1D5EED);  // fixed: the same seeds on every machine
  for (int k = 0; k < options_.random_seeds; ++k) {
    JointVector q{};
    for (std::size_t i = 0; i < q.size(); ++i)
      q[i] = panda::kLower[i] + (0.1 + 0.8 * rng.uniform01()) * (panda::kUpper[i] - panda::kLower[i]);
    seeds_.push_back(q);
  }
  for (const RobotSetup& r : scene_.robots) bases_.push_back(panda::base_in_world(r));
}

std::pair<double, double> NumericIkSolver::error(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& q) const {
  const Eigen::Isometry3d tcp = bases_[robot] * panda::tcp_pose(q.data());
  const double position = (tcp.translation() - tcp_world.translation()).norm();
  const double angle = Eigen::AngleAxisd(tcp.linear().transpose() * tcp_world.linear()).angle();
  return {position, angle};
}

std::optional<JointVector> NumericIkSolver::solve_from(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& seed) const {
  const Eigen::Isometry3d target = bases_[robot].inverse() * tcp_world;
  JointVector q = seed;
  const double m = options_.limit_margin;
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = std::clamp(q[i], panda::kLower[i] + m, panda::kUpper[i] - m);
  // A seed that already reaches the pose is kept as it is: no needless motion.
  if (const auto [p0, a0] = error(robot, tcp_world, q);
      q == seed && p0 <= options_.position_tolerance && a0 <= options_.angle_tolerance)
    return q;
  ceres::Problem problem;
  auto* cost = new ceres::AutoDiffCostFunction<PoseResidual, 12, kJoints>(new PoseResidual{target.translation(), target.linear()});
  problem.AddResidualBlock(cost, nullptr, q.data());
  for (int i = 0; i < kJoints; ++i) {
    problem.SetParameterLowerBound(q.data(), i, panda::kLower[static_cast<std::size_t>(i)] + m);
    problem.SetParameterUpperBound(q.data(), i, panda::kUpper[static_cast<std::size_t>(i)] - m);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = options_.max_iterations;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const auto [position, angle] = error(robot, tcp_world, q);
  if (position > options_.position_tolerance || angle > options_.angle_tolerance || !panda::within_limits(q))
    return std::nullopt;
  return q;
}

std::optional<JointVector> NumericIkSolver::solve(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& current,
                                           const ConfigurationCheck& check) const {
  std::vector<JointVector> seeds{current, scene_.robot(robot).standby};
  seeds.insert(seeds.end(), seeds_.begin(), seeds_.end());
  std::optional<JointVector> best;
  double best_distance = std::numeric_limits<double>::infinity();
  int found = 0;
  for (const JointVector& seed : seeds) {
    const auto q = solve_from(robot, tcp_world, seed);
    if (!q || (check && !check(*q))) continue;
    double d2 = 0;
    for (std::size_t i = 0; i < q->size(); ++i) d2 += ((*q)[i] - current[i]) * ((*q)[i] - current[i]);
    if (d2 < best_distance) {
      best = q;
      best_distance = d2;
    }
    if (++found >= options_.enough_solutions) break;
  }
  return best;
}

}  // namespace duet
