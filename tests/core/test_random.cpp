// Portable streams: fixed outputs pin mt19937_64 + our distributions, so a
// platform or compiler change that would change instances fails here.
#include <gtest/gtest.h>

#include <map>

#include "core/random.hpp"

namespace duet {
namespace {

TEST(RandomStream, Mt19937_64MatchesTheStandard) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ULL);
}

TEST(RandomStream, SplitMix64KnownValues) {
  // splitmix64 of 0, as in Vigna's reference implementation (state 0 -> first output).
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFULL);
  EXPECT_NE(derive_seed(1, 2), derive_seed(2, 1));
}

TEST(RandomStream, Uniform01InRangeAndDeterministic) {
  RandomStream a(42), b(42);
  for (int i = 0; i < 10000; ++i) {
    const double u = a.uniform01();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_EQ(u, b.uniform01());
  }
}

TEST(RandomStream, UniformIntCoversRangeWithoutBias) {
  RandomStream rng(7);
  std::map<std::int64_t, int> counts;
  const int draws = 60000;
  for (int i = 0; i < draws; ++i) {
    const auto v = rng.uniform_int(-2, 3);
    ASSERT_GE(v, -2);
    ASSERT_LE(v, 3);
    ++counts[v];
  }
  ASSERT_EQ(counts.size(), 6u);
  for (const auto& [value, n] : counts) EXPECT_NEAR(n, draws / 6, 400) << value;  // ~5 sigma
}

TEST(RandomStream, CoinIsFair) {
  RandomStream rng(3);
  int heads = 0;
  for (int i = 0; i < 20000; ++i) heads += rng.coin() ? 1 : 0;
  EXPECT_NEAR(heads, 10000, 400);
}

}  // namespace
}  // namespace duet
