#include "planners/timing/timing_cost.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace duet {
namespace {

using Path = std::vector<std::vector<double>>;

constexpr double kPenalty = 30.0;   // weight of a limit's hinge against the duration
constexpr double kSharpness = 40.0; // of the softplus hinge

// The knot-velocity system of coordinate j, rows for knots 1..n-1 (m = n - 1
// of them): h_{k+1} v_k + 2 (h_k + h_{k+1}) v_{k+1} + h_k v_{k+2} = d_k.  The
// Thomas algorithm in two halves, so that the analytic cost can keep the
// factorization; templated for Ceres' jets.  Forward elimination: the
// diagonal b, the multipliers w (w[0] unused) and, if d is not null, the
// right side, in place.
template <class T>
void eliminate(const Path& p, const T* h, std::size_t j, std::size_t m, T* b, T* w, T* d) {
  for (std::size_t k = 0; k < m; ++k) {
    const T h0 = h[k], h1 = h[k + 1];
    b[k] = T(2) * (h0 + h1);
    if (d) d[k] = T(3) * (h1 * T(p[k + 1][j] - p[k][j]) / h0 + h0 * T(p[k + 2][j] - p[k + 1][j]) / h1);
  }
  for (std::size_t k = 1; k < m; ++k) {
    w[k] = h[k + 1] / b[k - 1];
    b[k] = b[k] - w[k] * h[k - 1];
    if (d) d[k] = d[k] - w[k] * d[k - 1];
  }
}

// Back substitution into v_1..v_m (v has m + 2 entries, its ends untouched).
template <class T>
void back_substitute(const T* h, const T* b, const T* d, std::size_t m, T* v) {
  v[m] = d[m - 1] / b[m - 1];
  for (std::size_t k = m - 1; k-- > 0;) v[k + 1] = (d[k] - h[k] * v[k + 2]) / b[k];
}

template <class T>
void solve_knot_velocities(const Path& p, const T* h, std::size_t j, std::vector<T>& v) {
  const std::size_t n = p.size() - 1;  // segments
  v.assign(n + 1, T(0));
  if (n < 2) return;
  const std::size_t m = n - 1;  // unknowns v_1 .. v_{n-1}
  std::vector<T> b(m), w(m), d(m);
  eliminate(p, h, j, m, b.data(), w.data(), d.data());
  back_substitute(h, b.data(), d.data(), m, v.data());
}

// The four limited quantities of a segment (dq, interval h, end velocities
// v0, v1): the velocity at its middle (it stands in for the interior
// extremum, smoothly), at its end, and the acceleration at both ends.
template <class T>
std::array<T, 4> segment_quantities(const T& dq, const T& h, const T& v0, const T& v1) {
  const T a2 = (T(3) * dq / h - T(2) * v0 - v1) / h;
  const T a3 = (v0 + v1 - T(2) * dq / h) / (h * h);
  const T mid = v0 + (h / T(2)) * (T(2) * a2 + T(3) * a3 * h / T(2));
  return {mid, v1, T(2) * a2, T(2) * a2 + T(6) * a3 * h};
}

// The residuals, for doubles (the analytic cost's values) and jets (the
// automatic differentiation).
struct TimingResiduals {
  const Path* p;
  const PathLimits* limits;
  template <class T>
  bool operator()(T const* const* params, T* r) const {
    using std::abs;
    using std::exp;
    using std::log;
    using std::sqrt;
    const std::size_t n = p->size() - 1, dof = p->front().size();
    std::vector<T> h(n);
    for (std::size_t i = 0; i < n; ++i) h[i] = exp(params[0][i]);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) r[k++] = sqrt(h[i]);
    std::vector<T> v;
    auto hinge = [](const T& x) {
      const T z = T(kSharpness) * x;
      return (z > T(30) ? z : log(T(1) + exp(z))) / T(kSharpness);
    };
    for (std::size_t j = 0; j < dof; ++j) {
      solve_knot_velocities(*p, h.data(), j, v);
      const double vl = limits->velocity[j], al = limits->acceleration[j];
      for (std::size_t i = 0; i < n; ++i) {
        const std::array<T, 4> y = segment_quantities(T((*p)[i + 1][j] - (*p)[i][j]), h[i], v[i], v[i + 1]);
        const double limit[4] = {vl, vl, al, al};
        for (std::size_t e = 0; e < 4; ++e) r[k++] = T(kPenalty) * hinge(abs(y[e]) / T(limit[e]) - T(1));
      }
    }
    return true;
  }
};

