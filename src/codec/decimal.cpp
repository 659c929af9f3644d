#include "decimal.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace mocapz::codec {

Decimal shortest_decimal(double v) {
  char text[64];
  char* const end = std::to_chars(text, text + sizeof text - 1, v, std::chars_format::scientific).ptr;
  *end = '\0';  // strtol below reads to it
  Decimal d;
  const char* p = text;
  if (*p == '-') d.negative = 1, ++p;
  int after_point = 0;
  bool point = false;
  for (; p < end && *p != 'e'; ++p) {
    if (*p == '.') {
      point = true;
      continue;
    }
    d.mantissa = d.mantissa * 10 + static_cast<std::uint64_t>(*p - '0');
    after_point += point;
  }
  d.exponent = (p < end ? std::strtol(p + 1, nullptr, 10) : 0) - after_point;
  while (d.mantissa != 0 && d.mantissa % 10 == 0) d.mantissa /= 10, ++d.exponent;
  if (d.mantissa == 0) d.exponent = 0;
  return d;
}

bool decimal_value(const Decimal& d, double& v) {
  if (d.mantissa >= 100000000000000000ull || d.exponent < -400 || d.exponent > 400) return false;
  char text[64];
  const int n = std::snprintf(text, sizeof text, "%s%llue%lld", d.negative ? "-" : "",
                              static_cast<unsigned long long>(d.mantissa), static_cast<long long>(d.exponent));
  const auto r = std::from_chars(text, text + n, v);
  return r.ec == std::errc() && std::isfinite(v);
}

}  // namespace mocapz::codec
