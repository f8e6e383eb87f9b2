// The closed-form IK (core/panda_ik): every configuration it returns reaches
// the pose exactly, and it finds the configuration a pose was made from.
#include <gtest/gtest.h>

#include "core/panda.hpp"
#include "core/panda_ik.hpp"
#include "core/random.hpp"

namespace duet {
namespace {

JointVector random_configuration(RandomStream& rng) {
  JointVector q{};
  for (std::size_t i = 0; i < 7; ++i) q[i] = panda::kLower[i] + rng.uniform01() * (panda::kUpper[i] - panda::kLower[i]);
  return q;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() + (a.linear() - b.linear()).norm();
}

TEST(PandaIk, FindsTheConfigurationAPoseWasMadeFrom) {
  RandomStream rng(4242);
  int found = 0;
  constexpr int kTrials = 2000;
  for (int k = 0; k < kTrials; ++k) {
    const JointVector q = random_configuration(rng);
    const Eigen::Isometry3d tcp = panda::tcp_pose(q.data());
    const auto solutions = panda::ik_closed_form(tcp, q[6], q[0]);
    double nearest = 1e9;
    for (const JointVector& s : solutions) {
      EXPECT_LT(pose_error(panda::tcp_pose(s.data()), tcp), 1e-9) << "trial " << k;
      EXPECT_EQ(s[6], q[6]);
      double d = 0;
      for (std::size_t i = 0; i < 7; ++i) d = std::max(d, std::abs(s[i] - q[i]));
      nearest = std::min(nearest, d);
    }
    found += nearest < 1e-7;
    EXPECT_LT(nearest, 1e-7) << "trial " << k << ": the original configuration is not among " << solutions.size();
    EXPECT_LE(solutions.size(), 8u);
  }
  EXPECT_EQ(found, kTrials);
}

TEST(PandaIk, GivesUpToFourBranchesAtTheReadyPose) {
  // Franka's "ready" pose (panda.md): the pose has several branches for its q7.
  const JointVector ready{0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
  const Eigen::Isometry3d tcp = panda::tcp_pose(ready.data());
  const auto solutions = panda::ik_closed_form(tcp, ready[6]);
  int inside = 0;
  for (const JointVector& s : solutions) inside += panda::within_limits(s);
  EXPECT_GE(solutions.size(), 2u);
  EXPECT_GE(inside, 1);
  EXPECT_LE(inside, 4);
}

TEST(PandaIk, UnreachablePoseHasNoSolution) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.5, 0.0, 0.3);  // the Panda reaches about 0.855 m
  for (double q7 = -2.8; q7 <= 2.8; q7 += 0.2) EXPECT_TRUE(panda::ik_closed_form(far, q7).empty());
}

}  // namespace
}  // namespace duet
