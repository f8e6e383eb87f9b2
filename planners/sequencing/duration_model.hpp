// A duration model of MMAS actions (beyond the paper; README, "Beyond the
// paper"): what an allocator can know of the makespan before any motion is
// planned.
//
// Each action moves the hand between the robot's standby pose and one far
// point: the grasp point of the object (pick: standby → grasp; carrying
// standby: grasp → standby) or the robot's next place slot (place: standby →
// slot; empty standby: slot → standby).  Its motion lasts
//     t = max(0, c0 + c1·d + c2·φ) / s
// with d the distance (m) from the standby tool point to the far point, φ
// the turn (rad) of that point about the robot's base, s the scene's
// velocity scaling, and (c0, c1, c2) per action kind, fitted by least
// squares on timed single-action steps (fit_duration_model).  A step lasts
// its longest motion plus its gripper actuation, as the executor times it
// (DESIGN §8); the makespan is the sum of the steps (DESIGN §9).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/instance.hpp"
#include "core/robots.hpp"
#include "core/scene.hpp"
#include "planners/allocation/allocator.hpp"
#include "planners/sequencing/mmas.hpp"

namespace duet {

/// Where an action takes the hand, seen from the standby pose.
struct ActionGeometry {
  double distance_m = 0.0;  // standby tool point to the far point
  double turn_rad = 0.0;    // the far point's bearing about the base, from the standby's (0 to pi)
};

/// The geometry of `kind` for `robot`: of `object` (pick, carrying standby)
/// or of place slot `slot` (place, empty standby; past the last slot, the last).
ActionGeometry action_geometry(const Scene& scene, const Instance& instance, int robot, ActionKind kind, int object,
                               int slot);

struct DurationModel {
  struct Line {
    double constant_s = 0.0, per_metre_s = 0.0, per_radian_s = 0.0;
    friend bool operator==(const Line&, const Line&) = default;
  };
  std::array<Line, 4> lines{};  // by ActionKind: pick, standby carrying, place, standby empty

  /// The motion of an action, seconds (never negative).
  double motion_s(ActionKind kind, const ActionGeometry& g, double velocity_scaling) const;
  friend bool operator==(const DurationModel&, const DurationModel&) = default;
};

/// "pick", "standby_carrying", "place", "standby_empty": the model's keys.
const char* duration_kind_key(ActionKind kind);

/// Every action's motion for one instance, computed once per decision: per
/// robot, per object (pick and carrying standby) and per slot (place and
/// empty standby).
class ActionDurations {
 public:
  ActionDurations(const DurationModel& model, const Scene& scene, const Instance& instance);
  double pick_s(int robot, int object) const { return pick_[robot][static_cast<std::size_t>(object)]; }
  double carry_s(int robot, int object) const { return carry_[robot][static_cast<std::size_t>(object)]; }
  double place_s(int robot, int slot) const { return place_[robot][slot_index(robot, slot)]; }
  double empty_s(int robot, int slot) const { return empty_[robot][slot_index(robot, slot)]; }
  double close_s() const { return close_s_; }
  double open_s() const { return open_s_; }
  int robot_count() const { return pick_.size(); }

 private:
  std::size_t slot_index(int robot, int slot) const;
  PerRobot<std::vector<double>> pick_, carry_, place_, empty_;
  double close_s_ = 0.0, open_s_ = 0.0;
};

/// MMAS (DESIGN §7) built task by task with estimated step durations: the
/// same steps as sequence_actions(), each as long as its longest motion plus
/// its gripper actuation.
class MakespanEstimate {
 public:
  explicit MakespanEstimate(int robots) : last_step_(robots, -1), placed_(robots, 0) {}
  void add(const Task& task, const ActionDurations& durations);
  double makespan_s() const { return makespan_; }
  int steps() const { return static_cast<int>(motion_.size()); }

 private:
  void put(int step, double motion, double gripper);
  std::vector<double> motion_, gripper_;  // per step: longest motion, longest gripper actuation
  PerRobot<int> last_step_;               // the step of each robot's last action (-1: none)
  PerRobot<int> placed_;                  // each robot's places so far: its next slot
  int last_carry_step_ = -1;              // the carrying standby of the last task
  double makespan_ = 0.0;
};

/// One timed action: a step that held one action only.
struct TimedAction {
  ActionKind kind = ActionKind::pick;
  ActionGeometry geometry;
  double velocity_scaling = 1.0;
  double motion_s = 0.0;  // the step's duration less its gripper actuation
};

/// The single-action steps of a run with motion, with their geometry: the
/// k-th place of a robot is taken to be at its slot k (the executor's order
/// when no place fails).
std::vector<TimedAction> timed_actions(const Scene& scene, const Instance& instance, const Schedule& schedule,
                                       const std::vector<double>& step_durations_s);

/// The estimated duration of every step of `schedule`.
std::vector<double> estimated_step_durations(const DurationModel& model, const Scene& scene, const Instance& instance,
                                             const Schedule& schedule);

/// Least squares per action kind of t·s on (1, d, φ); std::invalid_argument
/// if a kind has fewer than 3 samples or a singular design.
DurationModel fit_duration_model(const std::vector<TimedAction>& samples);

}  // namespace duet
