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

}  // namespace duet
