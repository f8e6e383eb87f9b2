// The T-graph predicate (DESIGN §5) on tangent, collinear and degenerate
// cases, and the graph, access and plan rules on hand-built scenes; the hand
// rule's boundary cases, its plans against an exhaustive enumeration, and its
// scene keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <tuple>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "core/tgraph.hpp"

namespace duet {
namespace {

// Thresholds with exact binary values: 0.75^2 = 0.5625.
constexpr double kT2 = 0.5625;

TEST(SegmentBlocked, TangentIsNotBlocked) {
  // Distance exactly 0.75 from the segment's interior: not strictly closer.
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {2, 0.75}, kT2));
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {2, -0.75}, kT2));
  // One ulp closer is blocked; one ulp farther is not.
  EXPECT_TRUE(segment_blocked({0, 0}, {4, 0}, {2, std::nextafter(0.75, 0.0)}, kT2));
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {2, std::nextafter(0.75, 1.0)}, kT2));
}

TEST(SegmentBlocked, CollinearBeyondTheEndUsesTheEndpoint) {
  // On the segment's line, 0.75 past the end: the endpoint distance is the tangent case.
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {4.75, 0}, kT2));
  EXPECT_TRUE(segment_blocked({0, 0}, {4, 0}, {std::nextafter(4.75, 0.0), 0}, kT2));
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {-0.75, 0}, kT2));
  // Collinear inside the segment: distance 0.
  EXPECT_TRUE(segment_blocked({0, 0}, {4, 0}, {1, 0}, kT2));
  // Far away on the line.
  EXPECT_FALSE(segment_blocked({0, 0}, {4, 0}, {9, 0}, kT2));
}

TEST(SegmentBlocked, ZeroLengthSegmentIsAPoint) {
  EXPECT_FALSE(segment_blocked({1, 1}, {1, 1}, {1.75, 1}, kT2));
  EXPECT_TRUE(segment_blocked({1, 1}, {1, 1}, {std::nextafter(1.75, 0.0), 1}, kT2));
  EXPECT_TRUE(segment_blocked({1, 1}, {1, 1}, {1, 1}, kT2));
  // Zero threshold: nothing is strictly closer than 0.
  EXPECT_FALSE(segment_blocked({1, 1}, {1, 1}, {1, 1}, 0.0));
}

// Exact reference for lattice points (coordinates k / 1024): with integer
// coordinates X = 1024 x, "blocked" is cross^2 / |ab|^2 < t, i.e.
// CROSS^2 < t * AB2 * 2^20 with CROSS = 2^20 cross and AB2 = 2^20 |ab|^2,
// evaluated in 128-bit integers from t's exact mantissa and exponent.
__extension__ typedef unsigned __int128 u128;
bool exact_lattice_blocked(std::int64_t cross, std::int64_t ab2, double t) {
  int e = 0;
  const double f = std::frexp(t, &e);  // t = f * 2^e, f in [0.5, 1)
  const auto mant = static_cast<u128>(std::ldexp(f, 53));  // t = mant * 2^(e-53)
  const u128 lhs = static_cast<u128>(cross * cross);
  const u128 rhs = mant * static_cast<u128>(ab2);
  const int shift = e - 53 + 20;  // CROSS^2 < mant * AB2 * 2^shift
  if (shift >= 0) return lhs < (rhs << shift);
  return (lhs << -shift) < rhs;
}

