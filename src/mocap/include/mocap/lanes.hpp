// Lanes: kLanes doubles in one value, every operation applied lane by lane (GCC/Clang vector
// extensions: SSE2 pairs of registers by default, whole registers in a function compiled for
// AVX2 or AVX-512). Used to decode several frames at once with exactly the scalar code's
// numbers: each lane performs the same IEEE operations, in the same order, as a double would
// (no reassociation, no FMA: -ffp-contract=off), and the helpers below (select, abs, sqrt,
// round_to_even, floor) have double overloads so one template serves both.
#pragma once
#include <cmath>
#include <cstdint>

namespace mocapz {

inline constexpr int kLanes = 4;

// alignas: without AVX enabled GCC aligns 32-byte vectors to 16 only, while a function compiled
// for AVX2 loads them as aligned to 32.
struct alignas(kLanes * sizeof(double)) LaneMask {
  using Bits = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));
  Bits v;  // per lane: all ones (true) or zero
  static LaneMask all() { return {Bits{} - 1}; }
  static LaneMask none() { return {Bits{}}; }
};
struct alignas(kLanes * sizeof(double)) Lanes {
  using Doubles = double __attribute__((vector_size(kLanes * sizeof(double))));
  Doubles v;
  Lanes() = default;
  Lanes(double x) : v(x - Doubles{}) {}  // every lane x (x − 0 is x, −0 too; x + 0 is not)
  explicit Lanes(Doubles d) : v(d) {}
  double operator[](int lane) const { return v[lane]; }
  void set(int lane, double x) { v[lane] = x; }
};

inline Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
inline Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
inline Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
inline Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
inline Lanes operator-(Lanes a) { return Lanes(-a.v); }
inline Lanes& operator+=(Lanes& a, Lanes b) { return a = a + b; }
inline Lanes& operator-=(Lanes& a, Lanes b) { return a = a - b; }
inline LaneMask operator<(Lanes a, Lanes b) { return {a.v < b.v}; }
inline LaneMask operator>(Lanes a, Lanes b) { return {a.v > b.v}; }
inline LaneMask operator<=(Lanes a, Lanes b) { return {a.v <= b.v}; }
inline LaneMask operator>=(Lanes a, Lanes b) { return {a.v >= b.v}; }
inline LaneMask operator==(Lanes a, Lanes b) { return {a.v == b.v}; }
inline LaneMask operator&&(LaneMask a, LaneMask b) { return {a.v & b.v}; }
inline LaneMask operator||(LaneMask a, LaneMask b) { return {a.v | b.v}; }
inline LaneMask operator!(LaneMask a) { return {~a.v}; }
inline bool lane(LaneMask m, int i) { return m.v[i] != 0; }
inline bool any(LaneMask m) {
  bool r = false;
  for (int i = 0; i < kLanes; ++i) r = r || m.v[i] != 0;
  return r;
}
inline bool any(bool b) { return b; }

// a where `m`, else b.
inline Lanes select(LaneMask m, Lanes a, Lanes b) { return Lanes(m.v ? a.v : b.v); }
inline double select(bool m, double a, double b) { return m ? a : b; }

// |x|, clearing the sign bit as std::fabs does (−0 → +0).
inline Lanes abs(Lanes x) {
  const LaneMask::Bits magnitude = LaneMask::Bits{} + INT64_MAX;
  return Lanes(reinterpret_cast<Lanes::Doubles>(reinterpret_cast<LaneMask::Bits>(x.v) & magnitude));
}
inline double abs(double x) { return std::fabs(x); }

// Correctly rounded, so any lane's equals std::sqrt's.
inline Lanes sqrt(Lanes x) {
  Lanes r;
  for (int i = 0; i < kLanes; ++i) r.v[i] = __builtin_sqrt(x.v[i]);
  return r;
}
inline double sqrt(double x) { return std::sqrt(x); }

// The nearest integer, ties to even (std::nearbyint in the default rounding mode): below 2^52
// adding and removing 2^52 (with x's sign) leaves exactly that integer; the sign of x is kept
// on a zero result, as nearbyint keeps it.
inline Lanes round_to_even(Lanes x) {
  const Lanes two52 = 4503599627370496.0;
  const LaneMask::Bits sign = LaneMask::Bits{} + INT64_MIN;
  const LaneMask::Bits x_sign = reinterpret_cast<LaneMask::Bits>(x.v) & sign;
  const Lanes shift(reinterpret_cast<Lanes::Doubles>(reinterpret_cast<LaneMask::Bits>(two52.v) | x_sign));
  const Lanes rounded = (x + shift) - shift;
  const Lanes signed_rounded(
      reinterpret_cast<Lanes::Doubles>(reinterpret_cast<LaneMask::Bits>(rounded.v) | x_sign));
  return select(abs(x) < two52, signed_rounded, x);
}
inline double round_to_even(double x) { return std::nearbyint(x); }

inline Lanes floor(Lanes x) {
  const Lanes r = round_to_even(x);
  return select(r > x, r - 1.0, r);
}
inline double floor(double x) { return std::floor(x); }

// Column `column` of kLanes rows (a channel of kLanes frames), lane l from rows[l].
inline Lanes gather(const double* const* rows, int column) {
  Lanes v;
  for (int l = 0; l < kLanes; ++l) v.set(l, rows[l][column]);
  return v;
}

}  // namespace mocapz