// One residual r = kPenalty * hinge(|y| / limit - 1) and its slope dr/dy,
// as Ceres' jets take it (|y|' = +1 at y = 0).
struct Hinge {
  double value, slope;
};
Hinge hinge(double y, double limit) {
  const double z = kSharpness * (std::abs(y) / limit - 1.0);
  const double e = z > 30 ? 0.0 : std::exp(z);
  const double one_plus = 1.0 + e;  // exactly 1 far inside a limit (z < -37): log 0, no call
  const double value = (z > 30 ? z : one_plus == 1.0 ? 0.0 : std::log(one_plus)) / kSharpness;
  const double logistic = z > 30 ? 1.0 : e / one_plus;
  return {kPenalty * value, kPenalty * logistic * (y < 0 ? -1.0 : 1.0) / limit};
}

// The analytic cost.  Values first: the knot velocities of each coordinate
// (the same operations as solve_knot_velocities), then the hinges and their
// slopes.  Ceres asks for the Jacobian at the point whose residuals it has
// just accepted, so the values of the last point are kept (the exp and log
// of the hinges are most of the work).  Then the Jacobian: the knot system
// A(h) v = d(h) (rows for knots 1..n-1) factored once per coordinate, and
// dv/dh_s = A^-1 (d'(h) - A'(h) v), whose right side has at most two entries
// (the rows of knots s and s + 1): one more tridiagonal solve per interval,
// all n of them together so that the inner loops run across columns.
class AnalyticTimingCost final : public ceres::CostFunction {
 public:
  AnalyticTimingCost(const Path& p, const PathLimits& limits)
      : p_(p), limits_(limits), n_(p.size() - 1), dof_(p.front().size()) {
    mutable_parameter_block_sizes()->push_back(static_cast<int>(n_));
    const std::size_t rows = timing_residual_count(n_, dof_), m = n_ >= 2 ? n_ - 1 : 0;
    set_num_residuals(static_cast<int>(rows));
    u_.resize(n_);
    h_.resize(n_);
    v_.resize(dof_ * (n_ + 1));
    r_.resize(rows);
    slope_.resize(rows);
    w_.resize(m);
    b_.resize(m);
    d_.resize(m);
    inv_b_.resize(m);
    dv_.resize((n_ + 1) * n_);
  }

  bool Evaluate(double const* const* params, double* r, double** jacobians) const override {
    if (!valid_ || !std::equal(u_.begin(), u_.end(), params[0])) values(params[0]);
    std::copy(r_.begin(), r_.end(), r);
    if (jacobians != nullptr && jacobians[0] != nullptr) jacobian(jacobians[0]);
    return true;
  }

 private:
  double delta(std::size_t i, std::size_t j) const { return p_[i + 1][j] - p_[i][j]; }

  // Forward elimination of coordinate j's knot system (b_, w_; d_ too when `rhs`).
  void factor(std::size_t j, bool rhs) const {
    eliminate(p_, h_.data(), j, b_.size(), b_.data(), w_.data(), rhs ? d_.data() : nullptr);
  }

  // The quantities limited on segment i of coordinate j, as y(h_i, v_i, v_{i+1}).
  struct Quantity {
    double value, by_h, by_v0, by_v1;
  };
  void quantities(std::size_t i, std::size_t j, Quantity q[4]) const {
    const double dq = delta(i, j), hi = h_[i], v0 = v_[j * (n_ + 1) + i], v1 = v_[j * (n_ + 1) + i + 1];
    // The same values as TimingResiduals ...
    const std::array<double, 4> y = segment_quantities(dq, hi, v0, v1);
    // ... whose partials follow from mid = 1.5 dq / h - (v_i + v_{i+1}) / 4,
    // acc0 = 6 dq / h^2 - (4 v_i + 2 v_{i+1}) / h, acc1 = -6 dq / h^2 + (2 v_i + 4 v_{i+1}) / h.
    const double h2 = hi * hi, h3 = h2 * hi;
    q[0] = {y[0], -1.5 * dq / h2, -0.25, -0.25};
    q[1] = {y[1], 0.0, 0.0, 1.0};
    q[2] = {y[2], -12 * dq / h3 + (4 * v0 + 2 * v1) / h2, -4 / hi, -2 / hi};
    q[3] = {y[3], 12 * dq / h3 - (2 * v0 + 4 * v1) / h2, 2 / hi, 4 / hi};
  }

  void values(const double* u) const {
    const std::size_t n = n_, m = b_.size();
    std::copy(u, u + n, u_.begin());
    for (std::size_t i = 0; i < n; ++i) {
      h_[i] = std::exp(u[i]);
      r_[i] = std::sqrt(h_[i]);
    }
    for (std::size_t j = 0; j < dof_; ++j) {
      double* v = &v_[j * (n + 1)];
      std::fill(v, v + n + 1, 0.0);
      if (m > 0) {
        factor(j, true);
        back_substitute(h_.data(), b_.data(), d_.data(), m, v);
      }
      const double vl = limits_.velocity[j], al = limits_.acceleration[j];
      const double limit[4] = {vl, vl, al, al};
      for (std::size_t i = 0; i < n; ++i) {
        Quantity q[4];
        quantities(i, j, q);
        const std::size_t row0 = n + (j * n + i) * 4;
        for (std::size_t e = 0; e < 4; ++e) {
          const Hinge k = hinge(q[e].value, limit[e]);
          r_[row0 + e] = k.value;
          slope_[row0 + e] = k.slope;
        }
      }
    }
    valid_ = true;
  }

