#include "planners/motion/ik.hpp"

#include <algorithm>
#include <cmath>

#include "core/panda.hpp"
#include "core/panda_ik.hpp"

namespace duet {

IkSolver::IkSolver(const Scene& scene, IkOptions options) : options_(options) {
  for (const RobotSetup& r : scene.robots) {
    bases_.push_back(panda::base_in_world(r));
    bases_inverse_.push_back(bases_[r.id].inverse());
  }
  const double lo = panda::kLower[6] + options_.limit_margin, hi = panda::kUpper[6] - options_.limit_margin;
  const int steps = static_cast<int>(std::floor((hi - lo) / options_.q7_step + 1e-9));
  for (int k = 0; k <= steps; ++k) q7_grid_.push_back(lo + k * options_.q7_step);
  if (q7_grid_.back() < hi - 1e-12) q7_grid_.push_back(hi);
}

std::pair<double, double> IkSolver::error(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& q) const {
  const Eigen::Isometry3d tcp = bases_[robot] * panda::tcp_pose(q.data());
  const double position = (tcp.translation() - tcp_world.translation()).norm();
  const double angle = Eigen::AngleAxisd(tcp.linear().transpose() * tcp_world.linear()).angle();
  return {position, angle};
}

std::vector<IkSolution> IkSolver::solutions(int robot, std::span<const Eigen::Isometry3d> poses,
                                            const JointVector& current) const {
  const Eigen::Isometry3d& to_base = bases_inverse_[robot];
  const double m = options_.limit_margin;
  const auto inside = [m](const JointVector& q) {
    for (std::size_t i = 0; i < q.size(); ++i)
      if (!(q[i] >= panda::kLower[i] + m && q[i] <= panda::kUpper[i] - m)) return false;
    return true;
  };
  std::vector<double> q7s = q7_grid_;
  if (current[6] >= panda::kLower[6] + m && current[6] <= panda::kUpper[6] - m) q7s.push_back(current[6]);
  std::vector<IkSolution> out;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const Eigen::Isometry3d tcp = to_base * poses[p];
    for (double q7 : q7s)
      for (const JointVector& q : panda::ik_closed_form(tcp, q7, current[0])) {
        if (!inside(q)) continue;
        double d2 = 0.0;
        for (std::size_t i = 0; i < q.size(); ++i) d2 += (q[i] - current[i]) * (q[i] - current[i]);
        out.push_back(IkSolution{q, static_cast<int>(p), d2});
      }
  }
  // Deterministic order: distance, then pose, then the configuration itself.
  std::sort(out.begin(), out.end(), [](const IkSolution& a, const IkSolution& b) {
    if (a.distance2 != b.distance2) return a.distance2 < b.distance2;
    if (a.pose != b.pose) return a.pose < b.pose;
    return a.q < b.q;
  });
  return out;
}

std::optional<JointVector> IkSolver::solve(int robot, const Eigen::Isometry3d& tcp_world, const JointVector& current,
                                           const ConfigurationCheck& check) const {
  for (const IkSolution& s : solutions(robot, std::span(&tcp_world, 1), current))
    if (!check || check(s.q)) return s.q;
  return std::nullopt;
}

}  // namespace duet
