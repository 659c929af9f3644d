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
#pragma once
#include <cmath>
#include <numbers>

namespace mocapz::portable {

// atan(x) for x ≥ 0.
inline double atan_nonnegative(double x) {
  constexpr double kTan3Pi8 = 2.41421356237309504880;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // π/2 − double(π/2)
  const bool large = x > kTan3Pi8, middle = !large && x > 0.66;
  const double base = large ? std::numbers::pi / 2 : middle ? std::numbers::pi / 4 : 0.0;
  const double extra = large ? kMoreBits : middle ? 0.5 * kMoreBits : 0.0;
  const double t = large ? -1.0 / x : middle ? (x - 1.0) / (x + 1.0) : x;
  const double z = t * t;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  return base + ((t * (z * p / q) + t) + extra);
}

// atan2(y, x) in radians, (−π, π]; atan2(0, 0) = 0, the sign of a zero y ignored.
inline double atan2(double y, double x) {
  const double ay = std::fabs(y), ax = std::fabs(x);
  // The first octant's angle, then reflected: no division by a zero x.
  const bool steep = ay > ax;
  const double ratio = (steep ? ax / ay : (ax > 0 ? ay / ax : 0.0));
  double a = atan_nonnegative(ratio);
  a = steep ? std::numbers::pi / 2 - a : a;
  a = x < 0 ? std::numbers::pi - a : a;
  return y < 0 ? -a : a;
}

// asin(s) in radians for s in [−1, 1] (clamped).
inline double asin(double s) {
  const double c = s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s);
  return atan2(c, std::sqrt((1.0 - c) * (1.0 + c)));
}

// sin and cos of an angle in degrees: reduced by whole quarter turns in degrees (exactly, for
// |degrees| < 2^44), then the polynomials on [−π/4, π/4].
inline void sincos_degrees(double degrees, double& sine, double& cosine) {
  const double quarters = std::nearbyint(degrees / 90.0);
  const double r = (degrees - 90.0 * quarters) * (std::numbers::pi / 180.0);
  const double z = r * r;
  const double s = r + r * z *
                           (((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                               2.75573136213857245213e-6) * z - 1.98412698295895385996e-4) * z +
                             8.33333333332211858878e-3) * z - 1.66666666666666307295e-1);
  const double c = 1.0 - 0.5 * z +
                   z * z *
                       (((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                           2.75573141792967388112e-7) * z + 2.48015872888517045348e-5) * z -
                         1.38888888888730564116e-3) * z + 4.16666666666665929218e-2);
  const double qm = quarters - 4.0 * std::floor(quarters / 4.0);  // 0, 1, 2 or 3
  const int quadrant = static_cast<int>(qm);
  sine = quadrant == 0 ? s : quadrant == 1 ? c : quadrant == 2 ? -s : -c;
  cosine = quadrant == 0 ? c : quadrant == 1 ? -s : quadrant == 2 ? -c : s;
}

}  // namespace mocapz::portable
