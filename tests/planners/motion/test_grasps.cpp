// Grasp sampling (DESIGN §8, core/scene.hpp GraspSampling): the grid is
// complete at its stated resolution and ordered by its stated cost, every
// candidate holds its object between the finger pads, a shelf the five-yaw
// set cannot grasp is grasped by the grid, and the ORP–motion agreement of a
// fixed set is pinned.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/json_io.hpp"
#include "core/panda.hpp"
#include "core/tgraph.hpp"
#include "planners/motion/collision_world.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {
namespace {

// The preset before the grid, with it.
Scene sampling_scene() {
  Scene s = *scene_preset("paper-v4");
  s.grasps = GraspSampling{};
  return s;
}

// A candidate's yaw from the approach (rad), the TCP's distance short of the
// axis, and its height above the object's base.
struct Read {
  double yaw, depth, height;
};
Read read(const Grasp& g, const Object& o, Vec2 approach) {
  const Eigen::Vector3d z = g.pose.linear().col(2);
  const double yaw = std::remainder(std::atan2(z.y(), z.x()) - std::atan2(approach.y, approach.x), 2 * std::numbers::pi);
  const Eigen::Vector3d to_axis = Eigen::Vector3d(o.x, o.y, g.pose.translation().z()) - g.pose.translation();
  return Read{yaw, to_axis.dot(z), g.pose.translation().z()};
}

// Every candidate holds the object: horizontal, its axis between the pads
// (within kPadHalfDepth of the TCP, on the approach line), the pads on the
// object and the hand above the floor clearance; costs never decrease; both rolls.
TEST(Grasps, EveryCandidateHoldsTheObjectBetweenThePads) {
  const Scene scene = sampling_scene();
  const GraspSampling& g = *scene.grasps;
  for (const double h : {0.10, 0.137, 0.20}) {
    const Object o{0, 0.1, 0.3, 0.03, h};
    const Vec2 from{-0.25, -0.05}, approach{o.x - from.x, o.y - from.y};
    const auto grasps = grasp_candidates(scene, o, from);
    ASSERT_FALSE(grasps.empty());
    int flips = 0;
    for (std::size_t k = 0; k < grasps.size(); ++k) {
      const Grasp& c = grasps[k];
      const Read r = read(c, o, approach);
      EXPECT_NEAR(c.pose.linear()(2, 2), 0.0, 1e-12);  // approach horizontal
      EXPECT_NEAR(c.pose.linear()(2, 1), 0.0, 1e-12);  // fingers open horizontally
      EXPECT_LE(std::abs(r.yaw), g.yaw_arc_deg * std::numbers::pi / 180 + 1e-9);
      EXPECT_GE(r.depth, -1e-12);
      EXPECT_LE(r.depth, panda::kPadHalfDepth);
      EXPECT_NEAR(r.depth, c.hold.depth, 1e-12);
      EXPECT_NEAR(r.height, c.hold.height, 1e-12);
      // The axis on the approach line: the lateral offset is zero.
      const Eigen::Vector3d to_axis = Eigen::Vector3d(o.x, o.y, r.height) - c.pose.translation();
      EXPECT_NEAR(to_axis.dot(c.pose.linear().col(1)), 0.0, 1e-12);
      EXPECT_GE(r.height, g.floor_clearance - 1e-12);
      EXPECT_LE(r.height, h - g.top_clearance + 1e-12);
      EXPECT_EQ(flipped(c.pose), c.hold.flip);
      flips += c.hold.flip;
      if (k > 0) {
        EXPECT_LE(grasps[k - 1].cost, c.cost);
      }
    }
    EXPECT_EQ(2 * flips, static_cast<int>(grasps.size()));
    // The cheapest is the five-yaw set's own grasp: on the axis, straight, at grasp_height.
    const Read first = read(grasps[0], o, approach);
    EXPECT_EQ(grasps[0].cost, 0);
    EXPECT_NEAR(first.yaw, 0.0, 1e-12);
    EXPECT_NEAR(first.height, scene.grasp_height, 1e-12);
    EXPECT_NEAR(first.depth, 0.0, 1e-12);
  }
}

// Complete at the stated resolution: every (yaw, depth, height) of a grid
// ten times finer over the same ranges is within half a step of some
// candidate in each coordinate, for both rolls.
TEST(Grasps, TheGridIsCompleteAtItsResolution) {
  const Scene scene = sampling_scene();
  const GraspSampling& g = *scene.grasps;
  const double to_rad = std::numbers::pi / 180;
  for (const double h : {0.10, 0.163, 0.20}) {
    const Object o{0, -0.2, 0.25, 0.032, h};
    const Vec2 from{0.25, -0.05}, approach{o.x - from.x, o.y - from.y};
    std::vector<std::pair<Read, bool>> have;
    for (const Grasp& c : grasp_candidates(scene, o, from)) have.push_back({read(c, o, approach), c.hold.flip});
    const double lo = g.floor_clearance, hi = h - g.top_clearance;
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 10; ++j)
        for (int k = 0; k <= 20; ++k)
          for (const bool flip : {false, true}) {
            const double height = lo + (hi - lo) * i / 10.0, depth = g.depth_max * j / 10.0;
            const double yaw = (-g.yaw_arc_deg + g.yaw_arc_deg * k / 10.0) * to_rad;
            bool covered = false;
            for (const auto& [r, f] : have)
              covered = covered || (f == flip && std::abs(r.height - height) <= g.height_step / 2 + 1e-9 &&
                                    std::abs(r.depth - depth) <= g.depth_step / 2 + 1e-9 &&
                                    std::abs(r.yaw - yaw) <= g.yaw_step_deg * to_rad / 2 + 1e-9);
            EXPECT_TRUE(covered) << "h " << h << ": yaw " << yaw << " depth " << depth << " height " << height;
          }
  }
}

