// duet reproduce: the paper protocol end to end (DESIGN §10): N in
// {12, 16, 20}, 30 instances each, the four methods on the same instances.
#pragma once

#include <string>

namespace duet {

struct ReproduceOptions {
  std::string out = "reproduction";
  int workers = 2;
  std::string motion = "rrtconnect";
  int count = 30;               // instances per N (DESIGN §10): the first 30 are the paper-sized set
  std::string scene = "paper";  // paper-v1 remakes the first reproduction's sets
};

/// Seed of the protocol's instance sets.
inline constexpr unsigned kProtocolSeed = 2022;

/// Runs the protocol into options.out (resumable); returns the exit status.
int run_reproduce(const ReproduceOptions& options);

}  // namespace duet
