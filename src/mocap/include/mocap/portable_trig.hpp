// Trigonometry from +, −, ×, ÷ and √ only, for decoders whose numbers must be the same bits on
// every machine (docs/FORMAT.md, format 3): libm's results differ between versions and
// instruction sets, IEEE arithmetic does not. Written without data-dependent loops, so a lane
// of a vector register computes exactly what the scalar code does.
//
// Accuracy (tests/test_portable_trig.cpp, against long double over 10^6 arguments each):
// atan2 within 2 ulp of the correctly rounded value, asin within 3; sin and cos of degrees within
// 2e-16 absolute. Multiples of 90° are exact (cos 90° is 0, libm's 6e-17). The polynomials
// are Cephes' (S. L. Moshier, public domain): atan on [0, 0.66] after the reductions
// tan(3π/8) and π/4, sin and cos on [−π/4, π/4].
//
// Templates over T = double or Lanes (mocap/lanes.hpp): branches are selects, so every lane
// of a Lanes computes the double's bits (tests/test_lane_math.cpp).
#pragma once
#include <cmath>
#include <numbers>

#include "mocap/lanes.hpp"

namespace mocapz::portable {

// atan(x) for x ≥ 0.
template <class T>
inline T atan_nonnegative(T x) {
  constexpr double kTan3Pi8 = 2.41421356237309504880;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // π/2 − double(π/2)
  const auto large = x > T(kTan3Pi8), middle = !large && x > T(0.66);
  const T base = select(large, T(std::numbers::pi / 2), select(middle, T(std::numbers::pi / 4), T(0.0)));
  const T extra = select(large, T(kMoreBits), select(middle, T(0.5 * kMoreBits), T(0.0)));
  // Each lane divides only by its own branch's denominator (no 1/0 in a lane not taking it).
  const T numerator = select(large, T(-1.0), select(middle, x - 1.0, x));
  const T denominator = select(large, x, select(middle, x + 1.0, T(1.0)));
  const T t = select(large || middle, numerator / denominator, x);
  const T z = t * t;
  const T p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
               1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const T q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  return base + ((t * (z * p / q) + t) + extra);
}

// atan2(y, x) in radians, (−π, π]; atan2(0, 0) = 0, the sign of a zero y ignored.
template <class T>
inline T atan2(T y, T x) {
  const T ay = abs(y), ax = abs(x);
  // The first octant's angle, then reflected: no division by a zero x.
  const auto steep = ay > ax;
  const T ratio = select(steep, ax / select(steep, ay, T(1.0)), select(ax > T(0.0), ay / select(ax > T(0.0), ax, T(1.0)), T(0.0)));
  T a = atan_nonnegative(ratio);
  a = select(steep, std::numbers::pi / 2 - a, a);
  a = select(x < T(0.0), std::numbers::pi - a, a);
  return select(y < T(0.0), -a, a);
}

// asin(s) in radians for s in [−1, 1] (clamped).
template <class T>
inline T asin(T s) {
  const T c = select(s > T(1.0), T(1.0), select(s < T(-1.0), T(-1.0), s));
  return atan2(c, sqrt((1.0 - c) * (1.0 + c)));
}

// sin and cos of an angle in degrees: reduced by whole quarter turns in degrees (exactly, for
// |degrees| < 2^44), then the polynomials on [−π/4, π/4].
template <class T>
inline void sincos_degrees(T degrees, T& sine, T& cosine) {
  const T quarters = round_to_even(degrees / 90.0);
  const T r = (degrees - 90.0 * quarters) * (std::numbers::pi / 180.0);
  const T z = r * r;
  const T s = r + r * z *
                      (((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                          2.75573136213857245213e-6) * z - 1.98412698295895385996e-4) * z +
                        8.33333333332211858878e-3) * z - 1.66666666666666307295e-1);
  const T c = 1.0 - 0.5 * z +
              z * z *
                  (((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                      2.75573141792967388112e-7) * z + 2.48015872888517045348e-5) * z -
                    1.38888888888730564116e-3) * z + 4.16666666666665929218e-2);
  const T quadrant = quarters - 4.0 * floor(quarters / 4.0);  // 0, 1, 2 or 3
  const auto q0 = quadrant == T(0.0), q1 = quadrant == T(1.0), q2 = quadrant == T(2.0);
  sine = select(q0, s, select(q1, c, select(q2, -s, -c)));
  cosine = select(q0, c, select(q1, -s, select(q2, -c, s)));
}

}  // namespace mocapz::portable
