// duet durations: fit MAKESPAN's duration model on the timed steps of runs
// with motion, or check a model against them (docs/beyond.md).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "core/json_io.hpp"
#include "planners/sequencing/duration_model.hpp"

namespace duet {

/// A results file with motion and the instances file it was run on.
struct TimedRuns {
  std::string results, instances;
};

struct DurationsOptions {
  std::vector<TimedRuns> runs;     // --results/--instances pairs, then every file of each --study
  std::vector<std::string> studies;
  std::optional<std::string> model;  // check this model (duet.duration-model/1) instead of fitting
  std::string out;
};

/// The model (fitted or given) as JSON with its accuracy on the runs: per
/// action kind and velocity scaling on single-action steps (n, R², mean
/// absolute error), on every step (the longest action plus the gripper) and
/// on whole successful runs' makespans.  InputError for bad input.
nlohmann::json durations_report(const DurationsOptions& options);

/// {"lines": {kind: {constant_s, per_metre_s, per_radian_s}}, "overlap_s": …}
nlohmann::json duration_model_to_json(const DurationModel& model);
/// From a duet.duration-model/1 document (its "lines" and "overlap_s");
/// InputError at c's pointer for a missing or mistyped field.
DurationModel duration_model_from_json(const JsonCursor& c);

/// The model as `duet run` parameters: "makespan.pick_s=…", … for --param.
std::vector<std::string> duration_model_parameters(const DurationModel& model);

}  // namespace duet
