// Execution with motion (DESIGN §6-§8): the allocator's tasks are sequenced
// into MMAS steps, and every step is planned as a joint motion of the robots
// that act in it (IK for its goals, the motion planner from the current
// configurations), timed, and executed in the collision world.  SEARCH hands
// over all its tasks at once, so all its steps are planned before the next
// decision; the online methods one task at a time (paper §IV-C).  A pick that
// cannot be planned is a replan; a place that cannot be planned tries the
// robot's next slot.
#pragma once

#include <memory>

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "planners/pipeline/executor.hpp"

namespace duet {

struct RunOptions;
class StepPlanner;

class MotionExecutor final : public Executor {
 public:
  MotionExecutor(const Scene& scene, const Instance& instance, const RunOptions& options, std::uint64_t run_seed);
  ~MotionExecutor() override;

  void add(const std::vector<Task>& tasks) override;
  bool ready() const override;
  Execution execute(const AllocationState& state) override;
  void drop_from(int task_index) override;
  Schedule executed() const override;

 private:
  int target_;
  Sequencer sequencer_;
  int executed_ = 0;  // steps planned and executed
  std::unique_ptr<StepPlanner> steps_;
};

}  // namespace duet
