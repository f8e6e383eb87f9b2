// The collision checks of one motion query (internal to planners/motion):
// configurations of the moving robots, concatenated per robot, with the
// fixed arms and the allowed contacts of the query.  No OMPL.
#pragma once

#include <vector>

#include "planners/motion/motion_planner.hpp"

namespace duet {

class QueryCheck {
 public:
  QueryCheck(const CollisionWorld& world, const MotionQuery& query);

  /// Whether configuration v (7 per moving robot) is collision-free.
  bool valid(const double* v) const;
  /// Whether the segment from a (excluded, assumed valid) to b (included) is
  /// collision-free when checked so that no point moves more than `step`
  /// between checks; the end first, then in bisection order.
  bool segment(const double* a, const double* b, double step) const;
  /// The same checks in order from a: the fraction of the segment up to the
  /// last valid check (1 if all are valid).
  double valid_fraction(const double* a, const double* b, double step) const;

  /// Turns the last joint of every moving arm that carries an object, when
  /// the scene bounds carried objects' tilt, to where the object is most
  /// nearly upright (if that lies inside `lower`..`upper`): a sampler's
  /// projection onto the part of the space the bound leaves, which uniform
  /// samples rarely hit.  Nothing otherwise.
  void turn_upright(double* v, double lower, double upper) const;

  std::size_t dimension() const { return kJoints * query_.robots.size(); }  // a stacked configuration

 private:
  int check_count(const double* a, const double* b, double step) const;
  const CollisionWorld& world_;
  const MotionQuery& query_;
  mutable std::vector<ArmPose> arms_;  // the moving arms first, then the fixed ones
  mutable std::vector<double> scratch_;
};

}  // namespace duet
