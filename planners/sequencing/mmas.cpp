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
  Sequencer sequencer;
  for (const Task& t : tasks) sequencer.add(t);
  return sequencer.schedule();
}

void Sequencer::place(std::size_t j, int floor) {
  const Task& task = tasks_[j];
  // The robot's next free step, and the step after the previous task's carrying standby.
  int free = floor, picks_from = floor;
  for (std::size_t s = 0; s < schedule_.steps.size(); ++s)
    for (const Action& a : schedule_.steps[s]) {
      if (a.robot == task.robot) free = std::max(free, static_cast<int>(s) + 1);
      if (a.kind == ActionKind::standby_carrying && a.task == static_cast<int>(j) - 1)
        picks_from = std::max(picks_from, static_cast<int>(s) + 1);
    }
  const ActionKind kinds[] = {ActionKind::pick, ActionKind::standby_carrying, ActionKind::place,
                              ActionKind::standby_empty};
  for (ActionKind kind : kinds) {
    int step = free;
    if (kind == ActionKind::pick) step = std::max(step, picks_from);
    if (static_cast<int>(schedule_.steps.size()) <= step) schedule_.steps.resize(static_cast<std::size_t>(step) + 1);
    Step& cell = schedule_.steps[static_cast<std::size_t>(step)];
    cell.push_back(Action{task.robot, kind, task.object, static_cast<int>(j)});
    std::sort(cell.begin(), cell.end(), [](const Action& a, const Action& b) { return a.robot < b.robot; });
    free = step + 1;
  }
}

void Sequencer::add(const Task& task) {
  tasks_.push_back(task);
  floors_.push_back(floor_);
  place(tasks_.size() - 1, floor_);
}

void Sequencer::remove_last() {
  if (tasks_.empty()) return;
  const int last = static_cast<int>(tasks_.size()) - 1;
  tasks_.pop_back();
  floors_.pop_back();
  for (Step& step : schedule_.steps)
    step.erase(std::remove_if(step.begin(), step.end(), [&](const Action& a) { return a.task == last; }), step.end());
  while (!schedule_.steps.empty() && schedule_.steps.back().empty()) schedule_.steps.pop_back();
}

int Sequencer::final_steps() const {
  if (tasks_.empty()) return 0;
  const int last = static_cast<int>(tasks_.size()) - 1;
  for (std::size_t s = 0; s < schedule_.steps.size(); ++s)
    for (const Action& a : schedule_.steps[s])
      if (a.task == last && a.kind == ActionKind::standby_carrying) return static_cast<int>(s) + 1;
  return 0;
}

}  // namespace duet