// Without the key, the five yaws with both rolls at grasp_height on the axis, all of cost 0.
TEST(Grasps, WithoutTheKeyTheFiveYawSet) {
  const Scene scene = *scene_preset("paper-v4");
  ASSERT_FALSE(scene.grasps);
  const Object o{0, 0.0, 0.3, 0.03, 0.15};
  const auto grasps = grasp_candidates(scene, o, scene.robot(1).node);
  ASSERT_EQ(grasps.size(), 10u);
  for (const Grasp& c : grasps) {
    EXPECT_EQ(c.cost, 0);
    EXPECT_EQ(c.hold.depth, 0.0);
    EXPECT_EQ(c.pose.translation(), Eigen::Vector3d(o.x, o.y, scene.grasp_height));
  }
}

// A shelf where the five-yaw set finds no collision-free grasp and the grid
// does: a tall target with two short neighbours just in front of it on either
// side of the approach, where the palm (0.09 m half-wide) passes at grasp
// height 0.08 m.  Grasped high, the hand passes over them.
TEST(Grasps, AShelfTheFiveYawSetCannotGraspTheGridCan) {
  Instance inst;
  inst.id = "hand-built";
  inst.target = 0;
  inst.objects = {Object{0, -0.25, 0.32, 0.03, 0.20}, Object{1, -0.325, 0.26, 0.03, 0.10},
                  Object{2, -0.175, 0.26, 0.03, 0.10}};
  const Scene five = *scene_preset("paper-v4"), grid = sampling_scene();
  const Vec2 from = five.robot(1).node;
  const CollisionWorld five_world(five, inst), grid_world(grid, inst);
  EXPECT_FALSE(has_grasp(five, five_world, IkSolver(five), inst, 1, 0, from));
  EXPECT_TRUE(has_grasp(grid, grid_world, IkSolver(grid), inst, 1, 0, from));
}

// The ORP–motion agreement on a fixed set (the first 12 instances of the
// paper-v4 protocol's N = 12 set, in its scene): the fraction of T-graph-accessible picks that have
// a collision-free grasp, pinned for the five-yaw set and for the grid (which
// finds every grasp the five-yaw set finds, and more).  Before anything is
// relocated: the picks a run starts with.
TEST(Grasps, OrpMotionAgreementOnAFixedSet) {
  const InstanceSet set = load_instances(std::string(DUET_SOURCE_DIR) + "/paper_results/paper-v4/instances/instances-n12.json");
  const std::vector<Instance> first(set.instances.begin(), set.instances.begin() + 12);
  Scene five = set.scene, grid = set.scene;
  grid.grasps = GraspSampling{};
  const Agreement a = orp_motion_agreement(five, first), b = orp_motion_agreement(grid, first);
  EXPECT_EQ(a.accessible, b.accessible);
  EXPECT_GE(b.graspable, a.graspable);
  // Pinned (this commit): 76 / 85 (89 %) with five yaws, 84 / 85 (99 %) with the grid.
  EXPECT_EQ(a.accessible, 85);
  EXPECT_EQ(a.graspable, 76);
  EXPECT_EQ(b.graspable, 84);
}

}  // namespace
}  // namespace duet