  void jacobian(double* J) const {  // row-major, residuals x n
    const std::size_t n = n_, m = b_.size();
    std::fill(J, J + r_.size() * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) J[i * n + i] = 0.5 * r_[i];  // d sqrt(exp u) / du
    const std::vector<double>& h = h_;
    for (std::size_t j = 0; j < dof_; ++j) {
      const double* v = &v_[j * (n + 1)];
      // dv[knot * n + s] = d v_knot / d u_s: all n right sides solved together,
      // so that the inner loops run across independent columns.
      std::fill(dv_.begin(), dv_.end(), 0.0);
      if (m > 0) {
        factor(j, false);
        for (std::size_t k = 0; k < m; ++k) inv_b_[k] = 1.0 / b_[k];
        for (std::size_t s = 0; s < n; ++s) {
          if (s >= 1) {  // knot i = s holds h_s as its h_i
            const std::size_t i = s;
            dv_[i * n + s] = -(v[i - 1] + 2 * v[i] - 3 * (delta(i - 1, j) / h[i - 1] - h[i - 1] * delta(i, j) / (h[i] * h[i])));
          }
          if (s + 1 <= m) {  // knot i = s + 1 holds h_s as its h_{i-1}
            const std::size_t i = s + 1;
            dv_[i * n + s] = -(2 * v[i] + v[i + 1] - 3 * (delta(i, j) / h[i] - h[i] * delta(i - 1, j) / (h[i - 1] * h[i - 1])));
          }
        }
        for (std::size_t k = 1; k < m; ++k) {  // row k of the system is knot k + 1
          double* row = &dv_[(k + 1) * n];
          const double* above = &dv_[k * n];
          for (std::size_t s = 0; s < n; ++s) row[s] -= w_[k] * above[s];
        }
        for (std::size_t s = 0; s < n; ++s) dv_[m * n + s] *= inv_b_[m - 1];
        for (std::size_t k = m - 1; k-- > 0;) {
          double* row = &dv_[(k + 1) * n];
          const double* below = &dv_[(k + 2) * n];
          for (std::size_t s = 0; s < n; ++s) row[s] = (row[s] - h[k] * below[s]) * inv_b_[k];
        }
        for (std::size_t knot = 1; knot <= m; ++knot)
          for (std::size_t s = 0; s < n; ++s) dv_[knot * n + s] *= h[s];  // dh_s / du_s = h_s
      }
      for (std::size_t i = 0; i < n; ++i) {
        Quantity q[4];
        quantities(i, j, q);
        const std::size_t row0 = n + (j * n + i) * 4;
        for (std::size_t e = 0; e < 4; ++e) {
          const double slope = slope_[row0 + e];
          if (slope == 0.0) continue;
          double* row = J + (row0 + e) * n;
          const double a = slope * q[e].by_v0, b = slope * q[e].by_v1;
          const double* d0 = &dv_[i * n];
          const double* d1 = &dv_[(i + 1) * n];
          for (std::size_t s = 0; s < n; ++s) row[s] = a * d0[s] + b * d1[s];
          row[i] += slope * q[e].by_h * h[i];
        }
      }
    }
  }

  const Path& p_;
  const PathLimits& limits_;
  std::size_t n_, dof_;
  // The last point's values, and scratch (Ceres evaluates one cost function from one thread here).
  mutable bool valid_ = false;
  mutable std::vector<double> u_, h_, v_, r_, slope_, w_, b_, d_, inv_b_, dv_;
};

}  // namespace

void knot_velocities(const Path& points, const double* h, std::size_t j, std::vector<double>& v) {
  solve_knot_velocities(points, h, j, v);
}

std::size_t timing_residual_count(std::size_t segments, std::size_t dof) { return segments + 4 * segments * dof; }

ceres::CostFunction* make_timing_cost(const Path& points, const PathLimits& limits, bool analytic) {
  if (analytic) return new AnalyticTimingCost(points, limits);
  auto* cost = new ceres::DynamicAutoDiffCostFunction<TimingResiduals, 8>(new TimingResiduals{&points, &limits});
  cost->AddParameterBlock(static_cast<int>(points.size() - 1));
  cost->SetNumResiduals(static_cast<int>(timing_residual_count(points.size() - 1, points.front().size())));
  return cost;
}

}  // namespace duet
