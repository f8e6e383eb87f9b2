// The cost Ceres minimizes to time a path (DESIGN §8): a clamped cubic
// spline through the waypoints, its knot intervals h = exp(u) the unknowns.
//
// Residuals, n segments and `dof` coordinates, n + 4 n dof of them:
// - sqrt(h_i) for each segment (their squares sum to the duration);
// - for each coordinate and segment, squared-hinge penalties on the velocity
//   at the segment's middle and at its end knot, and on the acceleration at
//   both ends (a smooth hinge: Levenberg-Marquardt needs derivatives that do
//   not jump where a limit becomes active).
//
// Two cost functions give the same residuals: the analytic one, whose
// Jacobian comes from differentiating the spline's tridiagonal knot-velocity
// system (one extra solve per interval and coordinate), and Ceres' automatic
// differentiation of the same code, kept as the reference for the tests and
// the benchmark's ratio (docs/benchmarks.md).
#pragma once

#include <cstddef>
#include <vector>

#include "planners/timing/time_parametrization.hpp"

namespace ceres {
class CostFunction;
}

namespace duet {

/// Knot velocities (zero at both ends) of the clamped cubic spline through
/// `points`, coordinate j, knot intervals h: the C2 conditions, solved by the
/// Thomas algorithm.
void knot_velocities(const std::vector<std::vector<double>>& points, const double* h, std::size_t j,
                     std::vector<double>& v);

/// Number of residuals of the timing cost.
std::size_t timing_residual_count(std::size_t segments, std::size_t dof);

/// The timing cost of `points` (which, like `limits`, must outlive it), with
/// one parameter block of points.size() - 1 log intervals.  `analytic` false:
/// automatic differentiation.  The caller owns the result (Ceres' Problem
/// takes it over).
ceres::CostFunction* make_timing_cost(const std::vector<std::vector<double>>& points, const PathLimits& limits,
                                      bool analytic);

}  // namespace duet