TEST(SegmentBlocked, AgreesWithExactArithmeticOneUlpFromTangent) {
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::int64_t AX = i * 37 % 1000, AY = i * 91 % 1000, BX = i * 53 % 1000, BY = i * 17 % 1000;
    const std::int64_t CX = i * 71 % 1000, CY = i * 29 % 1000;
    const std::int64_t ABX = BX - AX, ABY = BY - AY, ACX = CX - AX, ACY = CY - AY;
    const std::int64_t AB2 = ABX * ABX + ABY * ABY, DOT = ACX * ABX + ACY * ABY;
    const std::int64_t CROSS = ACX * ABY - ACY * ABX;
    if (AB2 == 0 || DOT <= 0 || DOT >= AB2 || CROSS == 0) continue;  // interior projections only
    const double d2 = static_cast<double>(CROSS * CROSS) / static_cast<double>(AB2) / (1024.0 * 1024.0);
    const Vec2 a{AX / 1024.0, AY / 1024.0}, b{BX / 1024.0, BY / 1024.0}, c{CX / 1024.0, CY / 1024.0};
    for (double t : {std::nextafter(d2, 0.0), d2, std::nextafter(d2, 1.0)})
      EXPECT_EQ(segment_blocked(a, b, c, t), exact_lattice_blocked(CROSS, AB2, t)) << i << " t=" << t;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

// A hand-made scene: robot nodes at (-0.3, -0.05) and (0.3, -0.05).
Scene small_scene() {
  Scene s = *scene_preset("paper-v1");
  s.tgraph = TGraphParams{0.04, 0.0};
  return s;
}

Scene hand_scene() {
  Scene s = *scene_preset("paper-v1");
  s.tgraph.rule = TGraphRule::hand;  // h = 0.055, L = 0.05, t_f = 0.02, c = 0.005, m = 0.005
  return s;
}

Instance make_instance(std::vector<Object> objects, int target) {
  Instance inst;
  inst.id = "hand";
  inst.target = target;
  for (std::size_t i = 0; i < objects.size(); ++i) objects[i].id = static_cast<int>(i);
  inst.objects = std::move(objects);
  return inst;
}

// The disc rule's threshold (DESIGN §5) is (r_k + r_g + m)^2 summed in IEEE
// double as written, left to right, then squared, and compared strictly.
// With r_k = 0.0333, r_g = 0.055, m = 0.005: (r_k + r_g) + m is the double
// just above 0.0933, r_k + (r_g + m) is 0.0933 itself.  An object at exactly
// the double 0.0933 from the edge R1 (-0.3, 0) -> b (0.3, 0) has squared
// distance 0.0933^2 (exactly, the edge lying on y = 0), below the first
// threshold squared and not below the second: blocked only if the sum runs
// left to right (worked out with exact rationals).  And at a threshold whose
// square is exact (0.0625 + 0.0625 + 0 = 0.125), the tangent object is not
// blocked.
TEST(TGraph, ThresholdIsSummedLeftToRightAndComparedStrictly) {
  const auto edge_free = [](double r_k, double r_g, double m, double d) {
    Scene scene = *scene_preset("paper");
    scene.tgraph = TGraphParams{};
    scene.tgraph.rule = TGraphRule::disc;
    scene.tgraph.gripper_radius = r_g;
    scene.tgraph.margin = m;
    scene.robots[0].node = Vec2{-0.3, 0.0};
    Instance inst;
    inst.id = "threshold";
    inst.target = 0;
    inst.objects = {Object{0, 0.3, 0.0, 0.03, 0.15}, Object{1, 0.0, d, r_k, 0.15}};
    const Clutter clutter(inst, scene);
    return TGraph(clutter, 1, ObjectSet{}, ObjectSet{}).adjacent(0, 1);  // node 1 = object 0
  };
  ASSERT_NE((0.0333 + 0.055) + 0.005, 0.0333 + (0.055 + 0.005));  // the two orders differ here
  EXPECT_FALSE(edge_free(0.0333, 0.055, 0.005, 0.0933));
  EXPECT_TRUE(edge_free(0.0333, 0.055, 0.005, std::nextafter((0.0333 + 0.055) + 0.005, 1.0)));
  EXPECT_TRUE(edge_free(0.0625, 0.0625, 0.0, 0.125));
  EXPECT_FALSE(edge_free(0.0625, 0.0625, 0.0, std::nextafter(0.125, 0.0)));
}

TEST(TGraph, PlanGoesThroughTheBlockingObject) {
  // Target at the back, one object right in front of it on robot 1's line;
  // robot 2 sees the target past it (0.2 m from its line of sight).
  const Scene scene = small_scene();
  const Instance inst = make_instance({{0, -0.3, 0.15, 0.03, 0.1}, {0, -0.3, 0.40, 0.03, 0.1}}, 1);
  const Clutter clutter(inst, scene);
  const auto plan1 = plan_for_robot(clutter, 1, {}, {});
  ASSERT_TRUE(plan1);
  EXPECT_EQ(plan1->objects, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(plan1->length, 0.45);
  EXPECT_TRUE(clutter.can_access(1, 0, {}, {}));
  EXPECT_FALSE(clutter.can_access(1, 1, {}, {}));
  const auto plan2 = plan_for_robot(clutter, 2, {}, {});
  ASSERT_TRUE(plan2);
  EXPECT_EQ(plan2->objects, (std::vector<int>{1}));
  EXPECT_EQ(instance_defect(scene, inst), "trivial");
}

TEST(TGraph, FreedLocationsGiveAccess) {
  // A wall of objects in front of the target: after removing the one in the
  // middle, the robot reaches the target through its freed location.
  const Scene scene = small_scene();
  std::vector<Object> objects;
  for (int k = 0; k < 11; ++k) objects.push_back({0, -0.5 + 0.1 * k, 0.10, 0.035, 0.1});
  objects.push_back({0, 0.0, 0.35, 0.03, 0.1});  // target, id 11
  const Instance inst = make_instance(objects, 11);
  const Clutter clutter(inst, scene);
  EXPECT_FALSE(clutter.can_access(1, 11, {}, {}));
  const auto plan = plan_for_robot(clutter, 1, {}, {});
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->objects.size(), 2u);
  EXPECT_EQ(plan->objects[1], 11);
  ObjectSet removed;
  removed.insert(plan->objects[0]);
  EXPECT_TRUE(clutter.can_access(1, 11, removed, {}));
  // The full T-graph agrees with the on-demand access test.
  const TGraph graph(clutter, 1, removed, {});
  for (int o = 0; o < inst.object_count(); ++o)
    EXPECT_EQ(graph.can_access(o), clutter.can_access(1, o, removed, {})) << o;
}

TEST(TGraph, FailedObjectsAreIsolated) {
  for (const Scene& scene : {small_scene(), hand_scene()}) {
    const Instance inst = make_instance({{0, -0.3, 0.15, 0.03, 0.1}, {0, 0.2, 0.30, 0.03, 0.1}}, 1);
    const Clutter clutter(inst, scene);
    ObjectSet failed;
    failed.insert(1);
    EXPECT_TRUE(clutter.can_access(1, 1, {}, {}));
    EXPECT_FALSE(clutter.can_access(1, 1, {}, failed));
    EXPECT_FALSE(plan_for_robot(clutter, 1, {}, failed));
    const TGraph graph(clutter, 1, {}, failed);
    const int isolated = graph.node_of(1);
    for (int u = 0; u < static_cast<int>(graph.nodes().size()); ++u) {
      EXPECT_FALSE(graph.adjacent(u, isolated));
      EXPECT_FALSE(graph.pick_free(u, isolated) || graph.pass_free(u, isolated));
      EXPECT_FALSE(graph.pick_free(isolated, u) || graph.pass_free(isolated, u));
    }
  }
}

TEST(TGraph, PlansAreMinimalOnSampledInstances) {
  // The plan's object count equals the fewest present objects on any path,
  // checked by a brute-force layered search over the T-graph.
  const Scene scene = *scene_preset("paper-v1");
  const InstanceSet set = generate_instances(scene, 16, 40, 99);
  for (const Instance& inst : set.instances) {
    const Clutter clutter(inst, scene);
    for (int robot = 1; robot <= 2; ++robot) {
      const TGraph graph(clutter, robot, {}, {});
      const auto plan = graph.plan(inst.target);
      // 0-1 BFS: cost of entering a present object is 1.
      const int n = static_cast<int>(graph.nodes().size());
      std::vector<int> best(static_cast<std::size_t>(n), 1 << 20);
      best[0] = 0;
      for (int round = 0; round < n; ++round)
        for (int u = 0; u < n; ++u)
          for (int v = 1; v < n; ++v)
            if (graph.adjacent(u, v) && best[static_cast<std::size_t>(u)] + 1 < best[static_cast<std::size_t>(v)] &&
                (u == 0 || graph.nodes()[static_cast<std::size_t>(u)].object != inst.target))
              best[static_cast<std::size_t>(v)] = best[static_cast<std::size_t>(u)] + 1;
      const int goal = graph.node_of(inst.target);
      if (!plan) {
        EXPECT_GE(best[static_cast<std::size_t>(goal)], 1 << 20);
        continue;
      }
      EXPECT_EQ(static_cast<int>(plan->objects.size()), best[static_cast<std::size_t>(goal)]) << inst.id;
      // Consecutive plan objects are adjacent in the graph.
      int prev = 0;
      for (int o : plan->objects) {
        EXPECT_TRUE(graph.adjacent(prev, graph.node_of(o)));
        prev = graph.node_of(o);
      }
    }
  }
}

// ---------------------------------------------------------------------------
// The hand rule (DESIGN §5, "Edge rule `hand`"); hand_scene() is above.

// A scene with exact binary values: robot 1's node at the origin, corridor
// half-width beyond r_k h + m = 0.125, stand-off L = 0.25; objects of radius
// 0.125 give the corridor threshold (0.125 + 0.0625 + 0.0625)^2 = 0.0625 and
// the finger threshold (0.125 + 0.125 + t_f + c)^2.
Scene binary_hand_scene(double finger_thickness, double finger_clearance) {
  Scene s = hand_scene();
  s.robots[0].node = {0.0, 0.0};
  s.robots[1].node = {8.0, 0.0};
  s.tgraph.hand_half_width = 0.0625;
  s.tgraph.margin = 0.0625;
  s.tgraph.standoff = 0.25;
  s.tgraph.finger_thickness = finger_thickness;
  s.tgraph.finger_clearance = finger_clearance;
  return s;
}

TEST(TGraphHand, StandoffPoint) {
  // |d| > L: L short of b along the approach.
  EXPECT_EQ(standoff_point({0, 0}, {0, 1}, 0.25), (Vec2{0, 0.75}));
  EXPECT_EQ(standoff_point({1, 1}, {4, 5}, 0.5), (Vec2{3.7, 4.6}));
  // The fixed evaluation order, (L d) / |d|: L (d / |d|) or (L / |d|) d give
  // 0x1.0431b49872300p-12 for y here.
  EXPECT_EQ(standoff_point({-0.3, -0.05}, {-0.29, 0.05}, 0.05),
            (Vec2{-0x1.2e0df9a32a44dp-2, 0x1.0431b49872280p-12}));
  // |d| == L and |d| < L: the tail itself (never behind it).
  EXPECT_EQ(standoff_point({0, 0}, {0, 0.25}, 0.25), (Vec2{0, 0}));
  EXPECT_EQ(standoff_point({0, 0}, {0.1, 0}, 0.25), (Vec2{0, 0}));
  EXPECT_EQ(standoff_point({0, 0}, {0, std::nextafter(0.25, 1.0)}, 0.25).x, 0.0);
  EXPECT_GT(standoff_point({0, 0}, {0, std::nextafter(0.25, 1.0)}, 0.25).y, 0.0);
}

TEST(TGraphHand, CorridorThresholdIsStrict) {
  // b at (0, 1): the pick's corridor is segment((0, 0), (0, 0.75)).  An
  // object 0.25 to its side is exactly at the threshold: not blocking; one ulp
  // closer blocks.  (No fingers: their threshold 0.25^2 is far from it.)
  const Scene scene = binary_hand_scene(0.0, 0.0);
  for (const double x : {0.25, std::nextafter(0.25, 0.0)}) {
    const Instance inst = make_instance({{0, 0.0, 1.0, 0.125, 0.1}, {0, x, 0.5, 0.125, 0.1}}, 0);
    const Clutter clutter(inst, scene);
    const bool at_threshold = x == 0.25;
    EXPECT_EQ(clutter.pick_free(clutter.robot_node(1), -1, 0, {}), at_threshold) << x;
    EXPECT_EQ(clutter.pass_free(clutter.robot_node(1), -1, clutter.centre(0), 0, {}), at_threshold) << x;
    EXPECT_EQ(clutter.can_access(1, 0, {}, {}), at_threshold) << x;
  }
}

TEST(TGraphHand, FingersBlockOnTheApproachSideOnly) {
  // Finger threshold (0.125 + 0.125 + 0.25 + 0.125)^2 = 0.625^2.
  const Scene scene = binary_hand_scene(0.25, 0.125);
  auto pick_free_with = [&](Vec2 k) {
    const Instance inst = make_instance({{0, 0.0, 1.0, 0.125, 0.1}, {0, k.x, k.y, 0.125, 0.1}}, 0);
    const Clutter clutter(inst, scene);
    return clutter.pick_free(clutter.robot_node(1), -1, 0, {});
  };
  // Beside b: (c_k - c_b).d == 0 exactly is not blocking; one ulp towards the approach blocks.
  EXPECT_TRUE(pick_free_with({0.25, 1.0}));
  EXPECT_TRUE(pick_free_with({-0.25, 1.0}));
  EXPECT_FALSE(pick_free_with({0.25, std::nextafter(1.0, 0.0)}));
  EXPECT_TRUE(pick_free_with({0.25, std::nextafter(1.0, 2.0)}));
  // On the approach side at |c_k - c_b| = 0.625 exactly (offset (0.5, -0.375)): not
  // blocking; one ulp inside blocks; mirrored behind b it never blocks.
  EXPECT_TRUE(pick_free_with({0.5, 0.625}));
  EXPECT_FALSE(pick_free_with({std::nextafter(0.5, 0.0), 0.625}));
  EXPECT_TRUE(pick_free_with({std::nextafter(0.5, 0.0), 1.375}));
  // The predicate itself, the same cases.
  const double f2 = 0.625 * 0.625;
  EXPECT_FALSE(finger_blocked({0, 0}, {0, 1}, {0.25, 1.0}, f2));
  EXPECT_TRUE(finger_blocked({0, 0}, {0, 1}, {0.25, std::nextafter(1.0, 0.0)}, f2));
  EXPECT_FALSE(finger_blocked({0, 0}, {0, 1}, {0.5, 0.625}, f2));
  EXPECT_TRUE(finger_blocked({0, 0}, {0, 1}, {std::nextafter(0.5, 0.0), 0.625}, f2));
  EXPECT_FALSE(finger_blocked({0, 0}, {0, 1}, {3.0, -5.0}, f2));
  // A passes never look at the fingers.
  const Instance inst = make_instance({{0, 0.0, 1.0, 0.125, 0.1}, {0, 0.3125, 0.875, 0.125, 0.1}}, 0);
  const Clutter clutter(inst, scene);
  EXPECT_FALSE(clutter.pick_free(clutter.robot_node(1), -1, 0, {}));
  EXPECT_TRUE(clutter.pass_free(clutter.robot_node(1), -1, clutter.centre(0), 0, {}));
}

TEST(TGraphHand, ShortApproachUsesTheTail) {
  // |d| = 0.125 <= L = 0.25: the corridor is the point c_a (a free node at
  // (0, 0.5)), not a segment reaching back behind it.  An object 0.3 behind
  // c_a (0.175 from where c_b - L d/|d| would be) does not block; one 0.25
  // beside c_a exactly does not either, one ulp closer does.
  const Scene scene = binary_hand_scene(0.0, 0.0);
  for (const auto& [k, free] : std::vector<std::pair<Vec2, bool>>{
           {{0.0, 0.2}, true}, {{0.25, 0.5}, true}, {{std::nextafter(0.25, 0.0), 0.5}, false}}) {
    const Instance inst = make_instance(
        {{0, 0.0, 0.625, 0.125, 0.1}, {0, 0.0, 0.5, 0.0625, 0.1}, {0, k.x, k.y, 0.125, 0.1}}, 0);
    ObjectSet removed;
    removed.insert(1);
    const Clutter clutter(inst, scene);
    EXPECT_EQ(clutter.pick_free(clutter.centre(1), 1, 0, removed), free) << k.x << " " << k.y;
  }
}

// Robot 1's node is (-0.3, -0.05) in the paper scene.
TEST(TGraphHand, NeighbourBesideTheTargetBlocksTheDiscNotTheHand) {
  // DESIGN §5: the disc rule treats the end of an edge like its middle, so a
  // neighbour touching the target blocks every edge into it when
  // r_t < r_g + m.  The hand rule's corridor stops L short of the target and
  // its fingers look at the approach side only: this neighbour, 2 cm behind
  // the target's centre and 7 cm to its side, leaves the pick free.
  const Instance inst = make_instance({{0, -0.3, 0.30, 0.03, 0.1}, {0, -0.23, 0.32, 0.03, 0.1}}, 0);
  const Clutter disc(inst, *scene_preset("paper-v1"));
  const Clutter hand(inst, hand_scene());
  // For the disc rule each of the two blocks every edge into the other: robot 1 has no plan.
  EXPECT_FALSE(disc.can_access(1, 0, {}, {}));
  EXPECT_FALSE(disc.can_access(1, 1, {}, {}));
  EXPECT_FALSE(plan_for_robot(disc, 1, {}, {}));
  EXPECT_TRUE(hand.can_access(1, 0, {}, {}));
  const auto hand_plan = plan_for_robot(hand, 1, {}, {});
  ASSERT_TRUE(hand_plan);
  EXPECT_EQ(hand_plan->objects, (std::vector<int>{0}));
  EXPECT_EQ(hand.approach_from(1, 0, {}, {}), hand.robot_node(1));
  // The full corridor into the target's location is blocked: the hand could
  // not pass on through it, so the target could not be an intermediate object.
  EXPECT_FALSE(hand.pass_free(hand.robot_node(1), -1, hand.centre(0), 0, {}));
  // Directed: from the neighbour into the target, the neighbour is no obstacle.
  EXPECT_TRUE(hand.pick_free(hand.centre(1), 1, 0, {}));
}

TEST(TGraphHand, IntermediateObjectsMustBePassable) {
  // x in front of the target t, straight ahead of robot 1; k 8.8 cm beside the
  // last 5 cm of the approach to x: the pick of x is free (k is 9.15 cm from
  // the stand-off and from c_x, the corridor's half-width is r_k + h + m = 9 cm,
  // the fingers reach 8.5 cm), the pass into x's location is not.  The path
  // R -> x -> t is therefore no plan, though each of its edges is a free pick.
  const Instance inst = make_instance(
      {{0, -0.3, 0.15, 0.03, 0.1}, {0, -0.3, 0.40, 0.03, 0.1}, {0, -0.212, 0.125, 0.03, 0.1}}, 1);
  const Clutter clutter(inst, hand_scene());
  const TGraph graph(clutter, 1, {}, {});
  const int r = 0, x = graph.node_of(0), t = graph.node_of(1);
  EXPECT_TRUE(graph.pick_free(r, x));
  EXPECT_FALSE(graph.pass_free(r, x));
  EXPECT_TRUE(graph.pick_free(x, t));
  EXPECT_FALSE(graph.pick_free(r, t));
  const auto plan = graph.plan(1);
  if (plan) {
    EXPECT_NE(plan->objects, (std::vector<int>{0, 1}));
  }
  // What the plan rule guards against: once x is removed, robot 1 cannot pass
  // through its freed location to the target.
  ObjectSet removed;
  removed.insert(0);
  EXPECT_TRUE(clutter.can_access(1, 0, {}, {}));
  EXPECT_FALSE(clutter.can_access(1, 1, removed, {}));
  // Without k, R -> x -> t is the plan.
  const Instance without_k = make_instance({{0, -0.3, 0.15, 0.03, 0.1}, {0, -0.3, 0.40, 0.03, 0.1}}, 1);
  const auto plain = plan_for_robot(Clutter(without_k, hand_scene()), 1, {}, {});
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->objects, (std::vector<int>{0, 1}));
}

