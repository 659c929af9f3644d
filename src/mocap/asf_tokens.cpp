#include "asf_tokens.hpp"

#include <algorithm>
#include <charconv>

#include "mocap/rotation.hpp"

namespace mocapz::asf_tokens {

std::string number_text(double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

namespace {
// Parses "rx" / "TX" / "l" ...
Channel parse_channel(TextReader& in, std::string_view token, const std::string& owner) {
  static const std::array<const char*, 7> names = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
  for (std::size_t i = 0; i < names.size(); ++i)
    if (iequals(token, names[i])) return static_cast<Channel>(i);
  in.fail("a dof name (tx ty tz rx ry rz l) for " + owner, token);
}
}  // namespace

std::vector<Channel> read_dofs(TextReader& in, const std::string& owner) {
  std::vector<Channel> dofs;
  std::string_view token;
  while (in.next_token(token)) {
    Channel c = parse_channel(in, token, owner);
    if (std::find(dofs.begin(), dofs.end(), c) != dofs.end())
      in.fail_message("dof " + describe_token(token) + " listed twice for " + owner);
    dofs.push_back(c);
  }
  if (dofs.empty()) in.fail("at least one dof name (tx ty tz rx ry rz l) for " + owner, token);
  return dofs;
}

std::string axis_order(std::string_view token) {
  std::string order = ascii_upper(token);
  std::string sorted = order;
  std::sort(sorted.begin(), sorted.end());
  return sorted == "XYZ" ? order : std::string();
}

std::string parse_axis_order(TextReader& in, std::string_view token, const std::string& owner) {
  std::string order = axis_order(token);
  if (order.empty()) in.fail("an axis order (a permutation of XYZ) for " + owner, token);
  return order;
}

double read_one_value(TextReader& in, const std::string& what) {
  return read_values<1>(in, what)[0];
}

double angle_in_degrees(const TextReader& in, bool radians, double v) {
  const double d = radians ? v * kDegPerRad : v;
  if (std::isfinite(v) && !std::isfinite(d)) in.fail_message("angle out of range (a finite angle in degrees)");
  return d;
}

namespace {
// What the next token of a limits pair must hold: a pair "(min max)" may be split into
// tokens anywhere or run together ("(-180" "180)"), so each token resumes where the last one
// stopped.
enum class PairPart { Open, Min, Max, Close };
}  // namespace

void read_limit_pairs(TextReader& in, Bone& b, std::size_t want, const std::string& owner,
                      std::string_view first, bool radians) {
  PairPart part = PairPart::Open;
  double lo = 0, hi = 0;
  std::string_view token = first;
  bool have = !first.empty() || in.next_token(token);
  while (have) {
    while (!token.empty()) {
      if (part == PairPart::Open) {
        if (token.front() != '(') in.fail("'(' opening a limits pair of " + owner, token);
        if (b.limits.size() >= want)
          throw_expected(in.path(), in.line_number(), in.token_column(),
                         std::to_string(want) + (want == 1 ? " limit" : " limits") +
                             " (one per dof of " + owner + ")",
                         "more: " + describe_token(token));
        token.remove_prefix(1);
        part = PairPart::Min;
      } else if (part == PairPart::Min || part == PairPart::Max) {
        std::string_view num = token.substr(0, token.find(')'));
        if (num.empty()) in.fail("a limit value of " + owner, token);
        double v = 0;
        if (!parse_double(num, v) || std::isnan(v))
          in.fail("a limit value of " + owner + " (a number, inf or -inf)", num);
        token.remove_prefix(num.size());
        if (part == PairPart::Min) {
          lo = v;
          part = PairPart::Max;
          if (!token.empty()) in.fail("two values (min max) in a limits pair of " + owner, token);
        } else {
          hi = v;
          part = PairPart::Close;
        }
      } else {
        if (token.front() != ')') in.fail("')' closing a limits pair of " + owner, token);
        token.remove_prefix(1);
        std::size_t i = b.limits.size();
        if (is_rotation(b.dofs[i])) {
          lo = angle_in_degrees(in, radians, lo);
          hi = angle_in_degrees(in, radians, hi);
        }
        b.limits.push_back({lo, hi});
        part = PairPart::Open;
      }
    }
    have = in.next_token(token);
  }
  if (part != PairPart::Open)
    in.fail("the rest of the limits pair of " + owner + " (min max) on the same line", token);
}


}  // namespace mocapz::asf_tokens
