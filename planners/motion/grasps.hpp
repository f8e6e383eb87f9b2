// Poses of the tool centre point for the paper's action primitives (§III):
// horizontal grasps approaching along a T-graph edge, place poses at the
// slots outside the shelf, and the standby pose above the robot node.
#pragma once

#include <Eigen/Geometry>

#include <vector>

#include "core/geometry.hpp"
#include "core/instance.hpp"
#include "core/scene.hpp"

namespace duet {

/// A horizontal TCP pose at `position`: the hand's z axis (approach) along
/// the floor-plane direction `approach` turned by `yaw`, the fingers opening
/// horizontally; `flip` turns the hand half a turn about its approach axis.
Eigen::Isometry3d horizontal_pose(const Eigen::Vector3d& position, Vec2 approach, double yaw = 0.0, bool flip = false);

/// Yaw perturbations tried for each grasp, in order (rad).
const std::vector<double>& grasp_yaws();

/// Grasp candidates of object `o` approached from `from` (the previous node
/// of the robot's T-graph path): at the object's centre, at grasp height.
std::vector<Eigen::Isometry3d> grasp_candidates(const Scene& scene, const Object& o, Vec2 from);

/// Place candidates at a slot (its table top at slot.z): the object's base on
/// the table, approached from the robot's base.
std::vector<Eigen::Isometry3d> place_candidates(const Scene& scene, int robot, const Vec3& slot);

/// The standby pose of a robot: above its robot node at grasp height, facing into the shelf.
Eigen::Isometry3d standby_pose(const Scene& scene, int robot);

}  // namespace duet
