#include "asf_tokens.hpp"

#include <algorithm>
#include <charconv>

namespace mocapz::asf_tokens {

std::string quoted(std::string_view s) {
  std::string out;  // appended, not "'" + s + "'": GCC 12 warns (-Wrestrict) on that here
  out.reserve(s.size() + 2);
  out += '\'';
  out += s;
  out += '\'';
  return out;
}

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
      in.fail_message("dof " + quoted(token) + " listed twice for " + owner);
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


}  // namespace mocapz::asf_tokens
