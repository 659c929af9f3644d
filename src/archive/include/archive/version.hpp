// mocapz's version, the one place: the archive's creator attribute, `mocapz --version`, and
// CMakeLists.txt's project(VERSION) (read from this line).
#pragma once

namespace mocapz {

inline constexpr const char* kVersion = "0.1.0";

}  // namespace mocapz
