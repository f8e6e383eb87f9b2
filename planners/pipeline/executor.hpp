// How the pipeline executes the allocator's tasks (DESIGN §6-§8).  The loop
// in pipeline.cpp owns the allocation state and the record; an executor
// turns decided tasks into executed ones and says what happened as a value.
// Two executors: TaskExecutor (task level, --motion none) and
// MotionExecutor (IK, a motion planner and time parametrization per MMAS step).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "planners/allocation/allocator.hpp"
#include "planners/outcome.hpp"
#include "planners/pipeline/run_record.hpp"
#include "planners/sequencing/mmas.hpp"

namespace duet {

/// What executing one unit (a task at task level, an MMAS step with motion) did.
struct Execution {
  enum class Kind {
    executed,  // done: `tasks` left the clutter (possibly none)
    replan,    // the pick of decided task `task_index` cannot be planned: `replan` says why
    failed,    // the run cannot go on: `failure`
  };
  Kind kind = Kind::executed;
  std::vector<Task> tasks;   // executed: the tasks whose object is now out of the clutter, in order
  int task_index = -1;       // replan: the index of the refused task among the decided ones
  ReplanEntry replan;        // replan: the refused pick and why
  RunFailure failure;        // failed

  // With motion: what the unit cost and produced.
  std::optional<double> duration_s;     // the step: motion plus gripper actuation
  double trapezoid_s = 0.0;             // the same with the stop-and-go baseline
  int motion_queries = 0;               // motion-planner queries made
  int verification_failures = 0;        // paths that failed the dense re-check (RunOptions::verify_motions)
  double timing_time_s = 0.0;           // wall time spent in time parametrization
  std::optional<StepMotion> motion;     // with RunOptions::keep_motions
  StepTiming arms;                      // each moving arm's own duration and delay (coordinated scenes)
};

class Executor {
 public:
  virtual ~Executor() = default;
  /// The allocator's next tasks, to be executed after those added before.
  virtual void add(const std::vector<Task>& tasks) = 0;
  /// Whether a unit can be executed now: at task level every added task; with
  /// motion the MMAS steps that no later decision can change (all of them
  /// once the target is decided).
  virtual bool ready() const = 0;
  /// Executes the next unit against the allocation state as it is now.
  virtual Execution execute(const AllocationState& state) = 0;
  /// Forgets the decided tasks from `task_index` on (a replan, DESIGN §6).
  virtual void drop_from(int task_index) = 0;
  /// The MMAS steps executed so far.
  virtual Schedule executed() const = 0;
};

}  // namespace duet
