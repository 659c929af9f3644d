// A motion in memory as Python sees it: shared by mocapz.read and Archive.decode.
#pragma once
#include <memory>
#include <string>

#include "bindings.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::python {

struct MotionView {
  std::string name;
  MotionFormat format = MotionFormat::Amc;
  std::shared_ptr<const Motion> motion;  // its frames (for a decoded window: those only)

  py::tuple channels(const py::object& frames) const;
  py::array_t<float> positions(const py::object& frames) const;
};

}  // namespace mocapz::python
