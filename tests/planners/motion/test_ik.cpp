// IK (DESIGN §8): solutions reach their poses within 1 mm and 0.01 rad,
// stay within the joint limits, and the nearest valid one is kept.
#include <gtest/gtest.h>

#include <cmath>

#include "core/panda.hpp"
#include "core/random.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"

namespace duet {
namespace {

// A random configuration inside the limits (10-90 % of each range), its q7
// moved onto the solver's grid (IkSolver: lo + k * q7_step from the lower
// limit plus the planning margin).
JointVector on_grid_configuration(RandomStream& rng, const IkSolver& ik) {
  JointVector q{};
  for (std::size_t i = 0; i < 7; ++i) q[i] = panda::kLower[i] + (0.1 + 0.8 * rng.uniform01()) * (panda::kUpper[i] - panda::kLower[i]);
  const double lo = panda::kLower[6] + ik.options().limit_margin;
  q[6] = lo + std::floor((q[6] - lo) / ik.options().q7_step) * ik.options().q7_step;
  return q;
}

double max_difference(const JointVector& a, const JointVector& b) {
  double d = 0;
  for (std::size_t i = 0; i < 7; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// Complete at the grid's resolution (DESIGN §8): the pose of any configuration
// inside the limits whose q7 is on the grid is solved, and that very
// configuration is among the solutions; every solution reaches the pose.
TEST(Ik, FindsEveryConfigurationWhoseQ7IsOnTheGrid) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  RandomStream rng(17);
  for (int k = 0; k < 60; ++k) {
    const JointVector q = on_grid_configuration(rng, ik);
    const Eigen::Isometry3d target = panda::base_in_world(scene.robot(1)) * panda::tcp_pose(q.data());
    const auto all = ik.solutions(1, std::span(&target, 1), scene.robot(1).standby);
    ASSERT_FALSE(all.empty()) << k;
    double nearest = INFINITY;
    for (const IkSolution& s : all) {
      nearest = std::min(nearest, max_difference(s.q, q));
      const auto [position, angle] = ik.error(1, target, s.q);
      EXPECT_LT(position, 1e-6) << k;
      EXPECT_LT(angle, 1e-6) << k;
      EXPECT_TRUE(panda::within_limits(s.q)) << k;
    }
    EXPECT_LT(nearest, 1e-6) << k << ": the configuration itself was not found";
  }
}

// The nearest valid solution is kept: with the current configuration a small
// step away from a known solution q, the answer is at least as near to it as q.
TEST(Ik, KeepsTheSolutionNearestTheCurrentConfiguration) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  RandomStream rng(18);
  for (int k = 0; k < 60; ++k) {
    const JointVector q = on_grid_configuration(rng, ik);
    const Eigen::Isometry3d target = panda::base_in_world(scene.robot(1)) * panda::tcp_pose(q.data());
    JointVector current = q;
    for (std::size_t i = 0; i < 7; ++i) current[i] += (rng.uniform01() - 0.5) * 0.1;
    const auto sol = ik.solve(1, target, current);
    ASSERT_TRUE(sol) << k;
    double d_sol = 0, d_q = 0;
    for (std::size_t i = 0; i < 7; ++i) {
      d_sol += ((*sol)[i] - current[i]) * ((*sol)[i] - current[i]);
      d_q += (q[i] - current[i]) * (q[i] - current[i]);
    }
    EXPECT_LE(d_sol, d_q + 1e-12) << k;
    // And a check that refuses everything near q gives a solution farther away, or none.
    const auto far = ik.solve(1, target, current, [&](const JointVector& c) { return max_difference(c, q) > 0.5; });
    if (far) {
      EXPECT_GT(max_difference(*far, q), 0.5) << k;
    }
  }
}

TEST(Ik, RespectsTheCheck) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  const Object o{0, 0.0, 0.25, 0.03, 0.1};
  int accepted = 0;
  for (const auto& pose : grasp_poses(grasp_candidates(scene, o, scene.robot(1).node))) {
    EXPECT_FALSE(ik.solve(1, pose, scene.robot(1).standby, [](const JointVector&) { return false; }));
    accepted += ik.solve(1, pose, scene.robot(1).standby).has_value();
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace duet
