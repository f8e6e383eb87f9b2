// The progress line of a sweep on stderr: runs done of total, elapsed,
// estimated time left, failures so far; counted over the whole job when the
// sweep is one of several (duet reproduce).  On a terminal one line redrawn,
// in a log a line per quarter of the sweep.
#pragma once

#include <chrono>

#include "experiments/runner.hpp"

namespace duet {

/// What earlier sweeps of the same job add to this one's counts.
struct ProgressBase {
  int done = 0, failed = 0, ran = 0, total = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

class Progress final : public RunObserver {
 public:
  /// `done` and `failed` runs were found finished (resume); `total` is the sweep's.
  Progress(bool enabled, int total, int done, int failed, const ProgressBase* base);
  void finished(const FinishedRun& run) override;
  /// The last line.
  void close();

 private:
  void show(bool final);
  bool enabled_, tty_;
  int total_, done0_, done_, failed_, last_bucket_ = -1;
  ProgressBase base_;
};

}  // namespace duet
