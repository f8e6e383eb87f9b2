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

/// How far a grasped object is lifted straight up before it is carried, and
/// lowered straight down onto its slot: clear of the hand's safety margin.
inline constexpr double kLiftHeight = 0.02;  // m

/// Whether a horizontal pose has the hand turned half a turn about its
/// approach axis (its x axis up): the roll, which a pick fixes for the place.
bool flipped(const Eigen::Isometry3d& pose);

/// Grasp candidates of object `o` approached from `from` (the previous node
/// of the robot's T-graph path): at the object's centre, at grasp height,
/// each yaw perturbation with both rolls.
std::vector<Eigen::Isometry3d> grasp_candidates(const Scene& scene, const Object& o, Vec2 from);

/// Place candidates at a slot (its table top at slot.z), approached from the
/// robot's base, with the hand's roll of the grasp (`flip`): the object held
/// at grasp height keeps its axis vertical, pointing up, and its base rests
/// on the table (DESIGN §8).
std::vector<Eigen::Isometry3d> place_candidates(const Scene& scene, int robot, const Vec3& slot, bool flip);

/// A pose moved straight up by `dz`.
Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz);

/// The standby pose of a robot: above its robot node at grasp height, facing into the shelf;
/// `flip`: with the hand's other roll (a carrying standby after such a grasp).
Eigen::Isometry3d standby_pose(const Scene& scene, int robot, bool flip = false);

}  // namespace duet
