// The T-graph predicate (DESIGN §5) on tangent, collinear and degenerate
// cases, and the graph, access and plan rules on hand-built scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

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
  Scene s = *scene_preset("paper");
  s.tgraph = TGraphParams{0.04, 0.0};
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
  const Scene scene = small_scene();
  const Instance inst = make_instance({{0, -0.3, 0.15, 0.03, 0.1}, {0, 0.2, 0.30, 0.03, 0.1}}, 1);
  const Clutter clutter(inst, scene);
  ObjectSet failed;
  failed.insert(1);
  EXPECT_TRUE(clutter.can_access(1, 1, {}, {}));
  EXPECT_FALSE(clutter.can_access(1, 1, {}, failed));
  EXPECT_FALSE(plan_for_robot(clutter, 1, {}, failed));
  const TGraph graph(clutter, 1, {}, failed);
  for (std::size_t u = 0; u < graph.nodes().size(); ++u)
    EXPECT_FALSE(graph.adjacent(static_cast<int>(u), graph.node_of(1)));
}

TEST(TGraph, PlansAreMinimalOnSampledInstances) {
  // The plan's object count equals the fewest present objects on any path,
  // checked by a brute-force layered search over the T-graph.
  const Scene scene = *scene_preset("paper");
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

}  // namespace
}  // namespace duet
