// Task-level execution (--motion none, DESIGN §6): every task is executable
// unless a failure model (RunOptions::feasible) refuses its pick.
#pragma once

#include <functional>
#include <vector>

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "core/tgraph.hpp"
#include "planners/pipeline/executor.hpp"

namespace duet {

class TaskExecutor final : public Executor {
 public:
  using Feasibility = std::function<bool(const Task& task, int attempt)>;
  TaskExecutor(const Instance& instance, Feasibility feasible);

  void add(const std::vector<Task>& tasks) override;
  bool ready() const override { return next_ < decided_.size(); }
  Execution execute(const AllocationState& state) override;
  void drop_from(int task_index) override;
  Schedule executed() const override;

 private:
  const Instance& instance_;
  Feasibility feasible_;
  std::vector<Task> decided_;
  std::size_t next_ = 0;  // decided_[0, next_) are executed
  int attempts_ = 0;      // picks asked of the failure model
};

}  // namespace duet
