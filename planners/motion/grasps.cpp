#include "planners/motion/grasps.hpp"

#include <cmath>

namespace duet {

Eigen::Isometry3d horizontal_pose(const Eigen::Vector3d& position, Vec2 approach, double yaw, bool flip) {
  const double heading = std::atan2(approach.y, approach.x) + yaw;
  const Eigen::Vector3d z(std::cos(heading), std::sin(heading), 0.0);  // approach
  Eigen::Vector3d y(-z.y(), z.x(), 0.0);                                // fingers open horizontally
  if (flip) y = -y;
  const Eigen::Vector3d x = y.cross(z);                                 // vertical
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

const std::vector<double>& grasp_yaws() {
  static const std::vector<double> yaws{0.0, 0.25, -0.25, 0.5, -0.5};
  return yaws;
}

std::vector<Eigen::Isometry3d> grasp_candidates(const Scene& scene, const Object& o, Vec2 from) {
  Vec2 approach{o.x - from.x, o.y - from.y};
  if (approach.x == 0.0 && approach.y == 0.0) approach = Vec2{0.0, 1.0};
  std::vector<Eigen::Isometry3d> out;
  for (double yaw : grasp_yaws())
    for (bool flip : {false, true}) out.push_back(horizontal_pose({o.x, o.y, scene.grasp_height}, approach, yaw, flip));
  return out;
}

std::vector<Eigen::Isometry3d> place_candidates(const Scene& scene, int robot, const Vec3& slot, bool flip) {
  const RobotSetup& r = scene.robot(robot);
  const Vec2 approach{slot.x - r.base.x, slot.y - r.base.y};
  std::vector<Eigen::Isometry3d> out;
  for (double yaw : grasp_yaws())
    out.push_back(horizontal_pose({slot.x, slot.y, slot.z + scene.grasp_height}, approach, yaw, flip));
  return out;
}

bool flipped(const Eigen::Isometry3d& pose) { return pose.linear()(2, 0) > 0.0; }

Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz) {
  Eigen::Isometry3d t = pose;
  t.translation().z() += dz;
  return t;
}

Eigen::Isometry3d standby_pose(const Scene& scene, int robot, bool flip) {
  const RobotSetup& r = scene.robot(robot);
  return horizontal_pose({r.node.x, r.node.y, scene.standby_height}, Vec2{0.0, 1.0}, 0.0, flip);
}

}  // namespace duet
