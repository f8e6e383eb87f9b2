// Poses of the tool centre point for the paper's action primitives (§III):
// horizontal grasps approaching along a T-graph edge (the scene's grasp
// sampling, core/scene.hpp GraspSampling), place poses at the slots outside
// the shelf holding the object as it was grasped, and the standby pose above
// the robot node.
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

/// How the hand holds an object: the TCP `height` above the object's base,
/// `depth` short of its axis along the approach, the hand's roll (`flip`).
struct Hold {
  double height = 0.0;
  double depth = 0.0;
  bool flip = false;
  friend bool operator==(const Hold&, const Hold&) = default;
};

/// A grasp candidate: the TCP pose, how it holds the object, and its cost
/// (candidates of lower cost are tried first; DESIGN §8).
struct Grasp {
  Eigen::Isometry3d pose;
  Hold hold;
  int cost = 0;
};

/// Grasp candidates of object `o` approached from `from` (the previous node
/// of the robot's T-graph path), in order of cost: the scene's grasp grid
/// (GraspSampling), or without one the five yaw perturbations (grasp_yaws)
/// with both rolls at grasp_height on the axis, all of cost 0.
std::vector<Grasp> grasp_candidates(const Scene& scene, const Object& o, Vec2 from);
/// Their poses, in the same order.
std::vector<Eigen::Isometry3d> grasp_poses(const std::vector<Grasp>& grasps);

/// The heights a grasp grid tries for an object of height h, nominal
/// (closest to grasp_height) first and the others by distance from it: from
/// floor_clearance to h − top_clearance, every height_step from grasp_height
/// (clamped into the range) and the range's ends.  Their cost is their index
/// distance from the nominal one.
std::vector<std::pair<double, int>> grasp_heights(const Scene& scene, const GraspSampling& g, double h);

/// Place candidates at a slot (its table top at slot.z), approached from the
/// robot's base, holding the object as it was grasped (`hold`): its axis
/// vertical, pointing up, at the slot, and its base on the table (DESIGN §8).
std::vector<Eigen::Isometry3d> place_candidates(const Scene& scene, int robot, const Vec3& slot, const Hold& hold);

/// A pose moved straight up by `dz`.
Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz);

/// The standby pose of a robot: above its robot node at grasp height, facing into the shelf;
/// `flip`: with the hand's other roll (a carrying standby after such a grasp).
Eigen::Isometry3d standby_pose(const Scene& scene, int robot, bool flip = false);

}  // namespace duet
