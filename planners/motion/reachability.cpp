#include "planners/motion/reachability.hpp"

#include <cmath>
#include <stdexcept>

#include "planners/motion/collision_world.hpp"
#include "core/json_io.hpp"
#include "core/panda.hpp"
#include "planners/motion/grasps.hpp"
#include "core/tgraph.hpp"

namespace duet {
namespace {

Instance empty_shelf() {
  Instance inst;
  inst.id = "empty";
  return inst;
}

// Arms at standby, with robot `robot` at q.
std::vector<ArmPose> arms_with(const Scene& scene, int robot, const JointVector& q) {
  std::vector<ArmPose> arms;
  for (const RobotSetup& r : scene.robots) arms.push_back(ArmPose{r.id, r.id == robot ? q : r.standby});
  return arms;
}

}  // namespace

bool grasp_reachable(const Scene& scene, const IkSolver& ik, int robot, Vec2 p) {
  const CollisionWorld world(scene, empty_shelf());
  const Object probe{0, p.x, p.y, 0.03, 0.1};
  const auto check = [&](const JointVector& q) { return world.valid(arms_with(scene, robot, q)); };
  // The five-yaw set whatever the scene's grasp grid: the grid is the sampler's
  // workspace, which should not move with the pick's grasp model (docs/decisions.md,
  // "Grasps sampled at a stated resolution").
  Scene five = scene;
  five.grasps.reset();
  for (const Eigen::Isometry3d& pose : grasp_poses(grasp_candidates(five, probe, scene.robot(robot).node)))
    if (ik.solve(robot, pose, scene.robot(robot).standby, check)) return true;
  return false;
}

bool has_grasp(const Scene& scene, const CollisionWorld& world, const IkSolver& ik, const Instance& instance, int robot,
               int object, Vec2 from) {
  const Object& o = instance.objects[static_cast<std::size_t>(object)];
  const Exemption exempt{robot, object};
  const auto check = [&](const JointVector& q) { return world.valid(arms_with(scene, robot, q), std::span(&exempt, 1)); };
  for (const Grasp& g : grasp_candidates(scene, o, from))
    if (ik.solve(robot, g.pose, scene.robot(robot).standby, check)) return true;
  return false;
}

Agreement orp_motion_agreement(const Scene& scene, const std::vector<Instance>& instances) {
  const IkSolver ik(scene);
  Agreement out;
  for (const Instance& inst : instances) {
    const CollisionWorld world(scene, inst);
    const Clutter clutter(inst, scene);
    for (const RobotSetup& r : scene.robots)
      for (int o = 0; o < inst.object_count(); ++o) {
        const auto from = clutter.approach_from(r.id, o, {}, {});
        if (!from) continue;
        ++out.accessible;
        if (has_grasp(scene, world, ik, inst, r.id, o, *from)) ++out.graspable;
      }
  }
  return out;
}

std::optional<JointVector> calibrate_standby(const Scene& scene, int robot) {
  // Strictly inside the joint limits, by panda::kStandbyLimitMargin.
  const IkSolver ik(scene, IkOptions{IkOptions{}.q7_step, panda::kStandbyLimitMargin});
  const CollisionWorld world(scene, empty_shelf());
  const auto check = [&](const JointVector& q) { return world.valid(arms_with(scene, robot, q)); };
  return ik.solve(robot, standby_pose(scene, robot), scene.robot(robot).standby, check);
}

void check_standby_clear(const Scene& scene, const std::string& file, const std::string& pointer) {
  const CollisionWorld world(scene, empty_shelf());
  std::vector<ArmPose> arms;
  for (const RobotSetup& r : scene.robots) {
    arms.push_back(ArmPose{r.id, r.standby});
    // Each arm alone, then against the arms before it.
    const std::string alone = world.first_contact(std::span(&arms.back(), 1));
    const std::string together = alone.empty() ? world.first_contact(arms) : alone;
    if (!together.empty())
      throw InputError(file, pointer + "/robots/" + std::to_string(r.id - 1) + "/standby",
                       "robot " + std::to_string(r.id) + "'s standby configuration is not collision-free (" + together +
                           ")");
  }
}

Scene calibrate_scene(Scene scene, double spacing) {
  {
    for (RobotSetup& r : scene.robots) {
      const auto q = calibrate_standby(scene, r.id);
      if (!q) throw std::runtime_error("robot " + std::to_string(r.id) + " has no collision-free standby configuration");
      r.standby = *q;
    }
  }
  const IkSolver ik(scene);
  WorkspaceModel& w = scene.workspace;
  w.kind = "reach_grid";
  w.spacing = spacing;
  w.origin = Vec2{-scene.shelf.width / 2, 0.0};
  w.nx = static_cast<int>(std::floor(scene.shelf.width / spacing + 1e-9)) + 1;
  w.ny = static_cast<int>(std::floor(scene.shelf.depth / spacing + 1e-9)) + 1;
  w.reachable.clear();
  for (const RobotSetup& r : scene.robots) {
    std::string flags;
    for (int iy = 0; iy < w.ny; ++iy)
      for (int ix = 0; ix < w.nx; ++ix) {
        const Vec2 p{w.origin.x + ix * spacing, w.origin.y + iy * spacing};
        flags += grasp_reachable(scene, ik, r.id, p) ? '#' : '.';
      }
    w.reachable.push_back(flags);
  }
  return scene;
}

}  // namespace duet
