// IK (DESIGN §8): solutions reach their poses within 1 mm and 0.01 rad,
// stay within the joint limits, and the nearest valid one is kept.
#include <gtest/gtest.h>

#include "core/panda.hpp"
#include "core/random.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"

namespace duet {
namespace {

TEST(Ik, ReachesPosesOfRandomConfigurations) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  RandomStream rng(17);
  int solved = 0;
  for (int k = 0; k < 60; ++k) {
    JointVector q{};
    for (std::size_t i = 0; i < 7; ++i) q[i] = panda::kLower[i] + (0.1 + 0.8 * rng.uniform01()) * (panda::kUpper[i] - panda::kLower[i]);
    const Eigen::Isometry3d target = panda::base_in_world(scene.robot(1)) * panda::tcp_pose(q.data());
    const auto sol = ik.solve(1, target, scene.robot(1).standby);
    if (!sol) continue;
    ++solved;
    const auto [position, angle] = ik.error(1, target, *sol);
    EXPECT_LT(position, 1e-3);
    EXPECT_LT(angle, 0.01);
    EXPECT_TRUE(panda::within_limits(*sol));
  }
  EXPECT_GT(solved, 45);  // every pose is reachable; the fixed seeds find most
}

TEST(Ik, KeepsTheSolutionNearestTheCurrentConfiguration) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  const JointVector current = scene.robot(1).standby;
  const Eigen::Isometry3d target = standby_pose(scene, 1);
  const auto sol = ik.solve(1, target, current);
  ASSERT_TRUE(sol);
  double d = 0;
  for (std::size_t i = 0; i < 7; ++i) d += std::abs((*sol)[i] - current[i]);
  EXPECT_LT(d, 1e-6);  // the current configuration already solves it
}

TEST(Ik, RespectsTheCheck) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  const Object o{0, 0.0, 0.25, 0.03, 0.1};
  int accepted = 0;
  for (const auto& pose : grasp_candidates(scene, o, scene.robot(1).node)) {
    EXPECT_FALSE(ik.solve(1, pose, scene.robot(1).standby, [](const JointVector&) { return false; }));
    accepted += ik.solve(1, pose, scene.robot(1).standby).has_value();
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace duet
