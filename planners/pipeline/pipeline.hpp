// The pipeline of one run (DESIGN §2): ORP -> MMTA -> MMAS, with replanning.
//
// At task level (--motion none) every task is executable unless a failure
// model says otherwise; the motion issue plugs real motion planning into the
// same loop through the PickFeasibility hook.
#pragma once

#include <functional>
#include <string>

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/motion_planner.hpp"
#include "planners/pipeline/run_record.hpp"

namespace duet {

/// Injected motion failures: whether the pick of a task can be planned;
/// false counts as a motion failure of (robot, object) and triggers a replan
/// (DESIGN §6).  With motion it is asked before the pick's own planning.
using PickFeasibility = std::function<bool(const Task& task, int attempt)>;

struct RunOptions {
  double time_limit_s = 200.0;  // the paper's limit (§V)
  int max_replans = 20;         // the run fails when replans exceed this
  bool motion = false;          // plan real motion (IK, RRTConnect) for every step
  MotionPlannerOptions planner; // with motion
  bool keep_motions = false;    // keep each step's joint path in the record (trajectory export)
  bool verify_motions = false;  // re-check every planned path 4x finer (tests)
  PickFeasibility feasible;     // task level: empty means every task is feasible
};

/// The seed of a run's own stream: from the instance seed and the method name.
std::uint64_t run_seed(const Instance& instance, const std::string& method);

/// The registered method by name; std::invalid_argument if unknown.
const AllocatorInfo& allocator_or_throw(const std::string& method);

/// A record naming the run, with nothing done yet.
RunRecord empty_record(const Instance& instance, const std::string& method);

/// Re-enters the allocator (DESIGN §6): its next tasks, with its plan
/// recomputations counted; empty, with the record's failure set, if the run ends.
std::vector<Task> next_tasks(Allocator& allocator, AllocationState& state, RunRecord& record);

/// Closes a record: the TAMP time, and a target retrieved after the time limit is a failure.
void finish_record(RunRecord& record, double tamp_time_s, double time_limit_s);

/// Runs `method` on `instance`.  Throws std::invalid_argument for an unknown method.
RunRecord run_pipeline(const Scene& scene, const Instance& instance, const std::string& method,
                       const RunOptions& options = {});

}  // namespace duet
