// The runs of a sweep (DESIGN §10): every method on every instance, in
// canonical order (instance-major, then method), and the slice of them that
// one shard runs.  Shared by run, resume and merge, so that the shard
// arithmetic exists once.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace duet {

/// --shard i/n: the i-th of n slices of a sweep, dealt as SweepPlan::shard_of says.
struct Shard {
  int index = 0, count = 1;
  friend bool operator==(const Shard&, const Shard&) = default;
};

/// Parses "i/n" (0 <= i < n); InputError on the flag otherwise.
Shard parse_shard(const std::string& text);

using RunKey = std::pair<std::string, std::string>;  // (instance id, method)

struct SweepPlan {
  std::vector<std::string> instances;  // ids, in file order
  std::vector<std::string> methods;    // in the order given
  Shard shard;

  std::size_t size() const { return instances.size() * methods.size(); }  // runs of the whole sweep
  RunKey key(std::size_t index) const;  // the run at a canonical index
  std::size_t instance_of(std::size_t index) const { return index / methods.size(); }
  std::size_t method_of(std::size_t index) const { return index % methods.size(); }
  int shard_of(std::size_t index) const;  // the shard that runs it: round robin, each instance's methods rotated
  /// This shard's canonical indices, in order.
  std::vector<std::size_t> slice() const;
};

}  // namespace duet
