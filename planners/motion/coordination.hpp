// Time coordination of a shared step (DESIGN §8): the arms that move in one
// MMAS step were planned one at a time in a priority order, each seeing the
// higher-priority arms at their goals and the lower-priority ones at their
// starts, and timed alone.  Run one after the other they are apart by
// construction (the sequential schedule).  coordinate() looks for something
// shorter: for each lower-priority arm in turn, the least start delay on a
// grid at which its timed trajectory keeps apart from those already scheduled,
// checked together in time; the sequential delay bounds the search.
// (Decoupled planning with time coordination: O'Donnell & Lozano-Pérez 1989.)
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "planners/motion/collision_world.hpp"
#include "planners/timing/time_parametrization.hpp"

namespace duet {

/// One arm's timed motion in a step: kJoints coordinates, rest to rest.
struct TimedArm {
  int robot = 1;
  std::shared_ptr<const TimedPath> trajectory;
};

/// Whether arms at these configurations keep apart from one another
/// (CollisionWorld::arms_apart: arm–arm, arm–carried, carried–carried).
using ArmsApart = std::function<bool(std::span<const ArmPose>)>;

struct CoordinationOptions {
  double resolution_m = 0.01;  // no point of any arm moves more than this between two joint checks
  double time_step_s = 0.001;  // the time grid the trajectories are sampled on (delays are multiples of it)
  int delay_steps = 10;        // the delay grid, in time steps (10 ms)
};

/// The schedule of a shared step.
struct CoordinatedSchedule {
  std::vector<double> delay_s;   // per arm, in the order given (the first is 0)
  std::vector<char> sequential;  // per arm: no delay on the grid below the sequential one kept it apart
  double duration_s = 0.0;       // max over arms of delay + duration
  int checks = 0;                // joint checks made
};

/// Schedules `arms` (in priority order, at least one).  The first starts at
/// once; each next one at the least delay k * delay_steps * time_step_s below
/// its sequential delay (when every earlier arm has ended) at which the joint
/// check holds at every sample of the joint time grid, checked wherever some
/// arm has moved more than resolution_m since the last check, and at the first
/// and last instant; else at the sequential delay (rounded up to the time grid),
/// which is apart by construction.
CoordinatedSchedule coordinate(const std::vector<TimedArm>& arms, const ArmsApart& apart,
                               const CoordinationOptions& options = {});

/// The joint check coordinate() makes for arm k: whether, with every arm j <= k
/// started at delays_s[j] (multiples of options.time_step_s), arm k keeps
/// apart from each arm j < k at every check instant.
bool apart_in_time(const std::vector<TimedArm>& arms, const std::vector<double>& delays_s, std::size_t k,
                   const ArmsApart& apart, const CoordinationOptions& options = {});

/// Arm `arm`'s configuration at time t of the step: its trajectory at
/// t - delay, held at its start before and at its goal after.
JointVector arm_at(const TimedArm& arm, double delay_s, double t);

}  // namespace duet
