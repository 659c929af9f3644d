// mocapz.Motion (a motion in memory: read from a file or decoded from an archive) and
// mocapz.read.
#include "motion.hpp"

#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::python {

py::tuple MotionView::channels(const py::object& frames) const {
  const FrameSelection s = select_frames(frames, motion->frame_count);
  return py::make_tuple(channel_array(*motion, s), channel_names(*motion->skeleton));
}

py::array_t<float> MotionView::positions(const py::object& frames) const {
  return position_array(*motion, select_frames(frames, motion->frame_count));
}

namespace {

// A single AMC or BVH file, found and parsed as a database job would (motion_io.hpp).
MotionView read_motion_file(const std::string& path, const std::string& asf, double fps, double cm_per_unit,
                            bool auto_unit) {
  py::gil_scoped_release release;
  const Discovery found = discover_motions({path}, asf);
  if (!found.problems.empty()) throw InputError(found.problems[0].path, 0, 0, found.problems[0].message);
  if (found.sources.size() != 1)
    throw InputError(path, 0, 0, "expected one .amc or .bvh file, found " + std::to_string(found.sources.size()) +
                                     " motions (mocapz.compress takes folders)");
  LoadSettings load;
  if (fps > 0) load.amc_fps = fps;
  if (cm_per_unit > 0) load.bvh_cm_per_unit = cm_per_unit;
  load.bvh_auto_unit = auto_unit;
  SkeletonCache cache;
  MotionView view;
  view.name = found.sources[0].name;
  view.format = found.sources[0].format;
  view.motion = std::make_shared<const Motion>(load_motion(found.sources[0], load, cache));
  return view;
}

}  // namespace

void bind_motion(py::module_& m) {
  py::class_<MotionView>(m, "Motion", "One motion's channels in memory (read from a file, or decoded from an archive)")
      .def_property_readonly("name", [](const MotionView& v) { return text(v.name); })
      .def_property_readonly("format", [](const MotionView& v) { return format_name(v.format); })
      .def_property_readonly("frames", [](const MotionView& v) { return v.motion->frame_count; })
      .def_property_readonly("fps", [](const MotionView& v) { return v.motion->fps; })
      .def_property_readonly("seconds", [](const MotionView& v) { return v.motion->seconds(); })
      .def_property_readonly("first_frame_number", [](const MotionView& v) { return v.motion->first_frame_number; },
                             "AMC: the number of its first frame in the file")
      .def_property_readonly("skeleton", [](const MotionView& v) { return skeleton_object(v.motion->skeleton); })
      .def_property_readonly("channel_names", [](const MotionView& v) { return channel_names(*v.motion->skeleton); })
      .def("channels", &MotionView::channels, py::arg("frames") = py::none(),
           "(values, names): values (frames × channels) float32 in degrees and file length units, "
           "names like 'lfemur.rx' or 'Hips.Xrotation'")
      .def("positions", &MotionView::positions, py::arg("frames") = py::none(),
           "(frames × joints × 3) float32: joint positions in cm, joints as skeleton.joints")
      .def("__len__", [](const MotionView& v) { return v.motion->frame_count; })
      .def("__repr__", [](const MotionView& v) {
        return "<mocapz.Motion '" + printable(v.name) + "': " + std::to_string(v.motion->frame_count) + " frames at " +
               py::str(py::float_(v.motion->fps)).cast<std::string>() + " fps>";
      });

  m.def(
      "read",
      [](const py::object& path, const py::object& asf, double fps, double cm_per_unit, bool auto_unit) {
        return read_motion_file(bytes_of(path), asf.is_none() ? std::string() : bytes_of(asf), fps, cm_per_unit, auto_unit);
      },
      py::arg("path"), py::arg("asf") = py::none(), py::arg("fps") = 0.0, py::arg("cm_per_unit") = 0.0,
      py::arg("auto_unit") = false,
      "Reads one .amc (its ASF: `asf`, else <subject>.asf beside it) or .bvh file. fps: the AMC frame rate "
      "(default 120); cm_per_unit: the BVH unit (default 1 cm), or auto_unit=True to guess it. "
      "Raises mocapz.InputError naming the file, line and what was expected.");
}

}  // namespace mocapz::python
