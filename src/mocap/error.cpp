#include "mocap/error.hpp"

namespace mocapz {
namespace {
std::string format_location(const std::string& path, int line, int column) {
  std::string s = path;
  if (line > 0) s.append(":").append(std::to_string(line));
  if (line > 0 && column > 0) s.append(":").append(std::to_string(column));
  return s;
}
}  // namespace

InputError::InputError(std::string path, int line, int column, const std::string& what)
    : std::runtime_error(format_location(path, line, column) + ": " + what),
      path_(std::move(path)),
      line_(line),
      column_(column),
      detail_(what) {}

void throw_expected(const std::string& path, int line, int column, const std::string& expected,
                    const std::string& found) {
  throw InputError(path, line, column, "expected " + expected + ", found " + found);
}

}  // namespace mocapz

namespace mocapz {

void contract_violated(const char* function, const std::string& rule) {
  std::string message = function;
  message += ": contract violated: ";
  message += rule;
  throw ContractViolation(message);
}

}  // namespace mocapz
