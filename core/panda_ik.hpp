// Closed-form inverse kinematics of the Franka Emika Panda with q7 as the free
// parameter (He & Liu, "Analytical inverse kinematics for Franka Emika Panda",
// ICCMA 2021), written from the geometry of the DH table in core/panda.hpp.
//
// For a fixed q7 the flange pose fixes the wrist centre W (the common origin
// of frames 5 and 6) and the axis z6.  The shoulder S, the elbow O4 and W lie
// in the plane normal to joint 4's axis, and the triangle S-O4-W depends on q4
// alone: |SW| gives q4.  The plane swivels about SW; the forearm axis z5 lies
// in it at a fixed angle, and z5 must be normal to z6, which leaves two
// swivel angles.  Each gives the elbow frame, and with it two shoulder
// branches (q1, q2) and (q1 + pi, -q2), then q3, q5 and q6 uniquely.  So a q7
// gives up to 4 solutions per q4 root (2 q4 roots in general, rarely both
// inside q4's range).
#pragma once

#include <Eigen/Geometry>

#include <vector>

#include "core/scene.hpp"

namespace duet::panda {

/// Every configuration with joint 7 at `q7` whose tool centre point has the
/// pose `tcp` (in the base frame).  Joint limits are not applied; angles are
/// wrapped to (-pi, pi].  `q1_hint` is used for q1 at the shoulder
/// singularity (z3 vertical), where q1 and q3 are not separable.
std::vector<JointVector> ik_closed_form(const Eigen::Isometry3d& tcp, double q7, double q1_hint = 0.0);

/// The flange pose for a tool-centre-point pose (both in the base frame).
Eigen::Isometry3d flange_from_tcp(const Eigen::Isometry3d& tcp);

}  // namespace duet::panda