// An independent reading of DESIGN §5 for the exhaustive check: long double
// arithmetic, no filters, no CGAL (random instances stay away from the
// boundaries by far more than the rounding).
struct Reference {
  const Instance& inst;
  const Scene& scene;
  int robot;
  ObjectSet removed, failed;

  using Real = long double;
  Vec2 pos(int node) const { return node < 0 ? scene.robot(robot).node : inst.objects[static_cast<std::size_t>(node)].centre(); }
  double radius(int o) const { return inst.objects[static_cast<std::size_t>(o)].r; }
  static Real segment_distance2(Vec2 a, Vec2 b, Vec2 p) {
    const Real abx = Real(b.x) - a.x, aby = Real(b.y) - a.y, apx = Real(p.x) - a.x, apy = Real(p.y) - a.y;
    const Real ab2 = abx * abx + aby * aby;
    Real t = ab2 > 0 ? (apx * abx + apy * aby) / ab2 : 0;
    t = std::clamp<Real>(t, 0, 1);
    const Real dx = apx - t * abx, dy = apy - t * aby;
    return dx * dx + dy * dy;
  }
  bool hand() const { return scene.tgraph.rule == TGraphRule::hand; }
  Real corridor2(int k) const {
    const Real w = Real(radius(k)) + (hand() ? scene.tgraph.hand_half_width : scene.tgraph.gripper_radius) + scene.tgraph.margin;
    return w * w;
  }
  bool blocker(int k, int a, int b) const { return k != a && k != b && !removed.contains(k); }
  // Edge a -> b as a pass (the corridor to c_b).
  bool pass(int a, int b) const {
    for (int k = 0; k < inst.object_count(); ++k)
      if (blocker(k, a, b) && segment_distance2(pos(a), pos(b), pos(k)) < corridor2(k)) return false;
    return true;
  }
  // Edge a -> b as a pick of present object b.
  bool pick(int a, int b) const {
    if (!hand()) return pass(a, b);
    const Vec2 ca = pos(a), cb = pos(b);
    const Real dx = Real(cb.x) - ca.x, dy = Real(cb.y) - ca.y, len = std::sqrt(dx * dx + dy * dy);
    const Real L = scene.tgraph.standoff;
    const Vec2 s = len > L ? Vec2{static_cast<double>(cb.x - L * dx / len), static_cast<double>(cb.y - L * dy / len)} : ca;
    for (int k = 0; k < inst.object_count(); ++k) {
      if (!blocker(k, a, b)) continue;
      if (segment_distance2(ca, s, pos(k)) < corridor2(k)) return false;
      const Real kx = Real(pos(k).x) - cb.x, ky = Real(pos(k).y) - cb.y;
      const Real f = Real(radius(b)) + radius(k) + scene.tgraph.finger_thickness + scene.tgraph.finger_clearance;
      if (kx * kx + ky * ky < f * f && kx * dx + ky * dy < 0) return false;
    }
    return true;
  }
  bool usable(int o) const { return !failed.contains(o); }

