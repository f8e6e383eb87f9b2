// duet run: every method on every instance of a file, into a results file
// (DESIGN §10, §12): one line per finished run, flushed at once; --resume
// skips finished runs; --shard i/n runs one slice; the completed file is
// rewritten atomically in canonical order (instances in file order, methods
// in the order given).
#pragma once

#include <string>
#include <vector>

#include "core/instance.hpp"
#include "experiments/progress.hpp"
#include "experiments/results_file.hpp"
#include "experiments/sweep_plan.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {

struct SweepOptions {
  std::string instances_path;
  std::vector<std::string> methods;
  std::string motion = "none";  // "none" (task level) or a motion planner's name (planner_registry)
  int workers = 1;
  bool resume = false;
  std::string out;
  RunOptions run;
  bool progress = true;          // progress on stderr
  std::string trajectories;      // folder for one trajectory file per run ("" = none)
  Shard shard;
  const ProgressBase* progress_base = nullptr;  // when several sweeps make one job (duet reproduce)
};

struct SweepSummary {
  int total = 0;       // runs in the sweep (this shard's)
  int resumed = 0;     // found finished in the file
  int ran = 0;         // run now
  int failures = 0;    // unsuccessful runs in the final file
  int errors = 0;      // runs that raised an internal error
  double wall_s = 0.0;
};

/// The header of a results file for these inputs (host and date: now, here).
ResultsHeader results_header(const InstanceSet& set, const SweepOptions& options);

/// Runs the sweep.  Bad input throws InputError before any file is written.
SweepSummary run_sweep(const SweepOptions& options);

/// Splits "a,b,c" and checks every name against the registry (InputError on the flag).
std::vector<std::string> parse_methods(const std::string& list);

/// Applies `--param NAME.KEY=VALUE` assignments, NAME a method of the sweep or
/// its motion planner, KEY one of its declared parameters (InputError on
/// --param otherwise).  Call after methods and motion are set.
void set_parameters(SweepOptions& options, const std::vector<std::string>& assignments);

}  // namespace duet
