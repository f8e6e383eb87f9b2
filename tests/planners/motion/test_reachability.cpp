// Scene calibration (DESIGN §3-§4): the paper preset's standby and reach grid
// are what calibrate_scene computes, and every point the sampler may choose
// as a target is reachable by both arms.
#include <gtest/gtest.h>

#include "core/random.hpp"
#include "planners/motion/collision_world.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {
namespace {

TEST(Reachability, PresetIsCalibrated) {
  // The standby is what calibration computes, and the stored reach grid agrees
  // with IK on a third of its rows and columns (the whole grid takes ~20 s;
  // `duet calibrate --scene paper` recomputes all of it).
  const Scene preset = *scene_preset("paper");
  const IkSolver ik(preset);
  for (int r = 1; r <= 2; ++r) {
    const auto standby = calibrate_standby(preset, r);
    ASSERT_TRUE(standby);
    for (std::size_t j = 0; j < 7; ++j) EXPECT_NEAR((*standby)[j], preset.robot(r).standby[j], 1e-9);
  }
  const WorkspaceModel& w = preset.workspace;
  ASSERT_EQ(w.kind, "reach_grid");
  int checked = 0;
  for (int r = 1; r <= 2; ++r)
    for (int iy = 0; iy < w.ny; iy += 3)
      for (int ix = r % 3; ix < w.nx; ix += 3) {
        const Vec2 p{w.origin.x + ix * w.spacing, w.origin.y + iy * w.spacing};
        EXPECT_EQ(grasp_reachable(preset, ik, r, p), w.grid_reachable(r, ix, iy)) << "robot " << r << " at " << p.x << ", " << p.y;
        ++checked;
      }
  EXPECT_GT(checked, 50);
}

TEST(Reachability, StandbyIsTheStandbyPose) {
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  for (int r = 1; r <= 2; ++r) {
    const auto [position, angle] = ik.error(r, standby_pose(scene, r), scene.robot(r).standby);
    EXPECT_LT(position, 1e-3);
    EXPECT_LT(angle, 0.01);
  }
  Instance empty;
  empty.id = "empty";
  const CollisionWorld world(scene, empty);
  const ArmPose both[] = {{1, scene.robot(1).standby}, {2, scene.robot(2).standby}};
  EXPECT_EQ(world.first_contact(both), "");
}

TEST(Reachability, TargetRegionIsReachableByBothArms) {
  // Random points the sampler could pick as a target: both arms have a
  // collision-free horizontal grasp there.
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  RandomStream rng(2024);
  int checked = 0;
  while (checked < 40) {
    const Vec2 p{(rng.uniform01() - 0.5) * scene.shelf.width, rng.uniform01() * scene.shelf.depth};
    if (!in_workspace(scene, 1, p) || !in_workspace(scene, 2, p)) continue;
    EXPECT_TRUE(grasp_reachable(scene, ik, 1, p)) << p.x << ", " << p.y;
    EXPECT_TRUE(grasp_reachable(scene, ik, 2, p)) << p.x << ", " << p.y;
    ++checked;
  }
  // The region is a large part of the shelf floor: 47 % with the bases 0.30 m
  // below it and 0.45 m in front (the preset's), about 60 % at 0.40 m and 0.35 m
  // (paper-v4's).
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p{(rng.uniform01() - 0.5) * scene.shelf.width, rng.uniform01() * scene.shelf.depth};
    inside += in_workspace(scene, 1, p) && in_workspace(scene, 2, p);
  }
  EXPECT_GT(inside, 800);
}

}  // namespace
}  // namespace duet

namespace duet {
namespace {

TEST(Reachability, EveryPlaceSlotIsUsableInOrder) {
  // Slots are filled in order (planners/pipeline/motion_run).  With the
  // largest objects (r 0.035 m, h 0.2 m) standing on every earlier slot, each
  // slot still has a collision-free place configuration for both rolls of
  // the hand: the object held upright at the slot, the other arm at standby.
  // (Filled nearest first, the slot behind the first one was never used in
  // the first reproduction's 735 places.)
  const Scene scene = *scene_preset("paper");
  const IkSolver ik(scene);
  for (const RobotSetup& robot : scene.robots) {
    const auto& slots = robot.place_slots;
    ASSERT_EQ(slots.size(), 9u);
    for (std::size_t k = 0; k < slots.size(); ++k)
      for (bool flip : {false, true}) {
        Instance inst;
        inst.id = "slots";
        for (std::size_t i = 0; i <= k; ++i)
          inst.objects.push_back(Object{static_cast<int>(i), slots[i].x, slots[i].y, 0.035, 0.2});
        CollisionWorld world(scene, inst);
        const auto poses = place_candidates(scene, robot.id, slots[k], Hold{scene.grasp_height, 0.0, flip});
        const auto solutions = ik.solutions(robot.id, poses, robot.standby);
        ASSERT_FALSE(solutions.empty()) << "robot " << robot.id << " slot " << k;
        // Object k is the one being placed: it rides in the hand, at the slot.
        world.grasp(robot.id, static_cast<int>(k), solutions.front().q);
        const Exemption support{robot.id, Exemption::kSupport};
        bool usable = false;
        for (const IkSolution& s : solutions) {
          std::vector<ArmPose> arms;
          for (const RobotSetup& other : scene.robots)
            if (other.id != robot.id) arms.push_back(ArmPose{other.id, other.standby});
          arms.push_back(ArmPose{robot.id, s.q});
          if ((usable = world.valid(arms, std::span(&support, 1)))) break;
        }
        EXPECT_TRUE(usable) << "robot " << robot.id << " slot " << k << (flip ? " flipped" : "");
      }
  }
}

}  // namespace
}  // namespace duet