  // Every simple path R_i -> ... -> target under the plan rule; the least
  // (present objects, length summed left to right, object-id sequence).
  std::optional<Plan> best_plan() const {
    const int target = inst.target;
    if (removed.contains(target) || !usable(target)) return std::nullopt;
    using Label = std::tuple<int, double, std::vector<int>>;
    std::optional<Label> best;
    std::vector<int> seq;
    ObjectSet on_path;
    std::function<void(int, int, double)> extend = [&](int u, int count, double length) {
      for (int v = 0; v < inst.object_count(); ++v) {
        if (on_path.contains(v) || !usable(v)) continue;
        const bool present = !removed.contains(v);
        bool ok = false;
        if (v == target) ok = pick(u, v);
        else if (present) ok = pick(u, v) && pass(u, v);
        else ok = pass(u, v);
        if (!ok) continue;
        const double next_length = length + distance(pos(u), pos(v));
        seq.push_back(v);
        if (v == target) {
          Label label{count + 1, next_length, seq};
          if (!best || label < *best) best = label;
        } else {
          on_path.insert(v);
          extend(v, count + (present ? 1 : 0), next_length);
          on_path.erase(v);
        }
        seq.pop_back();
      }
    };
    extend(-1, 0, 0.0);
    if (!best) return std::nullopt;
    Plan plan;
    plan.robot = robot;
    plan.length = std::get<1>(*best);
    for (int o : std::get<2>(*best))
      if (!removed.contains(o)) plan.objects.push_back(o);
    return plan;
  }

