#include "experiments/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace duet {

Progress::Progress(bool enabled, int total, int done, int failed, const ProgressBase* base)
    : enabled_(enabled), tty_(isatty(2) != 0), total_(total), done0_(done), done_(done), failed_(failed),
      base_(base ? *base : ProgressBase{}) {
  if (base_.total == 0) base_.total = total;
}

void Progress::finished(const FinishedRun& run) {
  ++done_;
  if (!run.success) ++failed_;
  if (run.internal_error)
    std::fprintf(stderr, "\nduet: %s / %s: %s\n", run.job.instance->id.c_str(), run.job.method.c_str(),
                 run.failure.c_str());
  show(false);
}

void Progress::close() { show(true); }

void Progress::show(bool final) {
  if (!enabled_) return;
  const int all_done = base_.done + done_, all_total = base_.total;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - base_.start).count();
  const int bucket = total_ > 0 ? done_ * 4 / total_ : 4;
  if (!tty_ && bucket == last_bucket_) return;
  last_bucket_ = bucket;
  const int ran = base_.ran + done_ - done0_;  // runs computed in this process
  const double eta = ran > 0 ? elapsed / ran * (all_total - all_done) : 0.0;
  std::fprintf(stderr, "%sruns %d/%d, %.1f s elapsed, ~%.0f s left, %d failed%s", tty_ ? "\r" : "", all_done,
               all_total, elapsed, eta, base_.failed + failed_, tty_ && !final ? "   " : "\n");
  std::fflush(stderr);
}

}  // namespace duet
