// Time coordination of shared steps (DESIGN §8, planners/motion/coordination):
// a hand-built step in which two arms swing through the same space, checked
// against brute force with the reference (FCL) check on a dense time grid.
#include <gtest/gtest.h>

#include <cmath>

#include "planners/motion/collision_world.hpp"
#include "planners/motion/coordination.hpp"
#include "planners/timing/time_parametrization.hpp"

namespace duet {
namespace {

// Both arms at the standby, each turned about its first joint by `turn`
// (positive: anticlockwise seen from above).  Robot 1 stands at x = -0.3 and
// robot 2 at x = +0.3, both facing into the shelf: robot 1 turned clockwise
// and robot 2 anticlockwise point their hands to the middle, in front of the shelf.
JointVector turned(const Scene& scene, int robot, double turn) {
  JointVector q = scene.robot(robot).standby;
  q[0] += turn;
  return q;
}

std::shared_ptr<const TimedPath> straight(const JointVector& a, const JointVector& b, JointLimits limits,
                                          double scaling) {
  limits.velocity_scaling = limits.acceleration_scaling = scaling;
  return stop_and_go({std::vector<double>(a.begin(), a.end()), std::vector<double>(b.begin(), b.end())},
                     path_limits(limits, 1));
}

// The independent check: the reference check between the two arms every
// millisecond of the step, arm 2 started `delay` after arm 1.
bool apart_densely(const CollisionWorld& world, const std::vector<TimedArm>& arms, double delay) {
  const double end = std::max(arms[0].trajectory->duration(), delay + arms[1].trajectory->duration());
  for (int i = 0; i * 0.001 <= end + 1e-12; ++i) {
    const double t = i * 0.001;
    const ArmPose pair[] = {{arms[0].robot, arm_at(arms[0], 0.0, t)}, {arms[1].robot, arm_at(arms[1], delay, t)}};
    if (world.contact_between(pair)) return false;
  }
  return true;
}

struct SwingStep {
  Scene scene = *scene_preset("paper-v4");  // the hand-built swings are built around its standby
  Instance instance;
  std::unique_ptr<CollisionWorld> world;
  std::vector<TimedArm> arms;
  SwingStep() {
    instance.id = "empty-but-one";
    instance.objects.push_back(Object{0, 0.4, 0.4, 0.03, 0.15});  // far from the arms
    world = std::make_unique<CollisionWorld>(scene, instance);
    // Arm 1 (first in priority) swings slowly out of the middle to its own
    // side; arm 2, at full speed, from its own side into the middle.
    const JointVector s1 = turned(scene, 1, -1.25), g1 = turned(scene, 1, 0.6);
    const JointVector s2 = turned(scene, 2, -0.6), g2 = turned(scene, 2, 1.25);
    arms = {TimedArm{1, straight(s1, g1, scene.limits, 0.25)}, TimedArm{2, straight(s2, g2, scene.limits, 1.0)}};
  }
  ArmPose pose(int k, double t, double delay = 0.0) const { return ArmPose{arms[k].robot, arm_at(arms[k], delay, t)}; }
};

// The hand-built step is what a priority plan gives: starts apart, goals
// apart, each arm's motion apart from the other at its start (arm 2's) or
// goal (arm 1's); but run together they meet.
TEST(Coordination, TheSwingStepCollidesAtZeroDelayAndIsApartSequentially) {
  const SwingStep step;
  const CollisionWorld& w = *step.world;
  const double t1 = step.arms[0].trajectory->duration(), t2 = step.arms[1].trajectory->duration();
  for (double t = 0; t <= t1; t += 0.001) {  // arm 1 moves, arm 2 at its start
    const ArmPose pair[] = {step.pose(0, t), step.pose(1, 0.0)};
    ASSERT_FALSE(w.contact_between(pair)) << "t = " << t;
  }
  for (double t = 0; t <= t2; t += 0.001) {  // arm 2 moves, arm 1 at its goal
    const ArmPose pair[] = {step.pose(0, t1), step.pose(1, t)};
    ASSERT_FALSE(w.contact_between(pair)) << "t = " << t;
  }
  EXPECT_FALSE(apart_densely(w, step.arms, 0.0)) << "the step does not collide at zero delay";
  // The sequential schedule (arm 2 starts when arm 1 has ended) is apart, by both checks.
  EXPECT_TRUE(apart_densely(w, step.arms, t1));
  const ArmsApart fast = [&](std::span<const ArmPose> a) { return w.arms_apart(a); };
  EXPECT_TRUE(apart_in_time(step.arms, {0.0, std::ceil(t1 * 1000) / 1000}, 1, fast));
}

// coordinate() finds the least delay on its 10 ms grid that keeps the arms
// apart, as brute force over the same grid with the dense reference check
// finds it; the step lasts that delay plus arm 2's duration.
TEST(Coordination, TheDelayFoundIsTheLeastOnTheGridByBruteForce) {
  const SwingStep step;
  const CollisionWorld& w = *step.world;
  const ArmsApart fast = [&](std::span<const ArmPose> a) { return w.arms_apart(a); };
  const CoordinatedSchedule s = coordinate(step.arms, fast);
  ASSERT_EQ(s.delay_s.size(), 2u);
  EXPECT_EQ(s.delay_s[0], 0.0);
  EXPECT_FALSE(s.sequential[1]);
  double least = -1;
  for (int m = 0; m * 0.01 < step.arms[0].trajectory->duration(); ++m)
    if (apart_densely(w, step.arms, m * 0.01)) {
      least = m * 0.01;
      break;
    }
  ASSERT_GT(least, 0.0) << "brute force found no delay below the sequential one";
  EXPECT_NEAR(s.delay_s[1], least, 1e-12);
  EXPECT_LT(s.delay_s[1], step.arms[0].trajectory->duration());
  EXPECT_DOUBLE_EQ(s.duration_s, std::max(step.arms[0].trajectory->duration(), s.delay_s[1] + step.arms[1].trajectory->duration()));
  EXPECT_GT(s.checks, 0);
}

// The joint check agrees with the independent one at every delay of the
// grid: the fast check at the instants coordinate() uses (no arm moving more
// than 1 cm between two) against the reference check every millisecond.
TEST(Coordination, TheJointCheckAgreesWithADenseReferenceCheck) {
  const SwingStep step;
  const CollisionWorld& w = *step.world;
  const ArmsApart fast = [&](std::span<const ArmPose> a) { return w.arms_apart(a); };
  int colliding = 0, clear = 0;
  for (int m = 0; m * 0.01 <= step.arms[0].trajectory->duration() + 0.01; ++m) {
    const bool dense = apart_densely(w, step.arms, m * 0.01);
    EXPECT_EQ(apart_in_time(step.arms, {0.0, m * 0.01}, 1, fast), dense) << "delay " << m * 0.01;
    (dense ? clear : colliding) += 1;
  }
  EXPECT_GT(colliding, 3);
  EXPECT_GT(clear, 3);
}

// Where no delay below the sequential one keeps the arms apart, the
// sequential schedule is used (rounded up to the 1 ms grid) and said so.
TEST(Coordination, FallsBackToTheSequentialScheduleWhenNoShorterDelayIsApart) {
  const SwingStep step;
  // A check that never lets both arms be away from their rest ends at once.
  const JointVector s1 = step.pose(0, 0).q, g1 = step.pose(0, 100).q, s2 = step.pose(1, 0).q;
  const ArmsApart strict = [&](std::span<const ArmPose> a) { return a[0].q == g1 || (a[0].q == s1 && a[1].q == s2); };
  const CoordinatedSchedule s = coordinate(step.arms, strict);
  const double t1 = step.arms[0].trajectory->duration();
  EXPECT_TRUE(s.sequential[1]);
  EXPECT_GE(s.delay_s[1], t1);
  EXPECT_LT(s.delay_s[1], t1 + 0.001 + 1e-12);
  EXPECT_TRUE(apart_densely(*step.world, step.arms, s.delay_s[1]));
}

// Carried objects against each other: two arms each carrying an object whose
// cylinders overlap touch, by both checks, and only the carried-carried pair does.
TEST(Coordination, CarriedObjectsOfTwoArmsTouchEachOther) {
  Scene scene = *scene_preset("paper-v4");  // the hand-built swings are built around its standby
  scene.carried_tilt_max_deg.reset();
  Instance probe_instance;
  probe_instance.id = "probe";
  probe_instance.objects.push_back(Object{0, 0.4, 0.4, 0.03, 0.15});
  const CollisionWorld probe(scene, probe_instance);
  // Both hands turned to the middle; short objects standing below each TCP,
  // wide enough to meet each other while the hands, 8 cm and more above them, do not.
  const JointVector q1 = turned(scene, 1, -0.7), q2 = turned(scene, 2, 0.7);
  const Eigen::Vector3d p1 = probe.tcp_in_world(1, q1).translation(), p2 = probe.tcp_in_world(2, q2).translation();
  const double gap = (p1 - p2).norm();
  ASSERT_GT(gap, 0.10);
  Instance inst;
  inst.id = "two";
  const double r = gap / 2 + 0.01;  // overlapping by 2 cm
  inst.objects.push_back(Object{0, p1.x(), p1.y(), r, 0.06});
  inst.objects.push_back(Object{1, p2.x(), p2.y(), r, 0.06});
  CollisionWorld world(scene, inst);
  // The objects stand with their base below each TCP: grasped as they stand.
  world.grasp(1, 0, q1);
  world.grasp(2, 1, q2);
  const ArmPose pair[] = {{1, q1}, {2, q2}};
  EXPECT_FALSE(world.arms_apart(pair));
  const Contact c = world.contact_between(pair);
  EXPECT_TRUE(c);
  EXPECT_NE(c.text.find("object 0"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("object 1"), std::string::npos) << c.text;
  EXPECT_FALSE(world.valid(pair));
  EXPECT_TRUE(world.contact(pair));
  // With robot 2's object released (an obstacle of the environment now),
  // nothing between the arms touches: the contact was the carried pair's.
  world.release(2, q2);
  EXPECT_FALSE(world.contact_between(pair)) << world.contact_between(pair).text;
  EXPECT_TRUE(world.arms_apart(pair));
}

}  // namespace
}  // namespace duet