  // Hops from R_i to every node over passes into free nodes (-1: unreached);
  // index 0 is R_i, 1 + o is object o.
  std::vector<int> free_hops() const {
    std::vector<int> hops(static_cast<std::size_t>(inst.object_count() + 1), -1);
    hops[0] = 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (int u = -1; u < inst.object_count(); ++u) {
        const int hu = hops[static_cast<std::size_t>(u + 1)];
        if (hu < 0) continue;
        for (int f = 0; f < inst.object_count(); ++f) {
          int& hf = hops[static_cast<std::size_t>(f + 1)];
          if (removed.contains(f) && (hf < 0 || hf > hu + 1) && pass(u, f)) {
            hf = hu + 1;
            changed = true;
          }
        }
      }
    }
    return hops;
  }
};

// Dense random clutter for the exhaustive check: N <= 8 objects in a 0.6 x 0.45
// box in front of both robots, some removed, some failed.
Instance random_clutter(std::mt19937_64& rng, int index) {
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * std::ldexp(static_cast<double>(rng() >> 11), -53); };
  const int n = 2 + static_cast<int>(rng() % 7);
  std::vector<Object> objects;
  while (static_cast<int>(objects.size()) < n) {
    const Object o{0, uniform(-0.3, 0.3), uniform(0.05, 0.5), uniform(0.025, 0.035), 0.1};
    bool clear = true;
    for (const Object& p : objects)
      if (distance(o.centre(), p.centre()) < o.r + p.r + 0.005) clear = false;
    if (clear) objects.push_back(o);
  }
  Instance inst = make_instance(objects, static_cast<int>(rng() % static_cast<unsigned>(n)));
  inst.id = "random-" + std::to_string(index);
  return inst;
}

