// SIGINT/SIGTERM during a job: remove the archive's temporary file (if one is being
// written) and exit with code 130, so no half archive is ever left behind. SIGXFSZ is
// ignored so that a file-size limit shows up as a write error (exit 5), like a full disk.
#pragma once
#include <string>

namespace mocapz::cli {

void install_interrupt_handlers();
// The temporary file to remove on interrupt ("" for none). Not thread-safe: the main
// thread sets it around the write.
void set_interrupt_cleanup(const std::string& path);

}  // namespace mocapz::cli
