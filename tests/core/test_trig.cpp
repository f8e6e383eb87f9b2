// The collision checks' sine and cosine (core/trig.hpp) against libm's.
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.hpp"
#include "core/trig.hpp"

namespace duet {
namespace {

TEST(Trig, SinCosIsLibmsWithinAnUlpOfOne) {
  RandomStream rng(3);
  double worst = 0.0;
  const auto compare = [&](double x) {
    double s = 0.0, c = 0.0;
    sin_cos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  };
  for (int k = 0; k < 1000000; ++k) compare((rng.uniform01() * 2 - 1) * 64);
  // The quadrant boundaries and their neighbours, where the reduction cancels.
  for (int k = -40; k <= 40; ++k)
    for (const double x : {k * M_PI / 4, k * M_PI / 2}) {
      compare(x);
      compare(std::nextafter(x, -1e9));
      compare(std::nextafter(x, 1e9));
    }
  compare(0.0);
  compare(-0.0);
  EXPECT_LE(worst, 2.3e-16);
}

TEST(Trig, SinCosKeepsSignsAndExactValues) {
  double s = 1.0, c = 0.0;
  sin_cos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  sin_cos(-1e-300, s, c);
  EXPECT_EQ(s, -1e-300);
  EXPECT_EQ(c, 1.0);
  for (const double x : {0.3, 1.2, 2.5, 3.9, -0.7, -2.2, -3.3}) {
    sin_cos(x, s, c);
    EXPECT_NEAR(s * s + c * c, 1.0, 4e-16) << x;
    EXPECT_EQ(std::signbit(s), std::signbit(std::sin(x))) << x;
    EXPECT_EQ(std::signbit(c), std::signbit(std::cos(x))) << x;
  }
  sin_cos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

}  // namespace
}  // namespace duet
