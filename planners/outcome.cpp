#include "planners/outcome.hpp"

#include <array>
#include <ostream>
#include <utility>

namespace duet {
namespace {

// The name tables.  The failure names are the texts records have carried since
// the first results (the record's "failure" begins with one of them).
constexpr std::array<std::pair<Failure, std::string_view>, 10> kFailureNames{{
    {Failure::none, ""},
    {Failure::no_plan, "no plan"},
    {Failure::search_limit, "search limit"},
    {Failure::time_limit, "time limit"},
    {Failure::replan_limit, "replan limit"},
    {Failure::target_not_retrieved, "target not retrieved"},
    {Failure::no_lift, "no lift"},
    {Failure::no_place_slot, "no place slot reachable"},
    {Failure::no_motion, "no motion"},
    {Failure::internal_error, "internal error"},
}};
constexpr std::array<std::pair<ReplanCause, std::string_view>, 4> kCauseNames{{
    {ReplanCause::unreachable, "unreachable"},
    {ReplanCause::collision, "collision"},
    {ReplanCause::no_path, "no_path"},
    {ReplanCause::injected, "injected"},
}};
constexpr std::array<std::pair<Blocker, std::string_view>, 3> kBlockerNames{{
    {Blocker::shelf, "shelf"},
    {Blocker::other_arm, "other_arm"},
    {Blocker::self, "self"},
}};

constexpr std::array<std::pair<MotionStatus, std::string_view>, 5> kMotionStatusNames{{
    {MotionStatus::solved, "solved"},
    {MotionStatus::start_in_collision, "start in collision"},
    {MotionStatus::goal_in_collision, "goal in collision"},
    {MotionStatus::no_path_in_budget, "no path in budget"},
    {MotionStatus::no_path_in_time, "no path in time"},
}};

template <class Table, class E>
std::string_view name_in(const Table& table, E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

template <class E, class Table>
std::optional<E> value_in(const Table& table, std::string_view name) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  return std::nullopt;
}

template <class E, class Table>
std::vector<E> values_of(const Table& table) {
  std::vector<E> values;
  for (const auto& entry : table) values.push_back(entry.first);
  return values;
}

}  // namespace

std::string_view failure_name(Failure kind) { return name_in(kFailureNames, kind); }
std::string_view replan_cause_name(ReplanCause cause) { return name_in(kCauseNames, cause); }
std::string_view blocker_name(Blocker blocker) { return name_in(kBlockerNames, blocker); }
std::string_view motion_status_name(MotionStatus status) { return name_in(kMotionStatusNames, status); }

std::string failure_text(const RunFailure& failure) {
  return std::string(failure_name(failure.kind)) + failure.detail;
}

std::ostream& operator<<(std::ostream& out, const RunFailure& failure) { return out << failure_text(failure); }

std::optional<RunFailure> parse_failure(std::string_view text) {
  if (text.empty()) return RunFailure{};
  std::optional<RunFailure> best;
  std::size_t best_length = 0;
  for (const auto& [kind, name] : kFailureNames)
    if (!name.empty() && text.substr(0, name.size()) == name && name.size() > best_length) {
      best = RunFailure{kind, std::string(text.substr(name.size()))};
      best_length = name.size();
    }
  return best;
}

std::optional<ReplanCause> parse_replan_cause(std::string_view name) { return value_in<ReplanCause>(kCauseNames, name); }
std::optional<Blocker> parse_blocker(std::string_view name) { return value_in<Blocker>(kBlockerNames, name); }

const std::vector<Failure>& all_failures() {
  static const std::vector<Failure> values = values_of<Failure>(kFailureNames);
  return values;
}
const std::vector<ReplanCause>& all_replan_causes() {
  static const std::vector<ReplanCause> values = values_of<ReplanCause>(kCauseNames);
  return values;
}
const std::vector<MotionStatus>& all_motion_statuses() {
  static const std::vector<MotionStatus> values = values_of<MotionStatus>(kMotionStatusNames);
  return values;
}
const std::vector<Blocker>& all_blockers() {
  static const std::vector<Blocker> values = values_of<Blocker>(kBlockerNames);
  return values;
}

}  // namespace duet
