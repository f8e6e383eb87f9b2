#include "core/scene.hpp"

#include <cmath>

namespace duet {
namespace {

// Franka datasheet limits (shared/reference/panda.md, "Joint limits").
constexpr JointVector kPandaVelocity{2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
constexpr JointVector kPandaAcceleration{15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
// Franka's "ready" pose; the calibrated standby of the motion issue replaces it.
constexpr JointVector kReady{0.0, -0.785398163397448, 0.0, -2.356194490192345,
                             0.0, 1.570796326794897, 0.785398163397448};

Scene paper_scene() {
  Scene s;
  s.name = "paper";
  // Shelf interior of the paper (§V): 1.1 m x 0.5 m x 0.85 m, ceiling closed.
  s.shelf = Shelf{1.1, 0.5, 0.85, 0.02};
  // Two Pandas side by side in front of the opening, facing +y; the shelf
  // floor 0.40 m above their mounting plane (DESIGN §3).  Robot 1 is the left one.
  for (int id = 1; id <= 2; ++id) {
    const double side = id == 1 ? -1.0 : 1.0;
    RobotSetup r;
    r.id = id;
    r.base = Vec3{side * 0.30, -0.25, -0.40};
    r.base_yaw = 1.570796326794897;  // the base's x axis points into the shelf (+y)
    r.standby = kReady;
    r.node = Vec2{side * 0.30, -0.05};
    // Slots on a table beside each robot, outside the shelf, on its own side.
    for (int k = 0; k < 4; ++k)
      r.place_slots.push_back(Vec3{side * (0.75 + 0.1 * (k / 2)), -0.35 + 0.15 * (k % 2), 0.0});
    s.robots.push_back(r);
  }
  s.limits = JointLimits{kPandaVelocity, kPandaAcceleration, 1.0, 1.0};
  return s;
}

}  // namespace

std::vector<std::string> scene_preset_names() { return {"paper"}; }

std::optional<Scene> scene_preset(std::string_view name) {
  if (name == "paper") return paper_scene();
  return std::nullopt;
}

bool inside_shelf(const Shelf& shelf, Vec2 p, double r) {
  const double half = shelf.width / 2.0;
  return p.x - r >= -half && p.x + r <= half && p.y - r >= 0.0 && p.y + r <= shelf.depth;
}

bool in_workspace(const Scene& scene, int robot_id, Vec2 p) {
  const RobotSetup& robot = scene.robot(robot_id);
  const WorkspaceModel& w = scene.workspace;
  const double half = scene.shelf.width / 2.0;
  if (p.x < -half + w.wall_clearance || p.x > half - w.wall_clearance) return false;
  if (p.y < 0.0 || p.y > scene.shelf.depth) return false;
  const double dx = p.x - robot.base.x;
  const double dy = p.y - robot.base.y;
  return dx * dx + dy * dy <= w.reach * w.reach;
}

}  // namespace duet