void expect_plans_match_exhaustive_enumeration(const Scene& scene) {
  std::mt19937_64 rng(20240611);
  int plans = 0, multi = 0, through_free = 0;
  for (int i = 0; i < 200; ++i) {
    const Instance inst = random_clutter(rng, i);
    const Clutter clutter(inst, scene);
    ObjectSet removed, failed;
    for (int o = 0; o < inst.object_count(); ++o) {
      if (o == inst.target) continue;
      if (rng() % 4 == 0) removed.insert(o);
      else if (rng() % 10 == 0) failed.insert(o);
    }
    if (rng() % 20 == 0) failed.insert(inst.target);
    for (int robot = 1; robot <= 2; ++robot) {
      const Reference ref{inst, scene, robot, removed, failed};
      const TGraph graph(clutter, robot, removed, failed);
      // Every directed edge as the reference reads it.
      const int n = static_cast<int>(graph.nodes().size());
      for (int u = 0; u < n; ++u)
        for (int v = 1; v < n; ++v) {
          if (u == v) continue;
          const int a = graph.nodes()[static_cast<std::size_t>(u)].object, b = graph.nodes()[static_cast<std::size_t>(v)].object;
          const bool isolated = (a >= 0 && !removed.contains(a) && failed.contains(a)) ||
                                (!removed.contains(b) && failed.contains(b));
          EXPECT_EQ(graph.pass_free(u, v), !isolated && ref.pass(a, b)) << inst.id << " " << u << "->" << v;
          EXPECT_EQ(graph.pick_free(u, v), !isolated && !removed.contains(b) && ref.pick(a, b))
              << inst.id << " " << u << "->" << v;
        }
      const auto plan = graph.plan(inst.target);
      const auto expected = ref.best_plan();
      EXPECT_EQ(plan, expected) << inst.id << " robot " << robot;
      if (plan) {
        ++plans;
        multi += plan->objects.size() > 1;
        // The plan is executable: each of its objects is accessible once the ones before it are gone.
        ObjectSet done = removed;
        for (int o : plan->objects) {
          EXPECT_TRUE(clutter.can_access(robot, o, done, failed)) << inst.id << " robot " << robot << " object " << o;
          done.insert(o);
        }
      }
      // Access and the approach: the tail of a pick of o with the fewest hops.
      const std::vector<int> hops = ref.free_hops();
      for (int o = 0; o < inst.object_count(); ++o) {
        int fewest = -1;
        for (int u = -1; u < inst.object_count(); ++u) {
          const int h = hops[static_cast<std::size_t>(u + 1)];
          if (h >= 0 && !removed.contains(o) && !failed.contains(o) && ref.pick(u, o) && (fewest < 0 || h < fewest)) fewest = h;
        }
        EXPECT_EQ(clutter.can_access(robot, o, removed, failed), fewest >= 0) << inst.id << " " << o;
        EXPECT_EQ(graph.can_access(o), fewest >= 0) << inst.id << " " << o;
        const auto from = clutter.approach_from(robot, o, removed, failed);
        if (!from || fewest < 0) continue;
        int tail = -2;
        for (int u = -1; u < inst.object_count(); ++u)
          if (ref.pos(u) == *from && hops[static_cast<std::size_t>(u + 1)] >= 0) tail = u;
        ASSERT_NE(tail, -2) << inst.id;
        EXPECT_TRUE(ref.pick(tail, o)) << inst.id << " " << o;
        EXPECT_EQ(hops[static_cast<std::size_t>(tail + 1)], fewest) << inst.id << " " << o;
        through_free += tail >= 0;
      }
    }
  }
  // The instances exercise what they are meant to.
  EXPECT_GT(plans, 100);
  EXPECT_GT(multi, 30);
  EXPECT_GT(through_free, 10);
}

