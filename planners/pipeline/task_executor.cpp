#include "planners/pipeline/task_executor.hpp"

#include <stdexcept>

namespace duet {

TaskExecutor::TaskExecutor(const Instance& instance, Feasibility feasible)
    : instance_(instance), feasible_(std::move(feasible)) {}

void TaskExecutor::add(const std::vector<Task>& tasks) { decided_.insert(decided_.end(), tasks.begin(), tasks.end()); }

Execution TaskExecutor::execute(const AllocationState& state) {
  const Task task = decided_[next_];
  // An allocator may only choose what its robot can access (DESIGN §5).
  if (!state.clutter->can_access(task.robot, task.object, state.removed, state.failed_of(task.robot)))
    throw std::logic_error("the allocator chose an inaccessible task");
  Execution e;
  if (feasible_ && !feasible_(task, attempts_++)) {
    const Object& o = instance_.objects[static_cast<std::size_t>(task.object)];
    e.kind = Execution::Kind::replan;
    e.task_index = static_cast<int>(next_);
    e.replan = ReplanEntry{-1, task.robot, task.object, o.x, o.y, o.r, ReplanCause::injected, 0, {}, {}, {}, {}, {}};
    return e;
  }
  e.tasks = {task};
  ++next_;
  return e;
}

void TaskExecutor::drop_from(int task_index) { decided_.resize(static_cast<std::size_t>(task_index)); }

Schedule TaskExecutor::executed() const {
  return sequence_actions(std::vector<Task>(decided_.begin(), decided_.begin() + static_cast<std::ptrdiff_t>(next_)));
}

}  // namespace duet
