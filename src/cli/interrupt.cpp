#include "interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <algorithm>
#include <cstring>

#include "exit_codes.hpp"

namespace mocapz::cli {
namespace {
// Only async-signal-safe work in the handler: unlink, write, _exit on a fixed buffer.
char cleanup_path[4096] = {0};

extern "C" void on_interrupt(int) {
  if (cleanup_path[0] != '\0') ::unlink(cleanup_path);
  static const char message[] = "\nmocapz: interrupted; no archive written\n";
  [[maybe_unused]] auto ignored = ::write(2, message, sizeof message - 1);
  ::_exit(exit_code::kInterrupted);
}
}  // namespace

void install_interrupt_handlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // A file-size limit (ulimit -f) must fail the write with an error we report, not kill us.
  std::signal(SIGXFSZ, SIG_IGN);
}

void set_interrupt_cleanup(const std::string& path) {
  // The first byte is written last, so the handler never sees a half-written name.
  cleanup_path[0] = '\0';
  const std::size_t n = std::min(path.size(), sizeof cleanup_path - 1);
  if (n == 0) return;
  std::memcpy(cleanup_path + 1, path.data() + 1, n - 1);
  cleanup_path[n] = '\0';
  cleanup_path[0] = path[0];
}

}  // namespace mocapz::cli
