// Frame selections, channel and joint-position arrays, and the Skeleton class.
#include <Eigen/Core>
#include <algorithm>

#include "bindings.hpp"
#include "mocap/fk.hpp"

namespace mocapz::python {

FrameSelection select_frames(const py::object& frames, int frame_count) {
  FrameSelection s;
  if (frames.is_none()) return {0, frame_count, 1};
  py::slice slice;
  if (py::isinstance<py::slice>(frames)) {
    slice = frames.cast<py::slice>();
  } else if (py::isinstance(frames, py::module_::import("builtins").attr("range"))) {
    slice = py::slice(frames.attr("start"), frames.attr("stop"), frames.attr("step"));
  } else {
    throw py::type_error("frames: expected None, a slice (a[100:200] is frames=slice(100, 200)) or a range");
  }
  py::ssize_t start = 0, stop = 0, step = 0, length = 0;
  if (!slice.compute(frame_count, &start, &stop, &step, &length)) throw py::error_already_set();
  if (step <= 0) throw py::value_error("frames: the step must be positive (reverse the array afterwards)");
  if (length == 0) return {0, 0, 1};
  s.first = static_cast<int>(start);
  s.step = static_cast<int>(step);
  s.count = static_cast<int>((length - 1) * step + 1);  // first to last selected, inclusive
  return s;
}

py::list channel_names(const Skeleton& skeleton) {
  py::list names;
  const bool bvh = skeleton.format == SkeletonFormat::Bvh;
  for (const Bone& b : skeleton.bones)
    for (Channel c : b.dofs) names.append(text(b.name + "." + (bvh ? channel_name_bvh(c) : channel_name_asf(c))));
  return names;
}

py::str text(const std::string& bytes) {
  PyObject* s = PyUnicode_DecodeFSDefaultAndSize(bytes.data(), static_cast<Py_ssize_t>(bytes.size()));
  if (!s) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

py::list texts(const std::vector<std::string>& bytes) {
  py::list out;
  for (const std::string& b : bytes) out.append(text(b));
  return out;
}

std::string printable(const std::string& bytes) {
  PyObject* s = PyUnicode_DecodeUTF8(bytes.data(), static_cast<Py_ssize_t>(bytes.size()), "replace");
  if (!s) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s).cast<std::string>();
}

std::string bytes_of(const py::handle& name_or_path) {
  return py::module_::import("os").attr("fsencode")(name_or_path).cast<std::string>();
}

py::array_t<float> channel_array(const Motion& motion, const FrameSelection& s) {
  const int channels = motion.channel_count(), rows = s.selected();
  py::array_t<float> out({rows, channels});
  float* dst = out.mutable_data();
  for (int r = 0; r < rows; ++r) {
    const double* src = motion.frame(s.first + r * s.step);
    for (int c = 0; c < channels; ++c) *dst++ = static_cast<float>(src[c]);
  }
  return out;
}

py::array_t<float> position_array(const Motion& motion, const FrameSelection& s) {
  const int points = joint_point_count(*motion.skeleton), rows = s.selected();
  py::array_t<float> out({rows, points, 3});
  float* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    const ForwardKinematics fk(*motion.skeleton);
    Pose pose;
    for (int r = 0; r < rows; ++r) {
      fk.compute(motion.frame(s.first + r * s.step), pose);
      for (const Eigen::Vector3d& p : pose.position)
        for (int a = 0; a < 3; ++a) *dst++ = static_cast<float>(p[a]);
    }
  }
  return out;
}

namespace {

struct SkeletonView {
  std::shared_ptr<const Skeleton> skeleton;
};

py::array_t<std::int32_t> joint_parents(const Skeleton& s) {
  const std::vector<int> parents = joint_point_parents(s);
  py::array_t<std::int32_t> out(static_cast<py::ssize_t>(parents.size()));
  std::copy(parents.begin(), parents.end(), out.mutable_data());
  return out;
}

// The joint points of the rest pose (cm, world axes), and with `relative` each one's offset
// from its parent point.
py::array_t<double> rest_points(const Skeleton& s, bool relative) {
  Pose pose;
  ForwardKinematics(s).compute(rest_frame(s).data(), pose);
  const py::array_t<std::int32_t> parents = joint_parents(s);
  py::array_t<double> out({static_cast<py::ssize_t>(pose.position.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t j = 0; j < pose.position.size(); ++j) {
    const int parent = parents.at(j);
    const Eigen::Vector3d v = relative && parent >= 0 ? Eigen::Vector3d(pose.position[j] - pose.position[parent])
                                                      : pose.position[j];
    for (int a = 0; a < 3; ++a) o(j, a) = v[a];
  }
  return out;
}

}  // namespace

py::object skeleton_object(std::shared_ptr<const Skeleton> skeleton) { return py::cast(SkeletonView{std::move(skeleton)}); }

void bind_skeleton(py::module_& m) {
  py::class_<SkeletonView>(m, "Skeleton",
                           "A motion's skeleton. Joints are its joint points: every bone's point (ASF: the bone's end; "
                           "BVH: the joint, End Sites included), then the start of each ASF bone below the root that "
                           "translates, in the order of positions() arrays.")
      .def_property_readonly("name", [](const SkeletonView& v) { return text(v.skeleton->name); })
      .def_property_readonly("format", [](const SkeletonView& v) {
        return v.skeleton->format == SkeletonFormat::Asf ? "asf" : "bvh";
      })
      .def_property_readonly("cm_per_unit", [](const SkeletonView& v) { return v.skeleton->cm_per_unit; },
                             "Centimetres per length unit of the file")
      .def_property_readonly("bones", [](const SkeletonView& v) {
        py::list names;
        for (const Bone& b : v.skeleton->bones) names.append(text(b.name));
        return names;
      })
      .def_property_readonly("joints", [](const SkeletonView& v) {
        py::list names;
        for (int j = 0; j < joint_point_count(*v.skeleton); ++j) names.append(text(joint_point_name(*v.skeleton, j)));
        return names;
      })
      .def_property_readonly("parents", [](const SkeletonView& v) { return joint_parents(*v.skeleton); },
                             "Per joint, the index of its parent joint (-1 for the root)")
      .def_property_readonly("offsets", [](const SkeletonView& v) { return rest_points(*v.skeleton, true); },
                             "Per joint, (3,) cm: its rest position minus its parent's (world axes)")
      .def_property_readonly("rest_positions", [](const SkeletonView& v) { return rest_points(*v.skeleton, false); },
                             "Per joint, (3,) cm: where it is in the rest pose")
      .def_property_readonly("channel_names", [](const SkeletonView& v) { return channel_names(*v.skeleton); })
      .def("__len__", [](const SkeletonView& v) { return joint_point_count(*v.skeleton); })
      .def("__repr__", [](const SkeletonView& v) {
        return "<mocapz.Skeleton '" + printable(v.skeleton->name) + "': " + std::to_string(v.skeleton->bones.size()) + " bones, " +
               std::to_string(joint_point_count(*v.skeleton)) + " joints>";
      });
}

}  // namespace mocapz::python
