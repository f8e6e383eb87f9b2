#include "planners/motion/motion_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>

#include "core/panda.hpp"
#include "core/random.hpp"

namespace duet {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// The largest distance of any arm point from each joint's axis, with the hand,
// the open fingers, a safety margin and a carried object (0.2 m tall, 0.035 m
// radius, held at 0.08 m) included.  Joint j turning by dq moves every point
// beyond it by at most lever_j * |dq| (chord <= arc), so the sum bounds the
// displacement of every point.
constexpr double kLever[7] = {1.35, 1.35, 1.05, 0.95, 0.55, 0.50, 0.25};

// Samples uniformly from the query's own portable stream.
class SeededSampler final : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), rng_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    const ob::RealVectorBounds& b = rv->getBounds();
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (unsigned i = 0; i < rv->getDimension(); ++i) v[i] = b.low[i] + rng_.uniform01() * (b.high[i] - b.low[i]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    const ob::RealVectorBounds& b = rv->getBounds();
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* c = near->as<ob::RealVectorStateSpace::StateType>()->values;
    for (unsigned i = 0; i < rv->getDimension(); ++i)
      v[i] = std::clamp(c[i] + (2 * rng_.uniform01() - 1) * distance, b.low[i], b.high[i]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    sampleUniformNear(state, mean, stdDev);  // RRTConnect does not use it
  }

 private:
  RandomStream rng_;
};

// Checks every point of a query's configuration with the collision world.
struct Checker {
  const CollisionWorld& world;
  const MotionQuery& query;
  mutable std::vector<ArmPose> arms;
  Checker(const CollisionWorld& w, const MotionQuery& q) : world(w), query(q) {
    for (int r : q.robots) arms.push_back(ArmPose{r, {}});
    arms.insert(arms.end(), q.fixed.begin(), q.fixed.end());
  }
  bool valid(const double* v) const {
    for (std::size_t k = 0; k < query.robots.size(); ++k)
      for (std::size_t j = 0; j < 7; ++j) arms[k].q[j] = v[7 * k + j];
    return world.valid(arms, query.exempt);
  }
  // Checks from a (excluded) to b (included) so that no point moves more than `step`.
  bool segment(const double* a, const double* b, double step) const {
    const std::size_t n = 7 * query.robots.size();
    double bound = 0.0;
    for (std::size_t k = 0; k < query.robots.size(); ++k) {
      double dq[7];
      for (std::size_t j = 0; j < 7; ++j) dq[j] = b[7 * k + j] - a[7 * k + j];
      bound = std::max(bound, displacement_bound(dq));
    }
    const int count = std::max(1, static_cast<int>(std::ceil(bound / step)));
    std::vector<double> v(n);
    auto check = [&](int i) {
      const double t = static_cast<double>(i) / count;
      for (std::size_t j = 0; j < n; ++j) v[j] = a[j] + t * (b[j] - a[j]);
      return valid(v.data());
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
};

class BoundedMotionValidator final : public ob::MotionValidator {
 public:
  BoundedMotionValidator(const ob::SpaceInformationPtr& si, const Checker& checker, double step)
      : ob::MotionValidator(si), checker_(checker), step_(step) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = checker_.segment(values(s1), values(s2), step_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    // RRTConnect does not ask for the last valid state; report s1 conservatively.
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last.first) si_->copyState(last.first, s1);
      last.second = 0.0;
    }
    return ok;
  }

 private:
  static const double* values(const ob::State* s) { return s->as<ob::RealVectorStateSpace::StateType>()->values; }
  const Checker& checker_;
  double step_;
};

}  // namespace

double displacement_bound(const double* dq) {
  double sum = 0.0;
  for (int j = 0; j < 7; ++j) sum += kLever[j] * std::abs(dq[j]);
  return sum;
}

MotionPlanner::MotionPlanner(const CollisionWorld& world, MotionPlannerOptions options)
    : world_(world), options_(options) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
}

bool MotionPlanner::segment_valid(const MotionQuery& query, const std::vector<double>& a, const std::vector<double>& b,
                                  double resolution_m) const {
  const Checker checker(world_, query);
  return checker.valid(a.data()) && checker.segment(a.data(), b.data(), resolution_m);
}

