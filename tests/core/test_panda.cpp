// Panda kinematics against the check values of docs/panda.md,
// and the collision model's basic facts.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include "core/panda.hpp"
#include "core/random.hpp"

namespace duet::panda {
namespace {

TEST(PandaFk, CheckValuesFromTheReference) {
  const double zero[7] = {0, 0, 0, 0, 0, 0, 0};
  const auto t0 = tcp_pose(zero);
  EXPECT_NEAR(t0.translation().x(), 0.088, 1e-4);
  EXPECT_NEAR(t0.translation().y(), 0.0, 1e-4);
  EXPECT_NEAR(t0.translation().z(), 0.8226, 1e-4);
  EXPECT_NEAR(t0.linear().col(2).z(), -1.0, 1e-9);  // TCP z axis points down
  const double ready[7] = {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
  const auto t1 = tcp_pose(ready);
  EXPECT_NEAR(t1.translation().x(), 0.3069, 1e-4);
  EXPECT_NEAR(t1.translation().y(), 0.0, 1e-4);
  EXPECT_NEAR(t1.translation().z(), 0.4869, 1e-4);
  EXPECT_NEAR(t1.linear().col(2).z(), -1.0, 1e-9);
}

TEST(PandaFk, FramesAreRigidAndReachIsBounded) {
  RandomStream rng(5);
  for (int k = 0; k < 200; ++k) {
    double q[7];
    for (int i = 0; i < 7; ++i) q[i] = kLower[static_cast<std::size_t>(i)] + rng.uniform01() * (kUpper[static_cast<std::size_t>(i)] - kLower[static_cast<std::size_t>(i)]);
    const auto frames = link_frames(q);
    for (const auto& f : frames) {
      EXPECT_NEAR((f.linear().transpose() * f.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
      EXPECT_NEAR(f.linear().determinant(), 1.0, 1e-12);
    }
    // Shoulder (frame 2) to TCP is at most the sum of the links.
    EXPECT_LE((frames[10].translation() - frames[2].translation()).norm(), 0.316 + 0.384 + 2 * 0.0825 + 0.088 + 0.107 + 0.1034);
  }
}

// The collision checks' chain (from the base, twists as column permutations)
// is the reference chain moved into the world, up to rounding.
TEST(PandaFk, WorldFramesAreTheBaseTimesTheLinkFrames) {
  RandomStream rng(11);
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    double q[7];
    for (int i = 0; i < 7; ++i) {
      const auto u = static_cast<std::size_t>(i);
      q[i] = kLower[u] - 0.2 + rng.uniform01() * (kUpper[u] - kLower[u] + 0.4);
    }
    RobotSetup robot;
    robot.base = {rng.uniform01() * 2 - 1, rng.uniform01() * 2 - 1, rng.uniform01()};
    robot.base_yaw = rng.uniform01() * 6 - 3;
    const Eigen::Isometry3d base = base_in_world(robot);
    std::array<Eigen::Isometry3d, 11> world;
    world_link_frames(base, q, world);
    const auto frames = link_frames(q);
    for (std::size_t l = 0; l < frames.size(); ++l) {
      const Eigen::Isometry3d expected = base * frames[l];
      worst = std::max(worst, (world[l].matrix() - expected.matrix()).cwiseAbs().maxCoeff());
      EXPECT_EQ(world[l].matrix().row(3), Eigen::RowVector4d(0, 0, 0, 1));
    }
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(PandaFk, JetsGiveTheSameValuesAndFiniteDifferenceDerivatives) {
  using Jet = ceres::Jet<double, 7>;
  const double q[7] = {0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.4};
  Jet qj[7];
  for (int i = 0; i < 7; ++i) qj[i] = Jet(q[i], i);
  const auto tj = tcp_pose(qj);
  const auto td = tcp_pose(q);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(tj.translation()(r).a, td.translation()(r), 1e-12);
    for (int i = 0; i < 7; ++i) {
      double qp[7], qm[7];
      std::copy(q, q + 7, qp);
      std::copy(q, q + 7, qm);
      qp[i] += 1e-6;
      qm[i] -= 1e-6;
      const double fd = (tcp_pose(qp).translation()(r) - tcp_pose(qm).translation()(r)) / 2e-6;
      EXPECT_NEAR(tj.translation()(r).v[i], fd, 1e-6);
    }
  }
}

TEST(PandaModel, LimitsAndGeometry) {
  JointVector ready{0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
  EXPECT_TRUE(within_limits(ready));
  JointVector zero{};
  EXPECT_FALSE(within_limits(zero));  // q4 = 0 is outside its range
  EXPECT_EQ(capsules().size(), 12u);
  for (const Capsule& c : capsules()) EXPECT_GT(c.radius, 0.0);
  EXPECT_EQ(finger_boxes().size(), 2u);
  EXPECT_TRUE(adjacent_links(3, 4));
  EXPECT_TRUE(adjacent_links(9, 8));
  EXPECT_TRUE(adjacent_links(9, 7));  // the hand sits on the flange of link 7
  EXPECT_FALSE(adjacent_links(9, 6));
  EXPECT_FALSE(adjacent_links(1, 5));
  EXPECT_TRUE(self_collision_pair(1, 5));
  EXPECT_FALSE(self_collision_pair(1, 3));
  EXPECT_TRUE(self_collision_pair(9, 4));
  EXPECT_FALSE(self_collision_pair(9, 6));
}

TEST(PandaModel, BaseInWorldFacesIntoTheShelf) {
  const Scene scene = *scene_preset("paper");
  const Eigen::Isometry3d base = base_in_world(scene.robot(1));
  const Eigen::Vector3d forward = base.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.y(), 1.0, 1e-12);  // the base's x axis points along +y
  EXPECT_NEAR(base.translation().x(), -0.30, 1e-12);
}

}  // namespace
}  // namespace duet::panda
