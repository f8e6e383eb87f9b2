// Runs the jobs of a sweep on a pool of threads (DESIGN §10): each job is one
// method on one instance, run by run_pipeline, its record serialized in the
// worker; observers hear of every finished run, one at a time, in the order
// runs finish.  Results do not depend on the worker count: each run has its
// own seeds.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/instance.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {

struct RunJob {
  std::size_t index = 0;  // canonical index in the sweep (SweepPlan)
  const Instance* instance = nullptr;
  std::string method;
};

struct FinishedRun {
  RunJob job;
  std::string line;         // the record, as a results line
  bool success = false;
  bool internal_error = false;  // an exception inside duet (the record says so)
  std::string failure;      // the record's failure text
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// Called once per run, never concurrently.
  virtual void finished(const FinishedRun& run) = 0;
};

struct RunnerOptions {
  int workers = 1;
  RunOptions run;
  std::string trajectories;  // folder for <instance id>__<method>.json, "" = none (needs motion)
};

/// Runs every job; an exception in a run becomes its record's internal error.
void run_jobs(const Scene& scene, const std::vector<RunJob>& jobs, const RunnerOptions& options,
              const std::vector<RunObserver*>& observers);

}  // namespace duet