std::function<bool(const double*)> MotionPlanner::state_check(const MotionQuery& query) const {
  auto copy = std::make_shared<MotionQuery>(query);
  auto checker = std::make_shared<Checker>(world_, *copy);
  return [copy, checker](const double* q) { return checker->valid(q); };
}

MotionResult MotionPlanner::plan(const MotionQuery& query) const {
  MotionResult result;
  result.path.robots = query.robots;
  const unsigned dim = static_cast<unsigned>(7 * query.robots.size());
  const Checker checker(world_, query);
  std::vector<double> start, goal;
  for (std::size_t k = 0; k < query.robots.size(); ++k) {
    start.insert(start.end(), query.start[k].begin(), query.start[k].end());
    goal.insert(goal.end(), query.goal[k].begin(), query.goal[k].end());
  }
  if (!checker.valid(start.data())) {
    result.failure = "start in collision";
    return result;
  }
  if (!checker.valid(goal.data())) {
    result.failure = "goal in collision";
    return result;
  }
  // The direct motion first: many standby moves need no search.
  if (checker.segment(start.data(), goal.data(), options_.resolution_m)) {
    result.success = true;
    result.path.waypoints = {start, goal};
    return result;
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(dim);
  ob::RealVectorBounds bounds(dim);
  for (unsigned i = 0; i < dim; ++i) {
    bounds.setLow(i, panda::kLower[i % 7] + panda::kPlanningLimitMargin);
    bounds.setHigh(i, panda::kUpper[i % 7] - panda::kPlanningLimitMargin);
  }
  space->setBounds(bounds);
  const std::uint64_t sampler_seed = derive_seed(query.seed, 1);
  space->setStateSamplerAllocator(
      [sampler_seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, sampler_seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&checker](const ob::State* s) {
    return checker.valid(s->as<ob::RealVectorStateSpace::StateType>()->values);
  });
  si->setMotionValidator(std::make_shared<BoundedMotionValidator>(si, checker, options_.resolution_m));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> s(space), g(space);
  for (unsigned i = 0; i < dim; ++i) {
    s[i] = start[i];
    g[i] = goal[i];
  }
  pdef->setStartAndGoalStates(s, g);
  og::RRTConnect rrt(si);
  rrt.setNearestNeighbors<ompl::NearestNeighborsLinear>();
  if (options_.range > 0) rrt.setRange(options_.range);
  rrt.setProblemDefinition(pdef);
  rrt.setup();
  int iterations = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.time_limit_s);
  const ob::PlannerTerminationCondition ptc([&] {
    return ++iterations > options_.max_iterations || std::chrono::steady_clock::now() > deadline;
  });
  const ob::PlannerStatus status = rrt.solve(ptc);
  result.iterations = std::min(iterations, options_.max_iterations);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    result.failure = iterations > options_.max_iterations ? "no path in budget" : "no path in time";
    return result;
  }
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<std::vector<double>> waypoints;
  for (const ob::State* st : path->getStates()) {
    const double* v = st->as<ob::RealVectorStateSpace::StateType>()->values;
    waypoints.emplace_back(v, v + dim);
  }
  // Shortcutting, greedy and deterministic: from each kept waypoint, jump to
  // the farthest later one that is directly reachable.  RRTConnect paths have
  // few waypoints, so this tries every useful shortcut at most once.
  std::vector<std::vector<double>> shortened{waypoints.front()};
  for (std::size_t i = 0; i + 1 < waypoints.size();) {
    std::size_t j = waypoints.size() - 1;
    int tries = 0;
    while (j > i + 1 && (tries++ >= options_.shortcut_attempts ||
                         !checker.segment(waypoints[i].data(), waypoints[j].data(), options_.resolution_m)))
      --j;
    shortened.push_back(waypoints[j]);
    i = j;
  }
  waypoints = std::move(shortened);
  result.success = true;
  result.path.waypoints = std::move(waypoints);
  return result;
}

}  // namespace duet
