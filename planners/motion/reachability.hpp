// Scene calibration (DESIGN §3, §4): standby configurations from IK, and the
// reach grid the sampler draws targets from — the grid points where a
// horizontal grasp approaching from the robot node has a collision-free IK
// solution in the empty shelf (the other arm at standby).  Deterministic:
// fixed IK seeds, no clocks.
#pragma once

#include <optional>
#include <string>

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "planners/motion/ik.hpp"

namespace duet {

class CollisionWorld;

/// Whether robot `robot` has a collision-free horizontal grasp at floor point p
/// (approach from its robot node, the five-yaw set of grasp_candidates whatever
/// the scene's grasp grid), other arms
/// at their standby configurations, nothing in the shelf.
bool grasp_reachable(const Scene& scene, const IkSolver& ik, int robot, Vec2 p);

/// Whether `robot` can grasp object `object` of `instance` approaching from
/// `from`: some grasp candidate (grasp_candidates, tried in cost order) has an
/// IK solution clear of everything, with the hand allowed to enclose the
/// object and every arm at its standby configuration.
bool has_grasp(const Scene& scene, const CollisionWorld& world, const IkSolver& ik, const Instance& instance, int robot,
               int object, Vec2 from);

/// The ORP–motion agreement of a scene on an instance set (DESIGN §14):
/// of the picks the T-graph calls accessible before anything is relocated
/// (every robot, every object it can access), how many have a grasp
/// (has_grasp).  What the planar rule promises and the arm can start.
struct Agreement {
  int accessible = 0;
  int graspable = 0;
  double fraction() const { return accessible ? static_cast<double>(graspable) / accessible : 1.0; }
};
Agreement orp_motion_agreement(const Scene& scene, const std::vector<Instance>& instances);

/// The standby configuration of a robot: the IK solution of its standby pose
/// nearest the scene's current standby that keeps panda::kStandbyLimitMargin
/// from every joint limit and is collision-free with the other arms' standby.
std::optional<JointVector> calibrate_standby(const Scene& scene, int robot);

/// DESIGN §3's physical limits that need the collision world (core checks
/// the rest on load): with every robot at its standby configuration, no arm
/// touches itself, the shelf, a place table or another arm.  Throws
/// InputError naming `file` and `pointer` + "/robots/<i>/standby".
void check_standby_clear(const Scene& scene, const std::string& file, const std::string& pointer = "");

/// The scene with calibrated standby configurations and a reach grid of the
/// given spacing over the shelf floor.  Throws std::runtime_error if a robot
/// has no standby solution.
Scene calibrate_scene(Scene scene, double spacing = 0.05);

}  // namespace duet
