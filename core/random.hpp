// Portable random streams (DESIGN §4, §10).
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but the
// std::*_distribution adaptors are implementation-defined.  Duet therefore
// draws raw 64-bit words from mt19937_64 and maps them with its own
// distributions, so that the same seed gives the same numbers on every
// platform and compiler.  Independent streams are derived with SplitMix64.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace duet {

/// One step of SplitMix64's finaliser: a bijective 64-bit mix.
std::uint64_t splitmix64(std::uint64_t x);

/// Seed of an independent stream named by a parent seed and a label.
/// Deterministic, order-sensitive: derive(derive(s, a), b) != derive(derive(s, b), a).
std::uint64_t derive_seed(std::uint64_t parent, std::uint64_t label);

/// FNV-1a hash of a name, used to derive streams from method names.
std::uint64_t hash_name(std::string_view name);

/// A random stream with portable distributions.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t next_u64() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform01();
  /// Uniform integer in [0, n), unbiased (rejection); n >= 1.
  std::uint64_t uniform_index(std::uint64_t n);
  /// Uniform integer in [lo, hi] (inclusive), lo <= hi.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi);
  /// A fair coin.
  bool coin() { return (next_u64() >> 63) != 0; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace duet
