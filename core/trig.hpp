// Sine and cosine of one angle together, for the collision checks' forward
// kinematics (docs/performance.md), where libm's sincos was a sixth of a check.
//
// Written here rather than taken from libm because the checks need less than
// libm gives and pay for it: joint angles are a few radians, so a two-part
// Cody-Waite reduction by pi/2 is exact enough, and no special case (large
// arguments, NaN handling beyond propagation, errno) is needed.  The kernels
// are the classic minimax polynomials on [-pi/4, pi/4] (the coefficients of
// fdlibm's __kernel_sin / __kernel_cos).  Absolute error within 2.3e-16 for
// |x| <= 64 (tests/core/test_trig.cpp against std::sin / std::cos), and the
// same bits on every machine with IEEE doubles: no libm is involved.
#pragma once

#include <bit>
#include <cstdint>

namespace duet {

inline void sin_cos(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // the first 33 bits of pi/2: k * hi is exact
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // pi/2 - hi
  constexpr double kRound = 6755399441055744.0;           // 1.5 * 2^52: adding it rounds to an integer
  const double t = x * kTwoOverPi + kRound;
  const double k = t - kRound;  // the nearest integer to x / (pi/2)
  // The last bits of t's mantissa are k (mod 4), for any x: no conversion
  // that a NaN or a huge argument could make undefined.
  const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(t);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;  // in [-pi/4, pi/4], a little beyond by rounding
  const double z = r * r;
  const double sin_r = r + z * r *
                               (-1.66666666666666324348e-01 +
                                z * (8.33333333332248946124e-03 +
                                     z * (-1.98412698298579493134e-04 +
                                          z * (2.75573137070700676789e-06 +
                                               z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double poly = z * (4.16666666666666019037e-02 +
                           z * (-1.38888888888741095749e-03 +
                                z * (2.48015872894767294178e-05 +
                                     z * (-2.75573143513906633035e-07 +
                                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cos_r = w + (((1.0 - w) - hz) + z * poly);
  switch (quadrant & 3) {
    case 0: s = sin_r; c = cos_r; break;
    case 1: s = cos_r; c = -sin_r; break;
    case 2: s = -sin_r; c = -cos_r; break;
    default: s = -cos_r; c = sin_r; break;
  }
}

}  // namespace duet
