// A sweep: every method on every instance of a file, into a results file
// (DESIGN §10, §12): one JSONL line per finished run, flushed at once;
// --resume skips finished runs; the completed file is rewritten atomically in
// canonical order (instances in file order, methods in the order given).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "core/instance.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {

struct SweepOptions {
  std::string instances_path;
  std::vector<std::string> methods;
  std::string motion = "none";  // "none" (task level) or "rrtconnect"
  int workers = 1;
  bool resume = false;
  std::string out;
  RunOptions run;
  bool progress = true;  // progress on stderr
  std::string trajectories;  // folder for one trajectory file per run ("" = none)
  // --shard i/n: only the runs whose index in canonical order (instance-major,
  // then method) is i modulo n, so that n processes share a sweep and
  // `duet merge` joins their files into the single-process file.
  int shard_index = 0;
  int shard_count = 1;
  // When several sweeps make one job (duet reproduce): what the progress line
  // adds to this sweep's own counts.
  struct ProgressBase {
    int done = 0, failed = 0, ran = 0, total = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  };
  const ProgressBase* progress_base = nullptr;
};

/// Parses "i/n" (0 <= i < n); InputError on the flag otherwise.
void parse_shard(const std::string& text, int& index, int& count);

/// The trajectory export of one run (format duet.trajectory/2, see README):
/// self-describing, with the scene and the instance's objects.
nlohmann::json trajectory_to_json(const RunRecord& record, const Scene& scene, const Instance& instance);

struct SweepSummary {
  int total = 0;       // runs in the sweep
  int resumed = 0;     // found finished in the file
  int ran = 0;         // run now
  int failures = 0;    // unsuccessful runs in the final file
  int errors = 0;      // runs that raised an internal error
  double wall_s = 0.0;
};

/// The header record of a results file for these inputs.
nlohmann::json results_header(const InstanceSet& set, const SweepOptions& options);

/// A results file as records (DESIGN §12), for resume and merge.
struct ResultsFile {
  struct Run {
    int line = 0;          // 1-based line number in the file
    std::string text;      // the record as written
    nlohmann::json record;
  };
  nlohmann::json header;
  std::vector<Run> runs;
  bool unfinished = false;  // the last line lacks its newline and is no JSON: a kill's leftover, dropped
};

/// Reads and checks the file's shape: a duet.results/1 header, then run
/// records with instance, method, success and failure.  InputError names the
/// file and "/line/k" otherwise.
ResultsFile read_results_file(const std::string& path);

/// What must match between two results headers for their runs to belong to
/// one sweep (resume, merge): everything but when, where, and how the
/// instances file was spelled (its content digest must match).
nlohmann::json comparable_header(nlohmann::json header);

/// The first place where two headers differ, as a JSON pointer ("/header/...").
std::string header_difference(const nlohmann::json& a, const nlohmann::json& b);

/// Runs the sweep.  Bad input throws InputError before any file is written.
SweepSummary run_sweep(const SweepOptions& options);

/// Splits "a,b,c" and checks every name against the registry (InputError on the flag).
std::vector<std::string> parse_methods(const std::string& list);

}  // namespace duet
