// Action sequencing, MMAS (paper §IV-C, DESIGN §7).
//
// Task j = (o_j, x_j) is four actions of robot x_j: pick, standby carrying,
// place, standby empty.  Actions fill steps; all actions of a step start
// together.  Each action goes into the earliest step after its robot's
// previous action; a pick also waits until the previous task's object is out
// of the clutter (the step after its carrying standby).  Two robots that
// alternate thus overlap one's place with the other's pick (paper Fig. 3).
#pragma once

#include <string_view>
#include <vector>

#include "core/task.hpp"

namespace duet {

enum class ActionKind { pick, standby_carrying, place, standby_empty };

/// "pick", "standby", "place", "standby": the paper's primitives.
std::string_view action_name(ActionKind kind);

struct Action {
  int robot = 0;
  ActionKind kind = ActionKind::pick;
  int object = 0;
  int task = 0;  // index into the task sequence
  friend bool operator==(const Action&, const Action&) = default;
};

/// The actions of one step, in robot id order.
using Step = std::vector<Action>;

struct Schedule {
  std::vector<Step> steps;
  friend bool operator==(const Schedule&, const Schedule&) = default;
};

/// Sequences the tasks' actions into steps.
Schedule sequence_actions(const std::vector<Task>& tasks);

/// MMAS built task by task, for execution with motion: steps before
/// `floor` have been executed, so tasks added later never use them (after a
/// failed pick, the replacement task starts at the failed step at the
/// earliest).  With floor 0 throughout it equals sequence_actions().
class Sequencer {
 public:
  void add(const Task& task);
  /// Drops the last task's actions (its pick could not be planned).
  void remove_last();
  /// Steps [0, step) are executed: no later task's action may go there.
  void set_floor(int step) { floor_ = step; }
  int floor() const { return floor_; }

  const std::vector<Task>& tasks() const { return tasks_; }
  const Schedule& schedule() const { return schedule_; }
  /// Steps that no future task can change: those before the step after the
  /// last task's carrying standby (a new pick cannot come earlier).
  int final_steps() const;

 private:
  void place(std::size_t task_index, int floor);
  std::vector<Task> tasks_;
  std::vector<int> floors_;  // the floor each task was added with
  Schedule schedule_;
  int floor_ = 0;
};

}  // namespace duet
