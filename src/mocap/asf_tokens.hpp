// Token readers of the ASF reader (asf.cpp): dof names, axis orders, numbers filling a line,
// limits pairs, each failing with the file, line, column and what was expected.
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/error.hpp"
#include "mocap/skeleton.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz::asf_tokens {

std::string number_text(double v);
// Reads the remaining tokens of the line as dof names (at least one, no repeats).
std::vector<Channel> read_dofs(TextReader& in, const std::string& owner);
// An axis order such as XYZ: a permutation of X, Y and Z in any case, returned upper case
// (empty when it is not one); parse_axis_order fails at the current token instead.
std::string axis_order(std::string_view token);
std::string parse_axis_order(TextReader& in, std::string_view token, const std::string& owner);
double read_one_value(TextReader& in, const std::string& what);
// An ASF angle in degrees (`radians`: the :units say rad); one too large to be finite in
// degrees is an error on the current line.
double angle_in_degrees(const TextReader& in, bool radians, double v);
// Parses limits pairs from `first` (an already consumed token, may be empty) and the rest
// of the current line into b.limits (rotations in degrees); at most `want` pairs in total.
void read_limit_pairs(TextReader& in, Bone& b, std::size_t want, const std::string& owner,
                      std::string_view first, bool radians);

// Exactly `n` finite numbers filling the rest of the line.
template <std::size_t N>
std::array<double, N> read_values(TextReader& in, const std::string& what) {
  std::array<double, N> v{};
  std::string_view token;
  std::size_t count = 0;
  std::array<std::string_view, N> tokens{};
  std::array<int, N> columns{};
  while (in.next_token(token)) {
    if (count < N) {
      tokens[count] = token;
      columns[count] = in.token_column();
    }
    ++count;
  }
  if (count != N)
    throw InputError(in.path(), in.line_number(), in.token_column(),
                     "expected " + std::to_string(N) + (N == 1 ? " value for " : " values for ") + what + ", found " +
                         std::to_string(count));
  for (std::size_t i = 0; i < N; ++i) {
    if (!parse_double(tokens[i], v[i]) || !std::isfinite(v[i]))
      throw_expected(in.path(), in.line_number(), columns[i],
                     (N == 1 ? what : "value " + std::to_string(i + 1) + " of " + what) +
                         " (a finite number)",
                     describe_token(tokens[i]));
  }
  return v;
}

}  // namespace mocapz::asf_tokens
