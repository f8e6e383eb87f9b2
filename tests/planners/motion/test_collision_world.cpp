// The FCL collision world (DESIGN §8): shelf, objects, the other arm,
// self-collision, carried objects and the pick exemption.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "core/panda.hpp"
#include "core/random.hpp"
#include "core/sampler.hpp"
#include "planners/motion/collision_world.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"

namespace duet {
namespace {

const JointVector kReady{0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};

Instance one_object(double x, double y, double r = 0.03, double h = 0.15) {
  Instance inst;
  inst.id = "one";
  inst.objects.push_back(Object{0, x, y, r, h});
  return inst;
}

JointVector random_q(RandomStream& rng) {
  JointVector q{};
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = panda::kLower[i] + rng.uniform01() * (panda::kUpper[i] - panda::kLower[i]);
  return q;
}

TEST(CollisionWorld, ReadyPoseIsFreeOfSelfCollision) {
  const Scene scene = *scene_preset("paper");
  // Far from the shelf: put the robot 3 m back.
  Scene far = scene;
  far.robots[0].base = Vec3{0, -3, 0};
  far.robots[1].base = Vec3{3, -3, 0};
  CollisionWorld world(far, one_object(0.3, 0.3));
  const ArmPose arm{1, kReady};
  EXPECT_TRUE(world.valid(std::span(&arm, 1)));
}

// Closest distance between segments p1q1 and p2q2 (Ericson, Real-Time
// Collision Detection, 5.1.9), written here independently of the checker.
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                        const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

// Self-collision (DESIGN §8: non-adjacent links) against an independent
// capsule test: wherever two capsules of links at least three apart overlap,
// the checker reports a self-contact; where it reports one that the capsules
// do not explain, the hand's finger boxes are involved.  Far from everything,
// so that only the arm itself can collide.
TEST(CollisionWorld, SelfCollisionAgreesWithAnIndependentCapsuleTest) {
  Scene far = *scene_preset("paper");
  far.robots[0].base = Vec3{0, -3, 2};
  far.robots[1].base = Vec3{3, -3, 2};
  CollisionWorld world(far, one_object(0.3, 0.3));
  const Eigen::Isometry3d base = panda::base_in_world(far.robot(1));
  const auto& capsules = panda::capsules();
  RandomStream rng(1);
  int overlapping = 0, reported = 0, by_fingers = 0;
  const int samples = 2000;
  for (int k = 0; k < samples; ++k) {
    const ArmPose arm{1, random_q(rng)};
    const auto frames = panda::link_frames(arm.q.data());
    bool overlap = false, borderline = false;
    for (std::size_t i = 0; i < capsules.size(); ++i)
      for (std::size_t j = i + 1; j < capsules.size(); ++j) {
        if (!panda::self_collision_pair(capsules[i].link, capsules[j].link)) continue;
        const Eigen::Isometry3d fi = base * frames[static_cast<std::size_t>(capsules[i].link)];
        const Eigen::Isometry3d fj = base * frames[static_cast<std::size_t>(capsules[j].link)];
        const double gap = segment_distance(fi * capsules[i].a, fi * capsules[i].b, fj * capsules[j].a, fj * capsules[j].b) -
                           capsules[i].radius - capsules[j].radius;
        overlap = overlap || gap < 0;
        borderline = borderline || std::abs(gap) < 1e-9;
      }
    if (borderline) continue;
    const Contact c = world.contact(std::span(&arm, 1));
    overlapping += overlap;
    reported += c.kind == Contact::Kind::self;
    if (overlap) {
      EXPECT_EQ(c.kind, Contact::Kind::self) << k << ": " << c.text;
    } else if (c) {
      EXPECT_EQ(c.kind, Contact::Kind::self) << k << ": " << c.text;  // nothing else is near
      EXPECT_NE(c.text.find("hand"), std::string::npos) << k << ": " << c.text;
      ++by_fingers;
    }
  }
  // Random configurations do fold onto themselves: the test has cases.
  EXPECT_GT(overlapping, samples / 20) << overlapping;
  EXPECT_LT(by_fingers, samples / 10) << by_fingers;
}

// Robot 1 a metre in front of the shelf (no floor under its hand), its base
// lowered so that the ready pose puts the TCP (pointing down) 5 cm above z = 0.
Scene hand_scene() {
  Scene s = *scene_preset("paper");
  s.robots[0].base = Vec3{-0.3, -1.0, 0.05 - 0.4869};
  s.robots[1].base = Vec3{3.0, -1.0, 0.0};
  return s;
}

TEST(CollisionWorld, HandAroundAnObjectCollidesUnlessExempt) {
  const Scene s = hand_scene();
  CollisionWorld probe(s, one_object(0.3, 0.3));
  const Eigen::Vector3d tcp = probe.tcp_in_world(1, kReady).translation();
  ASSERT_NEAR(tcp.z(), 0.05, 1e-3);
  // A short cylinder between the fingers, its top 1 cm above the TCP.
  CollisionWorld world(s, one_object(tcp.x(), tcp.y(), 0.02, 0.06));
  const ArmPose arm{1, kReady};
  EXPECT_NE(world.first_contact(std::span(&arm, 1)).find("robot 1 hand / object 0"), std::string::npos)
      << world.first_contact(std::span(&arm, 1));
  EXPECT_EQ(world.first_contact(std::span(&arm, 1), 1, 0), "");  // the approach of a pick of object 0
  EXPECT_FALSE(world.valid(std::span(&arm, 1), 2, 0));          // another robot's exemption does not help
  ObjectSet gone;
  gone.insert(0);
  world.remove_objects(gone);
  EXPECT_TRUE(world.valid(std::span(&arm, 1)));
}

TEST(CollisionWorld, ArmsCollideWithEachOther) {
  Scene s = *scene_preset("paper");
  for (auto& r : s.robots) r.base.y = -2.0;  // away from the shelf
  CollisionWorld world(s, one_object(0.3, 0.3));
  // Both arms stretched towards each other along x (robot 1 from x = -0.3, robot 2 from +0.3).
  JointVector reach{0, M_PI / 2 - 0.2, 0, -0.1, 0, M_PI / 2, 0};
  JointVector r1 = reach, r2 = reach;
  r1[0] = -M_PI / 2;  // base x is +y in the world: turning -90 deg points it to +x
  r2[0] = M_PI / 2;
  const ArmPose apart[] = {{1, kReady}, {2, kReady}};
  EXPECT_TRUE(world.valid(apart));
  const ArmPose meeting[] = {{1, r1}, {2, r2}};
  const ArmPose alone1[] = {{1, r1}};
  const ArmPose alone2[] = {{2, r2}};
  EXPECT_EQ(world.first_contact(alone1), "");
  EXPECT_EQ(world.first_contact(alone2), "");
  EXPECT_FALSE(world.valid(meeting));
}

TEST(CollisionWorld, CarriedObjectsMoveWithTheHandAndStayWhereReleased) {
  const Scene s = hand_scene();
  CollisionWorld probe(s, one_object(0.3, 0.3));
  const Eigen::Vector3d tcp = probe.tcp_in_world(1, kReady).translation();
  CollisionWorld world(s, one_object(tcp.x(), tcp.y(), 0.03, 0.1));  // centred on the TCP
  const ArmPose at_grasp{1, kReady};
  EXPECT_FALSE(world.valid(std::span(&at_grasp, 1)));
  world.grasp(1, 0, kReady);
  EXPECT_EQ(world.carried_by(1), 0);
  EXPECT_EQ(world.first_contact(std::span(&at_grasp, 1)), "");  // only its own hand touches it
  // Swing the arm by q1: the object moves along.
  JointVector turned = kReady;
  turned[0] = 1.0;
  const ArmPose moved{1, turned};
  EXPECT_EQ(world.first_contact(std::span(&moved, 1)), "");
  world.release(1, turned);
  EXPECT_EQ(world.carried_by(1), -1);
  EXPECT_GT((world.object_pose(0).translation() - tcp).norm(), 0.1);
  // Released, it is an obstacle where it was left, and the old spot is free.
  EXPECT_NE(world.first_contact(std::span(&moved, 1)).find("object 0"), std::string::npos);
  EXPECT_TRUE(world.valid(std::span(&at_grasp, 1)));
}

// The scene's tilt bound (30 degrees in the paper preset): a carried object
// whose axis turns further from vertical is a "tilt" contact; within it, and
// in a scene without the bound, the same configurations are free.  The
// expected angle comes from the hand's rotation alone (the object was upright
// at the grasp), not from the world's grasp transform.
TEST(CollisionWorld, ACarriedObjectMayNotTiltBeyondTheScenesBound) {
  const Scene s = hand_scene();
  ASSERT_EQ(s.carried_tilt_max_deg, 30.0);
  Scene unbounded = s;
  unbounded.carried_tilt_max_deg.reset();
  CollisionWorld probe(s, one_object(0.3, 0.3));
  const Eigen::Isometry3d at_grasp = probe.tcp_in_world(1, kReady);
  const Instance held = one_object(at_grasp.translation().x(), at_grasp.translation().y(), 0.03, 0.1);
  CollisionWorld world(s, held), free_world(unbounded, held);
  world.grasp(1, 0, kReady);
  free_world.grasp(1, 0, kReady);
  int tilted = 0, upright = 0;
  for (double dq : {-1.2, -0.8, -0.54, -0.5, -0.3, 0.0, 0.3, 0.5, 0.54, 0.8, 1.2}) {
    for (std::size_t joint : {4u, 5u}) {
      JointVector q = kReady;
      q[joint] += dq;
      const Eigen::Vector3d axis = world.tcp_in_world(1, q).linear() * at_grasp.linear().transpose() * Eigen::Vector3d::UnitZ();
      const double deg = std::acos(std::clamp(axis.z(), -1.0, 1.0)) * 180.0 / M_PI;
      EXPECT_NEAR(world.carried_upright_cos(1, q), axis.z(), 1e-12);
      const ArmPose arm{1, q};
      const Contact c = world.contact(std::span(&arm, 1));
      const Contact c_free = free_world.contact(std::span(&arm, 1));
      EXPECT_NE(c_free.kind, Contact::Kind::tilt);
      if (deg > 30.0 + 1e-9) {
        EXPECT_EQ(c.kind, Contact::Kind::tilt) << "joint " << joint << " by " << dq << ": " << deg << " deg, " << c.text;
        EXPECT_EQ(c.object, 0);
        EXPECT_NE(c.text.find("tilted"), std::string::npos) << c.text;
        ++tilted;
      } else {
        EXPECT_EQ(c.kind, c_free.kind) << "joint " << joint << " by " << dq << ": " << deg << " deg, " << c.text;
        ++upright;
      }
    }
  }
  EXPECT_GE(tilted, 4);
  EXPECT_GE(upright, 4);
  const ArmPose none{1, kReady};
  world.release(1, kReady);
  EXPECT_EQ(world.carried_upright_cos(1, kReady), 1.0);  // nothing carried
  EXPECT_NE(world.contact(std::span(&none, 1)).kind, Contact::Kind::tilt);
}

TEST(CollisionWorld, ShelfWallsAreObstacles) {
  const Scene scene = *scene_preset("paper-v4");
  CollisionWorld world(scene, one_object(0.4, 0.4));
  // Arm 1 straight up: its upper links pass the shelf's floor plane? The base
  // (paper-v4's) is 0.40 m below and 0.35 m in front of the shelf; an upright
  // arm stays outside it.
  const JointVector up{0, 0, 0, -0.0698, 0, M_PI / 2, 0};
  const ArmPose a{1, up};
  EXPECT_TRUE(world.valid(std::span(&a, 1)));
  // Leaning forward (q2 = 1.2) the arm drives into the shelf front at floor height.
  JointVector lean = up;
  lean[1] = 1.2;
  const ArmPose b{1, lean};
  EXPECT_FALSE(world.valid(std::span(&b, 1)));
}

// valid() is the fast check, contact() the checker as it was; they
// must agree on every configuration, at the boundary of contact too.
// Configurations: IK solutions at grasp poses in the shelf and at the standby
// (contact is near), perturbed at four scales, and points found by bisection
// between a free and a colliding one (within 1e-9 rad of the boundary).
// Worlds: with and without the tilt bound, objects carried, wider margins,
// every kind of exemption, one arm and both in both orders.
TEST(CollisionWorld, TheFastCheckAgreesWithTheReferenceCheck) {
  struct Case {
    const char* preset;
    CollisionMargins margins;
  };
  const Case cases[] = {{"paper", {}}, {"paper-v2", {}}, {"paper-v2", {0.03, 0.02}}};
  std::size_t compared = 0, tries = 0, free = 0, boundary = 0, carried_cases = 0, releases = 0;
  RandomStream rng(14);
  const auto gauss = [&] {  // Box-Muller, enough for perturbations
    const double u = std::max(rng.uniform01(), 1e-300), v = rng.uniform01();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
  };
  for (const Case& c : cases) {
    const Scene scene = *scene_preset(c.preset);
    const Instance instance = generate_instances(scene, 20, 1, 7).instances.front();
    const IkSolver ik(scene);
    // Seeds: IK solutions at the grasp poses of the front objects and at the standby.
    // Half the seeds from each list, so that free and colliding tries both are common.
    PerRobot<std::vector<JointVector>> at_grasps, at_standby;
    PerRobot<std::vector<int>> grasped;  // the object of each grasp seed
    for (int robot = 1; robot <= 2; ++robot) {
      at_grasps.push_back({});
      at_standby.push_back({});
      grasped.push_back({});
      std::vector<int> of_pose;
      const Eigen::Isometry3d standby[] = {standby_pose(scene, robot), standby_pose(scene, robot, true)};
      for (const IkSolution& s : ik.solutions(robot, standby, kReady)) at_standby[robot].push_back(s.q);
      std::vector<Eigen::Isometry3d> poses;
      for (const Object& o : instance.objects) {
        const Vec2 from{scene.robots[static_cast<std::size_t>(robot - 1)].base.x, 0.0};
        for (const auto& g : grasp_poses(grasp_candidates(scene, o, from))) {
          poses.push_back(g);
          of_pose.push_back(o.id);
        }
      }
      for (const IkSolution& s : ik.solutions(robot, poses, kReady)) {
        at_grasps[robot].push_back(s.q);
        grasped[robot].push_back(of_pose[static_cast<std::size_t>(s.pose)]);
      }
      ASSERT_GT(at_standby[robot].size(), 10u);
      ASSERT_GT(at_grasps[robot].size(), 20u);
    }
    for (int carry = 0; carry < 3; ++carry) {  // none; robot 1 carries; both carry
      CollisionWorld world(scene, instance, c.margins);
      // Each robot grasps an object at a grasp seed that is free with it in the hand.
      std::optional<std::size_t> held2;
      const auto grasp_one = [&](int robot) -> std::optional<std::size_t> {
        for (std::size_t g = 0; g < at_grasps[robot].size(); ++g) {
          const int o = grasped[robot][g];
          if (world.carried_by(1) == o) continue;
          world.grasp(robot, o, at_grasps[robot][g]);
          const std::vector<ArmPose> at{{robot, at_grasps[robot][g]}};
          const std::vector<Exemption> lift{{robot, Exemption::kSupport}};  // it stands on the floor still
          if (world.valid(at, lift)) return g;
          world.release(robot, at_grasps[robot][g]);
        }
        return std::nullopt;  // the widest margins leave none
      };
      if (carry >= 1) grasp_one(1);
      if (carry >= 2) held2 = grasp_one(2);
      carried_cases += carry > 0;
      const auto pick = [&](int robot) {
        const auto& list = rng.uniform01() < 0.5 ? at_standby[robot] : at_grasps[robot];
        JointVector q = list[rng.uniform_index(list.size())];
        const double scale = std::array{0.0, 0.01, 0.05, 0.2, 0.6}[rng.uniform_index(5)];
        for (std::size_t j = 0; j < kJoints; ++j)
          q[j] = std::clamp(q[j] + scale * gauss(), panda::kLower[j], panda::kUpper[j]);
        return q;
      };
      // The fast answers are collected first and compared afterwards, since
      // contact() invalidates what the fast check keeps between calls; the
      // second arm often stays where it was, as a fixed arm does in a query.
      struct Asked {
        std::vector<ArmPose> arms;
        std::vector<Exemption> exempt;
        bool fast;
      };
      std::vector<Asked> asked;
      // The still arm: often at a grasp, its hand around an object that an
      // exemption may or may not allow.
      JointVector still = pick(2);
      int still_object = -1;
      const auto move_still = [&] {
        if (rng.uniform01() < 0.5) {
          still = pick(2);
          still_object = -1;
        } else {
          const std::size_t g = rng.uniform_index(at_grasps[2].size());
          still = at_grasps[2][g];
          still_object = grasped[2][g];
        }
      };
      const auto compare_all = [&] {
        for (const Asked& q : asked) {
          const Contact slow = world.contact(q.arms, q.exempt);
          ++compared;
          EXPECT_EQ(q.fast, !slow) << c.preset << " carry " << carry << ": " << slow.text;
        }
        asked.clear();
      };
      for (int trial = 0; trial < 1500; ++trial) {
        if (trial == 750 && carry == 0) {  // an object is taken out: the fast check must notice
          compare_all();
          for (std::size_t g = 0; g < at_grasps[2].size(); ++g) {
            const std::vector<ArmPose> at{{2, at_grasps[2][g]}};
            const int o = grasped[2][g];
            if (!world.valid(at, 2, o) || world.valid(at, {})) continue;  // touches o alone
            ObjectSet gone;
            gone.insert(o);
            world.remove_objects(gone);
            EXPECT_TRUE(world.valid(at, {}));
            ++releases;
            break;
          }
        }
        if (trial == 750 && carry >= 1) {  // the world changes: the fast check must notice
          compare_all();
          if (carry == 2 && held2) still = at_grasps[2][*held2];
          const std::vector<ArmPose> at{{2, still}};
          const std::vector<Exemption> lift{{2, Exemption::kSupport}};
          const bool before = world.valid(at, lift);  // what the fast check keeps of robot 2 before the change
          if (carry == 2 && held2) {
            ++releases;
            EXPECT_TRUE(before);
            world.release(2, still);  // now an obstacle in robot 2's hand
            EXPECT_FALSE(world.valid(at, lift));
          } else if (world.carried_by(1) >= 0) {
            world.release(1, at_grasps[1][1]);
          }
          asked.push_back({at, lift, world.valid(at, lift)});
        }
        if (rng.uniform01() < 0.3) move_still();
        // Robot 1, robot 2, (1, 2), (2, 1), and robot 1 at its standby beside robot 2 still.
        const int layout = static_cast<int>(rng.uniform_index(5));
        std::vector<ArmPose> arms;
        if (layout == 0 || layout == 2) arms.push_back({1, pick(1)});
        if (layout == 4) arms.push_back({1, at_standby[1][rng.uniform_index(at_standby[1].size())]});
        if (layout != 0) arms.push_back({2, layout == 1 ? pick(2) : still});
        if (layout == 3) arms.push_back({1, pick(1)});
        std::vector<Exemption> exempt;
        switch (layout == 4 ? 1 : rng.uniform_index(4)) {
          case 1:
            exempt.push_back({arms.back().robot, arms.back().robot == 2 && still_object >= 0 && rng.uniform01() < 0.5
                                                     ? still_object
                                                     : static_cast<int>(rng.uniform_index(20))});
            break;
          case 2: exempt.push_back({arms.back().robot, Exemption::kSupport}); break;
          case 3: exempt.push_back({1, 0}); exempt.push_back({2, Exemption::kSupport}); break;
          default: break;
        }
        const auto ask = [&](const std::vector<ArmPose>& at) {
          asked.push_back({at, exempt, world.valid(at, exempt)});
          return asked.back().fast;
        };
        const bool ok = ask(arms);
        ++tries;
        free += ok;
        // Bisection towards another configuration with the other answer; the
        // still arm stays.
        std::vector<ArmPose> other = arms;
        for (ArmPose& a : other)
          if (!(layout >= 2 && a.robot == 2)) a.q = layout == 4 ? at_standby[1][rng.uniform_index(at_standby[1].size())] : pick(a.robot);
        if (ask(other) == ok) continue;
        std::vector<ArmPose> mid = arms;
        double t0 = 0, t1 = 1;
        while (t1 - t0 > 1e-9) {
          const double t = (t0 + t1) / 2;
          for (std::size_t k = 0; k < mid.size(); ++k)
            for (std::size_t j = 0; j < kJoints; ++j) mid[k].q[j] = arms[k].q[j] + t * (other[k].q[j] - arms[k].q[j]);
          (ask(mid) == ok ? t0 : t1) = t;
        }
        ++boundary;
      }
      compare_all();
    }
  }
  // The comparison sees both answers, and many boundaries.
  EXPECT_GT(free, tries / 10);
  EXPECT_LT(free, tries - tries / 10);
  EXPECT_GT(boundary, 2000u);
  EXPECT_EQ(carried_cases, 6u);
  EXPECT_GE(releases, 4u);
  std::cout << compared << " configurations compared, " << free << " of " << tries << " first tries free, " << boundary
            << " boundaries bisected\n";
}

}  // namespace
}  // namespace duet
