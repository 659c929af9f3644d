// Constants of a motion stream as decimals (streams.cpp): the numbers text files hold cost a
// few bytes this way, not the 64 bits of a double.
#pragma once
#include <cstdint>

namespace mocapz::codec {

// A double as the shortest decimal that reads back to it (std::to_chars, then from_chars:
// both exact), ±mantissa·10^exponent: what text files hold, so a constant from a file costs a
// few bytes ("-12.3456": 21 bits of mantissa), not the 64 bits of the double. Scientific
// form: at most 17 digits (the shortest fixed form of 1.2345678901234568e20 has 21, past
// uint64); the same mantissa and exponent as the fixed form's wherever that one fits.
struct Decimal {
  int negative = 0;
  std::uint64_t mantissa = 0;  // < 10^17, no trailing zeros
  std::int64_t exponent = 0;
};

Decimal shortest_decimal(double v);
// The double a decimal reads as; false when it is not a finite double (a corrupt stream).
bool decimal_value(const Decimal& d, double& v);

}  // namespace mocapz::codec
