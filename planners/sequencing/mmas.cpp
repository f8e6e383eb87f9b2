#include "planners/sequencing/mmas.hpp"

#include <algorithm>
#include <map>

namespace duet {

std::string_view action_name(ActionKind kind) {
  switch (kind) {
    case ActionKind::pick: return "pick";
    case ActionKind::standby_carrying: return "standby";
    case ActionKind::place: return "place";
    case ActionKind::standby_empty: return "standby";
  }
  return "?";
}

Schedule sequence_actions(const std::vector<Task>& tasks) {
  Schedule schedule;
  std::map<int, int> next_free;  // robot -> first step it may use
  int picks_from = 0;            // first step a pick may use (previous object out)
  for (std::size_t j = 0; j < tasks.size(); ++j) {
    const Task& task = tasks[j];
    int& free = next_free[task.robot];
    const ActionKind kinds[] = {ActionKind::pick, ActionKind::standby_carrying, ActionKind::place,
                                ActionKind::standby_empty};
    for (ActionKind kind : kinds) {
      int step = free;
      if (kind == ActionKind::pick) step = std::max(step, picks_from);
      if (static_cast<int>(schedule.steps.size()) <= step) schedule.steps.resize(static_cast<std::size_t>(step) + 1);
      schedule.steps[static_cast<std::size_t>(step)].push_back(
          Action{task.robot, kind, task.object, static_cast<int>(j)});
      free = step + 1;
      if (kind == ActionKind::standby_carrying) picks_from = step + 1;
    }
  }
  for (Step& step : schedule.steps)
    std::sort(step.begin(), step.end(), [](const Action& a, const Action& b) { return a.robot < b.robot; });
  return schedule;
}

}  // namespace duet
