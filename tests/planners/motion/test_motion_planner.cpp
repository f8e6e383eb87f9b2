// RRTConnect motion (DESIGN §8): every planned path, re-checked densely and
// independently (four times finer than the planner), is collision-free; the
// arms never collide in two-arm steps; the same seed gives the same path,
// whatever thread plans it.
#include <gtest/gtest.h>

#include <thread>

#include "core/panda.hpp"
#include "core/random.hpp"
#include "core/sampler.hpp"
#include "core/tgraph.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"
#include "planners/motion/motion_planner.hpp"

namespace duet {
namespace {

// Standby -> grasp of each robot's first plan object, on seeded instances.
struct PickProblem {
  Instance instance;
  int robot;
  int object;
  JointVector grasp;
};

std::vector<PickProblem> pick_problems(int count) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  std::vector<PickProblem> out;
  const InstanceSet set = generate_instances(scene, 20, count, 404);
  for (const Instance& inst : set.instances) {
    const CollisionWorld world(scene, inst);
    const Clutter clutter(inst, scene);
    for (int r = 1; r <= 2; ++r) {
      const auto plan = plan_for_robot(clutter, r, {}, {});
      if (!plan) continue;
      const int o = plan->objects.front();
      const auto check = [&](const JointVector& q) {
        const ArmPose arms[] = {{r, q}, {3 - r, scene.robot(3 - r).standby}};
        return world.valid(arms, r, o);
      };
      for (const auto& pose : grasp_candidates(scene, inst.objects[static_cast<std::size_t>(o)], scene.robot(r).node))
        if (auto q = ik.solve(r, pose, scene.robot(r).standby, check)) {
          out.push_back({inst, r, o, *q});
          break;
        }
    }
  }
  return out;
}

MotionQuery pick_query(const Scene& scene, const PickProblem& p, std::uint64_t seed) {
  MotionQuery q;
  q.robots = {p.robot};
  q.start = {scene.robot(p.robot).standby};
  q.goal = {p.grasp};
  q.fixed = {ArmPose{3 - p.robot, scene.robot(3 - p.robot).standby}};
  q.exempt = {Exemption{p.robot, p.object}};
  q.seed = seed;
  return q;
}

void expect_dense_valid(const MotionPlanner& planner, const MotionQuery& q, const MotionResult& r) {
  ASSERT_TRUE(r.success) << r.failure;
  ASSERT_GE(r.path.waypoints.size(), 2u);
  std::vector<double> start, goal;
  for (std::size_t k = 0; k < q.robots.size(); ++k) {
    start.insert(start.end(), q.start[k].begin(), q.start[k].end());
    goal.insert(goal.end(), q.goal[k].begin(), q.goal[k].end());
  }
  EXPECT_EQ(r.path.waypoints.front(), start);
  EXPECT_EQ(r.path.waypoints.back(), goal);
  for (std::size_t i = 0; i + 1 < r.path.waypoints.size(); ++i)
    EXPECT_TRUE(planner.segment_valid(q, r.path.waypoints[i], r.path.waypoints[i + 1], planner.options().resolution_m / 4))
        << "segment " << i;
}

TEST(MotionPlanner, OneArmPathsAreCollisionFreeWhenRecheckedDensely) {
  const Scene scene = *scene_preset("paper");
  const auto problems = pick_problems(12);
  ASSERT_GE(problems.size(), 15u);
  int solved = 0;
  for (const PickProblem& p : problems) {
    const CollisionWorld world(scene, p.instance);
    const MotionPlanner planner(world);
    const MotionQuery q = pick_query(scene, p, 7);
    const MotionResult r = planner.plan(q);
    if (!r.success) continue;
    ++solved;
    expect_dense_valid(planner, q, r);
  }
  EXPECT_GE(solved, static_cast<int>(problems.size()) * 8 / 10);
}

TEST(MotionPlanner, TwoArmPathsKeepTheArmsApart) {
  // Both arms move at once to their grasps (a 14-DOF query), on instances
  // where both robots have a pick.
  const Scene scene = *scene_preset("paper");
  const auto problems = pick_problems(12);
  int solved = 0, tried = 0;
  for (std::size_t i = 0; i + 1 < problems.size(); ++i) {
    const PickProblem& a = problems[i];
    const PickProblem& b = problems[i + 1];
    if (a.instance.id != b.instance.id || a.robot != 1 || b.robot != 2 || a.object == b.object) continue;
    const CollisionWorld world(scene, a.instance);
    const MotionPlanner planner(world);
    MotionQuery q;
    q.robots = {1, 2};
    q.start = {scene.robot(1).standby, scene.robot(2).standby};
    q.goal = {a.grasp, b.grasp};
    q.seed = 11;
    // Each robot's hand may touch its own target.
    q.exempt = {Exemption{1, a.object}, Exemption{2, b.object}};
    ++tried;
    const MotionResult r = planner.plan(q);
    if (!r.success) continue;
    ++solved;
    expect_dense_valid(planner, q, r);
  }
  EXPECT_GT(tried, 0);
  // The property must be checked on real paths: most of these queries solve
  // (the benchmark solves 16 of 16), so a planner that returns none fails here.
  EXPECT_GE(2 * solved, tried) << solved << " of " << tried << " two-arm queries solved";
}

TEST(MotionPlanner, SameSeedSamePathOnAnyThread) {
  const Scene scene = *scene_preset("paper");
  const auto problems = pick_problems(4);
  ASSERT_FALSE(problems.empty());
  std::vector<MotionResult> here, there(problems.size());
  for (const PickProblem& p : problems) {
    const CollisionWorld world(scene, p.instance);
    here.push_back(MotionPlanner(world).plan(pick_query(scene, p, 99)));
  }
  std::thread t([&] {
    for (std::size_t i = 0; i < problems.size(); ++i) {
      const CollisionWorld world(scene, problems[i].instance);
      there[i] = MotionPlanner(world).plan(pick_query(scene, problems[i], 99));
    }
  });
  // Meanwhile plan other queries here, so the two threads interleave.
  for (const PickProblem& p : problems) {
    const CollisionWorld world(scene, p.instance);
    MotionPlanner(world).plan(pick_query(scene, p, 5));
  }
  t.join();
  for (std::size_t i = 0; i < problems.size(); ++i) {
    EXPECT_EQ(here[i].success, there[i].success);
    EXPECT_EQ(here[i].path.waypoints, there[i].path.waypoints);
  }
}

TEST(MotionPlanner, StartOrGoalInCollisionIsReported) {
  const Scene scene = *scene_preset("paper");
  const auto problems = pick_problems(2);
  ASSERT_FALSE(problems.empty());
  const PickProblem& p = problems.front();
  const CollisionWorld world(scene, p.instance);
  const MotionPlanner planner(world);
  MotionQuery q = pick_query(scene, p, 1);
  q.exempt.clear();  // without the pick exemption the grasp touches the target
  const MotionResult r = planner.plan(q);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure, "goal in collision");
}

TEST(MotionPlanner, DisplacementBoundIsConservative) {
  // Sampled points of the arm never move farther than the bound says.
  RandomStream rng(3);
  for (int k = 0; k < 500; ++k) {
    JointVector a{}, b{};
    for (std::size_t i = 0; i < 7; ++i) {
      a[i] = panda::kLower[i] + rng.uniform01() * (panda::kUpper[i] - panda::kLower[i]);
      b[i] = a[i] + (rng.uniform01() - 0.5) * 0.2;
    }
    double dq[7];
    for (std::size_t i = 0; i < 7; ++i) dq[i] = b[i] - a[i];
    const auto fa = panda::link_frames(a.data());
    const auto fb = panda::link_frames(b.data());
    double moved = 0;
    for (std::size_t f = 0; f < fa.size(); ++f) {
      // The frame origin and points 0.1 m out along its axes (the hand's width, a held object).
      for (const Eigen::Vector3d& local : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0),
                                           Eigen::Vector3d(0, 0, 0.1)})
        moved = std::max(moved, (fa[f] * local - fb[f] * local).norm());
    }
    EXPECT_LE(moved, displacement_bound(dq));
  }
}

}  // namespace
}  // namespace duet
