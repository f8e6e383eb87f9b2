// `duet merge`: joins the results files of one sweep's shards (duet run
// --shard i/n) into the file a single process would have written (DESIGN
// §10): the header of shard 0 without its shard entry, then every run in
// canonical order.  Timing fields and the header's host and date aside, the
// bytes are those of the single-process run.
#pragma once

#include <string>
#include <vector>

namespace duet {

struct MergeSummary {
  int files = 0;
  int runs = 0;
  int failures = 0;  // unsuccessful runs
};

/// Validates everything first (InputError: file, JSON pointer, what is wrong),
/// then writes `out` atomically.  `out` must not exist yet.
MergeSummary merge_results(const std::vector<std::string>& inputs, const std::string& out);

/// Where one shard of a sweep stands (duet merge --check).
struct ShardState {
  int index = 0;
  std::string path;            // empty: no file given for it
  int expected = 0;            // runs the shard must hold
  int done = 0;                // runs it holds, internal errors included
  int internal_errors = 0;     // runs to redo (resume reruns them)
  bool unfinished = false;     // the file ends in a line a kill cut off
  bool complete() const { return !path.empty() && done == expected && internal_errors == 0 && !unfinished; }
};

/// The state of every shard of the sweep the files belong to, writing
/// nothing.  Files of different sweeps, a repeated shard or a run in the
/// wrong shard are InputErrors, as for merge_results; missing shards and
/// unfinished files are states.
/// Files that hold no header yet (empty, or cut off in their first line) go
/// to `unstarted`: their shard has not begun writing.
std::vector<ShardState> check_shards(const std::vector<std::string>& inputs, std::vector<std::string>* unstarted);

}  // namespace duet
