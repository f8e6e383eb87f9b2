#include "planners/motion/grasps.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace duet {
namespace {

// The TCP holding an object whose axis is at `centre` (its base's height plus
// hold.height), approached along the floor direction `approach` turned by `yaw`.
Eigen::Isometry3d holding(const Eigen::Vector3d& centre, Vec2 approach, double yaw, const Hold& hold) {
  Eigen::Isometry3d t = horizontal_pose(centre, approach, yaw, hold.flip);
  t.translation() -= hold.depth * t.linear().col(2);  // short of the axis, toward the near side
  return t;
}

// Multiples of `step` from 0 up to `max`, and `max` itself: a grid of that
// resolution that covers [0, max] with both ends.
std::vector<double> steps_to(double max, double step) {
  std::vector<double> out{0.0};
  for (int k = 1; k * step < max - 1e-12; ++k) out.push_back(k * step);
  if (max > 1e-12) out.push_back(max);
  return out;
}

}  // namespace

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

std::vector<std::pair<double, int>> grasp_heights(const Scene& scene, const GraspSampling& g, double h) {
  const double lo = g.floor_clearance, hi = std::max(lo, h - g.top_clearance);
  const double nominal = std::clamp(scene.grasp_height, lo, hi);
  std::vector<std::pair<double, int>> out{{nominal, 0}};
  // Upward and downward from the nominal height, each ending at the range's end.
  for (const double sign : {1.0, -1.0}) {
    const double end = sign > 0 ? hi : lo;
    const std::vector<double> offsets = steps_to(std::abs(end - nominal), g.height_step);
    for (std::size_t k = 1; k < offsets.size(); ++k) out.push_back({nominal + sign * offsets[k], static_cast<int>(k)});
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  return out;
}

std::vector<Grasp> grasp_candidates(const Scene& scene, const Object& o, Vec2 from) {
  Vec2 approach{o.x - from.x, o.y - from.y};
  if (approach.x == 0.0 && approach.y == 0.0) approach = Vec2{0.0, 1.0};
  std::vector<Grasp> out;
  if (!scene.grasps) {
    for (double yaw : grasp_yaws())
      for (bool flip : {false, true}) {
        const Hold hold{scene.grasp_height, 0.0, flip};
        out.push_back(Grasp{holding({o.x, o.y, hold.height}, approach, yaw, hold), hold, 0});
      }
    return out;
  }
  const GraspSampling& g = *scene.grasps;
  const double to_rad = std::numbers::pi / 180.0;
  // Yaws 0, +s, -s, +2s, -2s, ... with the arc's ends; their cost is the step count.
  std::vector<std::pair<double, int>> yaws;
  const std::vector<double> arc = steps_to(g.yaw_arc_deg, g.yaw_step_deg);
  for (std::size_t k = 0; k < arc.size(); ++k) {
    yaws.push_back({arc[k] * to_rad, static_cast<int>(k)});
    if (k > 0) yaws.push_back({-arc[k] * to_rad, static_cast<int>(k)});
  }
  const std::vector<double> depths = steps_to(g.depth_max, g.depth_step);
  for (const auto& [height, height_cost] : grasp_heights(scene, g, o.h))
    for (std::size_t d = 0; d < depths.size(); ++d)
      for (const auto& [yaw, yaw_cost] : yaws)
        for (bool flip : {false, true}) {
          const Hold hold{height, depths[d], flip};
          out.push_back(Grasp{holding({o.x, o.y, height}, approach, yaw, hold), hold,
                              height_cost + static_cast<int>(d) + yaw_cost});
        }
  std::stable_sort(out.begin(), out.end(), [](const Grasp& a, const Grasp& b) { return a.cost < b.cost; });
  return out;
}

std::vector<Eigen::Isometry3d> grasp_poses(const std::vector<Grasp>& grasps) {
  std::vector<Eigen::Isometry3d> out;
  for (const Grasp& g : grasps) out.push_back(g.pose);
  return out;
}

std::vector<Eigen::Isometry3d> place_candidates(const Scene& scene, int robot, const Vec3& slot, const Hold& hold) {
  const RobotSetup& r = scene.robot(robot);
  const Vec2 approach{slot.x - r.base.x, slot.y - r.base.y};
  std::vector<Eigen::Isometry3d> out;
  for (double yaw : grasp_yaws()) out.push_back(holding({slot.x, slot.y, slot.z + hold.height}, approach, yaw, hold));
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
