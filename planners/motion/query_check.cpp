#include "planners/motion/query_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace duet {

QueryCheck::QueryCheck(const CollisionWorld& world, const MotionQuery& query)
    : world_(world), query_(query), scratch_(kJoints * query.robots.size()) {
  for (int r : query.robots) arms_.push_back(ArmPose{r, {}});
  arms_.insert(arms_.end(), query.fixed.begin(), query.fixed.end());
}

bool QueryCheck::valid(const double* v) const {
  for (std::size_t k = 0; k < query_.robots.size(); ++k)
    for (std::size_t j = 0; j < kJoints; ++j) arms_[k].q[j] = v[kJoints * k + j];
  return world_.valid(arms_, query_.exempt);
}

void QueryCheck::turn_upright(double* v, double lower, double upper) const {
  if (!world_.scene().carried_tilt_max_deg) return;
  for (std::size_t k = 0; k < query_.robots.size(); ++k) {
    const int robot = query_.robots[k];
    if (world_.carried_by(robot) < 0) continue;
    // The object's vertical component is A cos q7 + B sin q7 + C (q7 turns
    // the hand about a fixed axis): three evaluations give A, B, C.
    JointVector q;
    std::copy(v + kJoints * k, v + kJoints * (k + 1), q.begin());
    const auto f = [&](double q7) {
      q[kJoints - 1] = q7;
      return world_.carried_upright_cos(robot, q);
    };
    const double f0 = f(0.0), f90 = f(std::numbers::pi / 2), f180 = f(std::numbers::pi);
    const double a = (f0 - f180) / 2, c = (f0 + f180) / 2, b = f90 - c;
    double best = std::atan2(b, a);  // in [-pi, pi]; the Panda's q7 spans less than a turn
    if (best < lower) best += 2 * std::numbers::pi;
    if (best > upper) best -= 2 * std::numbers::pi;
    if (best >= lower && best <= upper) v[kJoints * k + kJoints - 1] = best;
  }
}

// Checks so that no point of any moving arm moves more than `step` between two.
int QueryCheck::check_count(const double* a, const double* b, double step) const {
  double bound = 0.0;
  for (std::size_t k = 0; k < query_.robots.size(); ++k) {
    double dq[kJoints];
    for (std::size_t j = 0; j < kJoints; ++j) dq[j] = b[kJoints * k + j] - a[kJoints * k + j];
    bound = std::max(bound, displacement_bound(dq));
  }
  return std::max(1, static_cast<int>(std::ceil(bound / step)));
}

bool QueryCheck::segment(const double* a, const double* b, double step) const {
  const std::size_t n = dimension();
  const int count = check_count(a, b, step);
  auto check = [&](int i) {
    const double t = static_cast<double>(i) / count;
    for (std::size_t j = 0; j < n; ++j) scratch_[j] = a[j] + t * (b[j] - a[j]);
    return valid(scratch_.data());
  };
  // The end first, then bisection order (as OMPL's DiscreteMotionValidator):
  // a collision is usually found after a few checks, not at the end of a sweep.
  if (!check(count)) return false;
  std::vector<std::pair<int, int>> intervals{{0, count}};
  for (std::size_t head = 0; head < intervals.size(); ++head) {
    const auto [lo, hi] = intervals[head];
    if (hi - lo < 2) continue;
    const int mid = lo + (hi - lo) / 2;
    if (!check(mid)) return false;
    intervals.push_back({lo, mid});
    intervals.push_back({mid, hi});
  }
  return true;
}

double QueryCheck::valid_fraction(const double* a, const double* b, double step) const {
  const std::size_t n = dimension();
  const int count = check_count(a, b, step);
  for (int i = 1; i <= count; ++i) {
    const double t = static_cast<double>(i) / count;
    for (std::size_t j = 0; j < n; ++j) scratch_[j] = a[j] + t * (b[j] - a[j]);
    if (!valid(scratch_.data())) return static_cast<double>(i - 1) / count;
  }
  return 1.0;
}

}  // namespace duet
