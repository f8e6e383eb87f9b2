// The collision world of one run (DESIGN §8), checked with FCL 0.7.
//
// The shelf (floor, ceiling, side and back walls) and the objects are the
// environment, in a dynamic AABB tree.  Each arm is the Panda's capsules plus
// the hand and the open fingers (core/panda.hpp), inflated by a safety margin
// for the environment and the other arm; self-collision uses the raw capsules
// of non-adjacent links.  A carried object rides with its hand.  Not thread
// safe: each run owns its world.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/instance.hpp"
#include "core/object_set.hpp"
#include "core/scene.hpp"

namespace duet {

/// One arm at one configuration.
struct ArmPose {
  int robot = 1;
  JointVector q{};
};

/// A contact that is allowed: the hand and fingers of `robot` may touch
/// `object` (the approach of a pick, the retreat after a place).
struct Exemption {
  int robot = 0;
  int object = -1;
};

/// Safety margins (metres) added to the collision geometry.
struct CollisionMargins {
  double links = 0.005; // arm capsules (franka_ros's are coarse already), against the environment and the other arm
  double hand = 0.002;  // hand capsules and finger boxes, against the environment and the other arm
};

class CollisionWorld {
 public:
  CollisionWorld(const Scene& scene, const Instance& instance, CollisionMargins margins = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// Takes objects out of the world altogether (relocated, not modelled further).
  void remove_objects(const ObjectSet& objects);
  /// `robot` grasps `object` with its hand at configuration q: from now on the
  /// object keeps its pose relative to the hand.
  void grasp(int robot, int object, const JointVector& q);
  /// `robot` opens its hand at configuration q: the object stays where it is
  /// and is an obstacle from then on.
  void release(int robot, const JointVector& q);
  /// The object carried by `robot`, or -1.
  int carried_by(int robot) const;
  /// World pose of an object's centre (not meaningful for removed objects).
  Eigen::Isometry3d object_pose(int object) const;

  /// Whether the arms are free of self, arm–arm and environment collisions.
  /// `exempt_object` >= 0 lets the hand and fingers of `exempt_robot` touch
  /// that object (the approach of a pick, DESIGN §8).
  bool valid(std::span<const ArmPose> arms, std::span<const Exemption> exempt = {}) const;
  bool valid(std::span<const ArmPose> arms, int exempt_robot, int exempt_object) const {
    const Exemption e{exempt_robot, exempt_object};
    return valid(arms, std::span(&e, 1));
  }
  /// As valid(), but names the first contact found ("" if none): for
  /// diagnostics and tests, e.g. "robot 1 link 3 / robot 1 hand".
  std::string first_contact(std::span<const ArmPose> arms, std::span<const Exemption> exempt = {}) const;
  std::string first_contact(std::span<const ArmPose> arms, int exempt_robot, int exempt_object) const {
    const Exemption e{exempt_robot, exempt_object};
    return first_contact(arms, std::span(&e, 1));
  }

  /// World pose of the tool centre point of `robot` at q.
  Eigen::Isometry3d tcp_in_world(int robot, const JointVector& q) const;

  const Scene& scene() const;
  const Instance& instance() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace duet
