#include "planners/motion/coordination.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "planners/motion/motion_planner.hpp"

namespace duet {
namespace {

// One arm sampled on the time grid: configurations at l * dt (l = 0..n, the
// last at the goal) and the cumulative displacement bound along them.
struct Sampled {
  std::vector<JointVector> q;
  std::vector<double> s;
  long n = 0;
  long delay = 0;  // in time steps, once scheduled
  long local(long i) const { return std::clamp(i - delay, 0L, n); }
};

Sampled sample(const TimedArm& arm, double dt) {
  Sampled out;
  const double duration = arm.trajectory->duration();
  out.n = std::max(1L, static_cast<long>(std::ceil(duration / dt)));
  out.q.resize(static_cast<std::size_t>(out.n + 1));
  out.s.assign(static_cast<std::size_t>(out.n + 1), 0.0);
  for (long l = 0; l <= out.n; ++l) {
    arm.trajectory->sample(std::min(static_cast<double>(l) * dt, duration), out.q[static_cast<std::size_t>(l)].data(),
                           nullptr, nullptr);
    if (l > 0) {
      const JointVector& a = out.q[static_cast<std::size_t>(l - 1)];
      const JointVector& b = out.q[static_cast<std::size_t>(l)];
      JointVector dq;
      for (std::size_t j = 0; j < kJoints; ++j) dq[j] = b[j] - a[j];
      out.s[static_cast<std::size_t>(l)] = out.s[static_cast<std::size_t>(l - 1)] + displacement_bound(dq.data());
    }
  }
  return out;
}

// The joint time grid's check instants for arms[0..k]: the first and the
// last, and in between each instant just before some arm would have moved
// more than `resolution` since the previous check.
std::vector<long> check_instants(const std::vector<Sampled>& arms, std::size_t k, double resolution) {
  long horizon = 0;
  for (std::size_t j = 0; j <= k; ++j) horizon = std::max(horizon, arms[j].delay + arms[j].n);
  const auto moved = [&](long from, long to) {
    double d = 0.0;
    for (std::size_t j = 0; j <= k; ++j) {
      const Sampled& a = arms[j];
      d = std::max(d, a.s[static_cast<std::size_t>(a.local(to))] - a.s[static_cast<std::size_t>(a.local(from))]);
    }
    return d;
  };
  std::vector<long> out{0};
  long last = 0;
  for (long i = 1; i <= horizon;) {
    if (moved(last, i) > resolution) {
      last = i - 1 > last ? i - 1 : i;  // one grid step may already move further: check it then
      out.push_back(last);
      if (last == i) ++i;
      continue;
    }
    ++i;
  }
  if (out.back() != horizon) out.push_back(horizon);
  return out;
}


// Whether arm k, at its delay, keeps apart from every earlier arm at every
// check instant.  The instants are tried from `last_hit` (the last collision)
// on: the answer is the same in any order, and a delay one grid step on from a
// colliding one mostly collides at about the same instant.
bool arm_apart(const std::vector<TimedArm>& arms, const std::vector<Sampled>& sampled, std::size_t k,
               const ArmsApart& apart, double resolution, long& last_hit, int& checks) {
  const std::vector<long> instants = check_instants(sampled, k, resolution);
  const std::size_t first =
      static_cast<std::size_t>(std::lower_bound(instants.begin(), instants.end(), last_hit) - instants.begin());
  for (std::size_t n = 0; n < instants.size(); ++n) {
    const long i = instants[(first + n) % instants.size()];
    const Sampled& mover = sampled[k];
    const ArmPose moving{arms[k].robot, mover.q[static_cast<std::size_t>(mover.local(i))]};
    for (std::size_t j = 0; j < k; ++j) {
      const Sampled& other = sampled[j];
      const std::array<ArmPose, 2> pair{ArmPose{arms[j].robot, other.q[static_cast<std::size_t>(other.local(i))]}, moving};
      ++checks;
      if (!apart(pair)) {
        last_hit = i;
        return false;
      }
    }
  }
  return true;
}

std::vector<Sampled> sample_all(const std::vector<TimedArm>& arms, double dt) {
  std::vector<Sampled> sampled;
  for (const TimedArm& a : arms) {
    if (!a.trajectory || a.trajectory->dof() != kJoints) throw std::invalid_argument("coordinate: a 7-DOF trajectory per arm");
    sampled.push_back(sample(a, dt));
  }
  return sampled;
}

}  // namespace

bool apart_in_time(const std::vector<TimedArm>& arms, const std::vector<double>& delays_s, std::size_t k,
                   const ArmsApart& apart, const CoordinationOptions& options) {
  if (k >= arms.size() || delays_s.size() != arms.size()) throw std::invalid_argument("apart_in_time: an arm and a delay per arm");
  std::vector<Sampled> sampled = sample_all(arms, options.time_step_s);
  for (std::size_t j = 0; j < arms.size(); ++j) sampled[j].delay = std::lround(delays_s[j] / options.time_step_s);
  long last_hit = 0;
  int checks = 0;
  return arm_apart(arms, sampled, k, apart, options.resolution_m, last_hit, checks);
}

JointVector arm_at(const TimedArm& arm, double delay_s, double t) {
  JointVector q;
  arm.trajectory->sample(std::clamp(t - delay_s, 0.0, arm.trajectory->duration()), q.data(), nullptr, nullptr);
  return q;
}

CoordinatedSchedule coordinate(const std::vector<TimedArm>& arms, const ArmsApart& apart,
                               const CoordinationOptions& options) {
  if (arms.empty()) throw std::invalid_argument("coordinate: no arm");
  const double dt = options.time_step_s;
  const double per_second = std::round(1.0 / dt);
  std::vector<Sampled> sampled = sample_all(arms, dt);
  CoordinatedSchedule out;
  out.delay_s.assign(arms.size(), 0.0);
  out.sequential.assign(arms.size(), 0);
  long last_hit = 0;
  const auto clear = [&](std::size_t k) { return arm_apart(arms, sampled, k, apart, options.resolution_m, last_hit, out.checks); };
  for (std::size_t k = 1; k < arms.size(); ++k) {
    long sequential = 0;  // every earlier arm has ended (its n steps cover its duration)
    for (std::size_t j = 0; j < k; ++j) sequential = std::max(sequential, sampled[j].delay + sampled[j].n);
    bool found = false;
    for (long d = 0; d < sequential && !found; d += options.delay_steps) {
      sampled[k].delay = d;
      found = clear(k);
    }
    if (!found) {
      sampled[k].delay = sequential;
      out.sequential[k] = 1;
    }
    out.delay_s[k] = static_cast<double>(sampled[k].delay) / per_second;  // 3.28, not 3.2800000000000002
  }
  for (std::size_t k = 0; k < arms.size(); ++k)
    out.duration_s = std::max(out.duration_s, out.delay_s[k] + arms[k].trajectory->duration());
  return out;
}

}  // namespace duet