TEST(TGraphHand, PlansMatchExhaustiveEnumeration) { expect_plans_match_exhaustive_enumeration(hand_scene()); }
TEST(TGraph, DiscPlansMatchExhaustiveEnumeration) { expect_plans_match_exhaustive_enumeration(*scene_preset("paper-v1")); }

TEST(TGraphHand, GenerateIsDeterministic) {
  const Scene scene = hand_scene();
  const std::string first = dump_pretty(instances_to_json(generate_instances(scene, 12, 20, 101)));
  const std::string second = dump_pretty(instances_to_json(generate_instances(scene, 12, 20, 101)));
  EXPECT_EQ(first, second);
  // The set carries its rule and loads back as the same set.
  const nlohmann::json doc = nlohmann::json::parse(first);
  EXPECT_EQ(doc["scene"]["tgraph"]["rule"], "hand");
  EXPECT_EQ(dump_pretty(instances_to_json(instances_from_json(JsonCursor(doc, "f.json")))), first);
  // And the rule acts: the disc rule draws other instances from the same streams.
  EXPECT_NE(generate_instances(*scene_preset("paper-v1"), 12, 20, 101).instances,
            instances_from_json(JsonCursor(doc, "f.json")).instances);
}

// ---------------------------------------------------------------------------
// Scene keys (tgraph.rule).

using nlohmann::json;

// Expects scene_from_json to fail at `pointer` with exactly `message`.
void expect_scene_error(const json& scene, const std::string& pointer, const std::string& message) {
  try {
    scene_from_json(JsonCursor(scene, "s.json", "/scene"));
    ADD_FAILURE() << "accepted; expected an error at " << pointer;
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), pointer) << e.what();
    EXPECT_EQ(e.message(), message) << e.what();
  }
}

TEST(TGraphJson, EachRuleWritesItsOwnKeys) {
  const json disc = scene_to_json(*scene_preset("paper-v1"))["tgraph"];
  EXPECT_EQ(disc, (json{{"gripper_radius", 0.06}, {"margin", 0.005}}));  // as before there were rules
  const json hand = scene_to_json(hand_scene())["tgraph"];
  EXPECT_EQ(hand, (json{{"rule", "hand"}, {"hand_half_width", 0.055}, {"standoff", 0.05},
                        {"finger_thickness", 0.02}, {"finger_clearance", 0.005}, {"margin", 0.005}}));
}

TEST(TGraphJson, RoundTrip) {
  for (Scene scene : {*scene_preset("paper-v1"), hand_scene(), binary_hand_scene(0.25, 0.125)}) {
    scene.tgraph.margin = 0.0075;
    EXPECT_EQ(scene_from_json(JsonCursor(scene_to_json(scene), "s.json")), scene);
  }
  // An explicit "disc" reads like a missing rule.
  json j = scene_to_json(*scene_preset("paper-v1"));
  j["tgraph"]["rule"] = "disc";
  EXPECT_EQ(scene_from_json(JsonCursor(j, "s.json")), *scene_preset("paper-v1"));
}

TEST(TGraphJson, CommittedFilesLoadAsDisc) {
  const InstanceSet set = load_instances(std::string(DUET_SOURCE_DIR) + "/paper_results/paper-v1/instances/instances-n12.json");
  EXPECT_EQ(set.scene.tgraph.rule, TGraphRule::disc);
  EXPECT_EQ(set.scene.tgraph, TGraphParams{});
}

TEST(TGraphJson, BadKeysAreInputErrors) {
  const json disc = scene_to_json(*scene_preset("paper-v1"));
  const json hand = scene_to_json(hand_scene());
  json j = disc;
  j["tgraph"]["rule"] = "x";
  expect_scene_error(j, "/scene/tgraph/rule", "unknown T-graph rule \"x\" (known: disc, hand)");
  j["tgraph"]["rule"] = 1;
  expect_scene_error(j, "/scene/tgraph/rule", "expected a string, found number");
  j = hand;
  j["tgraph"].erase("standoff");
  expect_scene_error(j, "/scene/tgraph", "missing key \"standoff\"");
  j = hand;
  j["tgraph"].erase("margin");
  expect_scene_error(j, "/scene/tgraph", "missing key \"margin\"");
  j = hand;
  j["tgraph"]["finger_clearance"] = -0.001;
  expect_scene_error(j, "/scene/tgraph/finger_clearance", "expected a non-negative number, found -0.001");
  j = hand;
  j["tgraph"]["hand_half_width"] = "wide";
  expect_scene_error(j, "/scene/tgraph/hand_half_width", "expected a number, found string");
  // A key of the other rule would be read and never act.
  j = hand;
  j["tgraph"]["gripper_radius"] = 0.06;
  expect_scene_error(j, "/scene/tgraph/gripper_radius",
                     "a parameter of the T-graph rule \"disc\", and this scene's rule is \"hand\"");
  j = disc;
  j["tgraph"]["standoff"] = 0.05;
  expect_scene_error(j, "/scene/tgraph/standoff",
                     "a parameter of the T-graph rule \"hand\", and this scene's rule is \"disc\"");
  // A hand scene without its rule is a disc scene with hand keys.
  j = hand;
  j["tgraph"].erase("rule");
  expect_scene_error(j, "/scene/tgraph", "missing key \"gripper_radius\"");
}

