// The `mocapz` Python module (docs/PYTHON.md): what its parts share. Arrays leave as numpy
// float32 (values) and int32 (indices); decoding and file reading run without the GIL.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // in every part: type casters must be the same everywhere

#include <memory>
#include <string>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz::python {
namespace py = pybind11;

// Frames [first, first + count) of a motion and the step to take through them: what a Python
// `frames=` argument (None, a slice or a range) selects of a motion of `frames` frames.
struct FrameSelection {
  int first = 0, count = 0, step = 1;
  int selected() const { return count == 0 ? 0 : (count - 1) / step + 1; }
};
FrameSelection select_frames(const py::object& frames, int frame_count);

// "lfemur.rx" / "Hips.Xrotation": one name per value of a frame, in frame order.
py::list channel_names(const Skeleton& skeleton);

// Names and paths from files as Python str: bytes that are not UTF-8 (a Latin-1 file name)
// become lone surrogates, os.fsdecode's rule, so they go back through os.fsencode intact.
py::str text(const std::string& bytes);
py::list texts(const std::vector<std::string>& bytes);
// Bytes for a message or repr (UTF-8, bytes that are not shown as U+FFFD).
std::string printable(const std::string& bytes);
// A path (str, bytes or os.PathLike) or a name (str or bytes) as the bytes it stands for.
std::string bytes_of(const py::handle& name_or_path);
// (selected frames × channels) float32 of `motion`'s frames as `selection` picks them.
py::array_t<float> channel_array(const Motion& motion, const FrameSelection& selection);
// (selected frames × joint points × 3) float32, cm; FK runs without the GIL.
py::array_t<float> position_array(const Motion& motion, const FrameSelection& selection);

void bind_errors(py::module_& m);    // mocapz.Error and its subclasses
void bind_skeleton(py::module_& m);
void bind_motion(py::module_& m);    // Motion, mocapz.read
void bind_archive(py::module_& m);   // Archive, MotionInfo, mocapz.open
void bind_compress(py::module_& m);  // mocapz.compress

// A Python wrapper of a skeleton (the class bind_skeleton defines).
py::object skeleton_object(std::shared_ptr<const Skeleton> skeleton);

}  // namespace mocapz::python
