// Typed outcomes of a run (DESIGN §6, §9, §12): why it failed, why a pick was
// replanned, what a colliding IK solution touched first, and whether the run
// plans motion.  Each enum has one name table (outcome.cpp): the results
// writer, the reader, the command line and the Python constants
// (analysis/duet_analysis/schema.json, pinned by Schema.* tests) use it.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace duet {

/// Why a run ended without the target (the record's "failure").
enum class Failure {
  none,                  // success
  no_plan,               // the allocator found no allocation that reaches the target
  search_limit,          // SEARCH hit its node limit
  time_limit,            // over RunOptions::time_limit_s (the paper's 200 s)
  replan_limit,          // more replans than RunOptions::max_replans
  target_not_retrieved,  // every decided step ran, the target was not among them
  no_lift,               // no straight lift off the floor for a carrying standby
  no_place_slot,         // no place slot of the robot was reachable
  no_motion,             // the motion planner found no path for a step that is not a pick
  internal_error,        // an exception inside duet: not the method failing (resume reruns it)
};

/// A failure and the words its text adds after the name (" for robot 1 in step 3").
struct RunFailure {
  Failure kind = Failure::none;
  std::string detail;

  explicit operator bool() const { return kind != Failure::none; }
  friend bool operator==(const RunFailure&, const RunFailure&) = default;
};

/// Why the motion layer refused a pick (the replan log's "cause").
enum class ReplanCause {
  unreachable,  // no IK solution inside the joint limits for any grasp pose
  collision,    // solutions exist, every one collides (counted by first contact)
  no_path,      // a goal exists, the motion planner found no path within its budget
  injected,     // a test's failure model (RunOptions::feasible)
};

/// What a colliding IK solution touched first, besides a present object.
enum class Blocker { shelf, other_arm, self };

/// How a motion-planner query ended (MotionResult).
enum class MotionStatus { solved, start_in_collision, goal_in_collision, no_path_in_budget, no_path_in_time };

/// Task level ("none": every task executable unless a failure model says
/// otherwise) or with motion planning (named by the motion planner).
enum class MotionMode { none, planned };
/// The name of MotionMode::none on the command line and in results headers
/// ("motion"); planned runs are named by their motion planner.
inline constexpr const char* kTaskLevel = "none";
/// The mode a command-line or header name stands for.
inline MotionMode motion_mode(std::string_view name) { return name == kTaskLevel ? MotionMode::none : MotionMode::planned; }

// Names: one table per enum.
std::string_view failure_name(Failure kind);          // "time limit", "no lift", "internal error", ...
std::string_view replan_cause_name(ReplanCause cause);  // "unreachable", "collision", "no_path", "injected"
std::string_view blocker_name(Blocker blocker);         // "shelf", "other_arm", "self"
std::string_view motion_status_name(MotionStatus status);  // "solved", "start in collision", "no path in budget", ...

/// The record's text: the name, then the detail.
std::string failure_text(const RunFailure& failure);
std::ostream& operator<<(std::ostream& out, const RunFailure& failure);  // its text
/// The inverse of failure_text: the longest name that begins the text; nullopt if none does.
std::optional<RunFailure> parse_failure(std::string_view text);
std::optional<ReplanCause> parse_replan_cause(std::string_view name);
std::optional<Blocker> parse_blocker(std::string_view name);

/// Every value, in declaration order (for name tables and tests).
const std::vector<Failure>& all_failures();
const std::vector<ReplanCause>& all_replan_causes();
const std::vector<Blocker>& all_blockers();
const std::vector<MotionStatus>& all_motion_statuses();

}  // namespace duet