// The hand rule's optional zones (TGraphParams palm_half_width, wrist_length,
// palm_height_clearance) and the band access model: each off by default,
// and when on, each blocks what it says and nothing else.
TEST(TGraphHand, PalmZoneBlocksANeighbourBesideTheHandBody) {
  // Robot 1's node (-0.3, -0.05), straight approach along +y.  A neighbour
  // 0.06 m behind the target's centre and 0.10 m to its side: clear of the
  // corridor (r_k + h + m = 0.09 from the approach line only up to the
  // stand-off) and of the fingers, inside the palm's stretch at 0.092 m.
  const Instance inst = make_instance({{0, -0.3, 0.30, 0.03, 0.15}, {0, -0.2, 0.24, 0.03, 0.15}}, 0);
  Scene palm = hand_scene();
  EXPECT_TRUE(Clutter(inst, palm).can_access(1, 0, {}, {}));
  palm.tgraph.palm_half_width = 0.092;
  EXPECT_FALSE(Clutter(inst, palm).can_access(1, 0, {}, {}));
  // A neighbour the hand passes over when it grasps the target high.
  palm.tgraph.palm_height_clearance = 0.057;
  Instance low = inst;
  low.objects[1].h = 0.09;  // below 0.15 - 0.057
  EXPECT_TRUE(Clutter(low, palm).can_access(1, 0, {}, {}));
  EXPECT_FALSE(Clutter(inst, palm).can_access(1, 0, {}, {}));
}

TEST(TGraphHand, WristLengthKeepsTheCorridorStraightPastAShortEdge) {
  // The target at (-0.3, 0.30) approached from the freed location of object
  // 1 at (-0.3, 0.20), 0.10 m before it; object 2 at (-0.28, 0.05) lies on
  // the straight line back, between the robot node and object 1's location
  // but off the bent path the T-graph could take... here on the straight one:
  // with the wrist corridor the pick from object 1's location is blocked.
  const Instance inst =
      make_instance({{0, -0.3, 0.30, 0.03, 0.15}, {0, -0.3, 0.20, 0.03, 0.15}, {0, -0.27, 0.06, 0.03, 0.15}}, 0);
  Scene wrist = hand_scene();
  ObjectSet removed;
  removed.insert(1);
  const Vec2 freed{-0.3, 0.20};
  EXPECT_TRUE(Clutter(inst, wrist).pick_free(freed, 1, 0, removed));
  wrist.tgraph.wrist_length = 0.30;
  EXPECT_FALSE(Clutter(inst, wrist).pick_free(freed, 1, 0, removed));
  wrist.tgraph.wrist_length = 0.12;  // ends before object 2
  EXPECT_TRUE(Clutter(inst, wrist).pick_free(freed, 1, 0, removed));
}

TEST(TGraphHand, BandEntersStraightInFrontOfTheObject) {
  // A blocker in front of robot 1's node hides the target from the node; with
  // a band the hand enters straight in front of the target, where it is free.
  const Instance inst = make_instance({{0, 0.1, 0.30, 0.03, 0.15}, {0, -0.2, 0.10, 0.03, 0.15}}, 0);
  Scene band = hand_scene();
  const Clutter point(inst, band);
  ASSERT_EQ(point.entries(1).size(), 1u);
  EXPECT_FALSE(point.approach_from(1, 0, {}, {}));  // the blocker stands on the line from the node
  band.access = AccessModel{{{-0.55, 0.15}, {-0.15, 0.55}}, 0.01};
  const Clutter banded(inst, band);
  EXPECT_EQ(banded.entries(1).size(), 71u);
  EXPECT_DOUBLE_EQ(banded.entries(1).back().x, 0.15);
  const auto from = banded.approach_from(1, 0, {}, {});
  ASSERT_TRUE(from);
  EXPECT_NEAR(from->x, 0.1, 1e-12);  // the straightest entry
  EXPECT_EQ(from->y, band.robot(1).node.y);
  // Blocked straight in front: the nearest free entry to the side.
  const Instance blocked = make_instance({{0, 0.1, 0.30, 0.03, 0.15}, {0, 0.1, 0.12, 0.03, 0.15}}, 0);
  const auto side = Clutter(blocked, band).approach_from(1, 0, {}, {});
  ASSERT_TRUE(side);
  EXPECT_GT(std::abs(side->x - 0.1), 0.05);
  // Outside the band: no entry reaches it without a pass.
  const Instance far = make_instance({{0, 0.45, 0.05, 0.03, 0.15}}, 0);
  const auto edge = Clutter(far, band).approach_from(1, 0, {}, {});
  ASSERT_TRUE(edge);
  EXPECT_DOUBLE_EQ(edge->x, 0.15);  // the band's end
}
}  // namespace
}  // namespace duet
