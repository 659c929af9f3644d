// mocapz.open → mocapz.Archive: the archive's motions by name, each decoded on its own
// (only its bytes, codebook clusters and skeleton are read), from any number of threads.



#include "archive/archive.hpp"
#include "motion.hpp"

namespace mocapz::python {
namespace {

struct MotionInfo {
  int index = 0;
  std::string name, skeleton, format, source;
  int frames = 0;
  double fps = 0;
  codec::ErrorStats error;
};

class PyArchive {
 public:
  PyArchive(const std::string& path, std::uint64_t max_memory) {
    py::gil_scoped_release release;
    reader_ = std::make_shared<archive::ArchiveReader>(path, max_memory);
    path_ = path;
  }

  archive::ArchiveReader& reader() const {
    if (!reader_) throw py::value_error(printable(path_) + ": the archive is closed");
    return *reader_;
  }
  const std::string& path() const { return path_; }
  void close() { reader_.reset(); }

  // A motion named as `mocapz extract --motion` takes it (exact, or the part after the last
  // '/'), by index, or by its MotionInfo.
  int index_of(const py::object& motion) const {
    archive::ArchiveReader& r = reader();
    if (py::isinstance<MotionInfo>(motion)) return index_of(py::int_(motion.cast<const MotionInfo&>().index));
    if (py::isinstance<py::int_>(motion)) {
      int i = motion.cast<int>();
      if (i < 0) i += r.motion_count();
      if (i < 0 || i >= r.motion_count())
        throw py::index_error(printable(path_) + ": motion index " + py::str(motion).cast<std::string>() + " out of range (" +
                              std::to_string(r.motion_count()) + " motions)");
      return i;
    }
    const std::string name = bytes_of(motion);
    const int i = r.find(name);
    if (i < 0)
      throw py::key_error(printable(path_ + ": no motion named '" + name +
                                    "' (or the name is ambiguous; Archive.motions lists them)"));
    return i;
  }

  MotionInfo info(int i) const {
    archive::ArchiveReader& r = reader();
    MotionInfo m;
    m.index = i;
    m.name = r.names()[i];
    m.frames = r.frames(i);
    m.fps = r.fps(i);
    m.format = format_name(r.format(i));
    m.source = r.source_path(i);
    py::gil_scoped_release release;
    m.skeleton = r.skeleton_of(i)->name;
    m.error = r.stored_error(i);
    return m;
  }

  // The frames a selection needs, decoded alone (format 3 decodes only the runs that hold them).
  std::shared_ptr<const Motion> decode(int i, FrameSelection& s) const {
    archive::ArchiveReader& r = reader();
    const std::shared_ptr<archive::ArchiveReader> keep = reader_;  // close() from another thread
    py::gil_scoped_release release;
    auto motion = std::make_shared<const Motion>(r.decode_motion(i, {s.first, s.count}));
    s.first = 0;  // the decoded motion starts at the window
    return motion;
  }

 private:
  std::shared_ptr<archive::ArchiveReader> reader_;
  std::string path_;
};

py::dict error_dict(const codec::ErrorStats& e) {
  py::dict d;
  d["rms_cm"] = e.rms_cm;
  d["p99_cm"] = e.p99_cm;
  d["max_cm"] = e.max_cm;
  return d;
}

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(py::str(j.dump()));
}

void bind_motion_info(py::module_& m) {
  py::class_<MotionInfo>(m, "MotionInfo", "What the archive's index says of one motion (nothing decoded)")
      .def_readonly("index", &MotionInfo::index)
      .def_property_readonly("name", [](const MotionInfo& i) { return text(i.name); })
      .def_readonly("frames", &MotionInfo::frames)
      .def_readonly("fps", &MotionInfo::fps)
      .def_property_readonly("seconds", [](const MotionInfo& i) { return i.fps > 0 ? i.frames / i.fps : 0.0; })
      .def_property_readonly("skeleton", [](const MotionInfo& i) { return text(i.skeleton); },
                             "The skeleton's name (Archive.skeleton(motion) gives it all)")
      .def_readonly("format", &MotionInfo::format, "The source format: 'amc' or 'bvh'")
      .def_property_readonly("source", [](const MotionInfo& i) { return text(i.source); },
                             "The input file it was compressed from")
      .def_property_readonly("error", [](const MotionInfo& i) { return error_dict(i.error); },
                             "The joint error the encoder measured: rms_cm, p99_cm, max_cm")
      .def("__repr__", [](const MotionInfo& i) {
        return "<mocapz.MotionInfo '" + printable(i.name) + "': " + std::to_string(i.frames) + " frames, " + i.format + ">";
      });
}

}  // namespace

void bind_archive(py::module_& m) {
  bind_motion_info(m);
  py::class_<PyArchive>(m, "Archive", "A mocapz archive open for reading; safe to decode from several threads")
      .def_property_readonly("path", [](const PyArchive& a) { return text(a.path()); })
      .def_property_readonly("format_version", [](const PyArchive& a) { return a.reader().format_version(); })
      .def_property_readonly("names", [](const PyArchive& a) { return texts(a.reader().names()); })
      .def_property_readonly("motions", [](const PyArchive& a) {
        std::vector<MotionInfo> all;
        for (int i = 0; i < a.reader().motion_count(); ++i) all.push_back(a.info(i));
        return all;
      })
      .def_property_readonly("manifest", [](const PyArchive& a) {
        nlohmann::json manifest;
        {
          py::gil_scoped_release release;
          manifest = a.reader().manifest();
        }
        return json_to_python(manifest);
      })
      .def("__len__", [](const PyArchive& a) { return a.reader().motion_count(); })
      .def("__getitem__", [](const PyArchive& a, const py::object& motion) { return a.info(a.index_of(motion)); })
      .def("__contains__", [](const PyArchive& a, const py::object& name) { return a.reader().find(bytes_of(name)) >= 0; })
      .def("__iter__", [](const PyArchive& a) {
        std::vector<MotionInfo> all;
        for (int i = 0; i < a.reader().motion_count(); ++i) all.push_back(a.info(i));
        return py::iter(py::cast(all));
      })
      .def("skeleton", [](const PyArchive& a, const py::object& motion) {
        const int i = a.index_of(motion);
        std::shared_ptr<const Skeleton> s;
        {
          py::gil_scoped_release release;
          s = a.reader().skeleton_of(i);
        }
        return skeleton_object(s);
      }, py::arg("motion"))
      .def("channels", [](const PyArchive& a, const py::object& motion, const py::object& frames) {
        const int i = a.index_of(motion);
        FrameSelection s = select_frames(frames, a.reader().frames(i));
        const auto decoded = a.decode(i, s);
        return py::make_tuple(channel_array(*decoded, s), channel_names(*decoded->skeleton));
      }, py::arg("motion"), py::arg("frames") = py::none(),
         "(values, names): the decoded channels, (frames × channels) float32 in degrees and file units")
      .def("positions", [](const PyArchive& a, const py::object& motion, const py::object& frames) {
        const int i = a.index_of(motion);
        FrameSelection s = select_frames(frames, a.reader().frames(i));
        const auto decoded = a.decode(i, s);
        return position_array(*decoded, s);
      }, py::arg("motion"), py::arg("frames") = py::none(),
         "(frames × joints × 3) float32: the decoded joint positions in cm, joints as skeleton(motion).joints")
      .def("decode", [](const PyArchive& a, const py::object& motion, const py::object& frames) {
        const int i = a.index_of(motion);
        FrameSelection s = select_frames(frames, a.reader().frames(i));
        if (s.step != 1) throw py::value_error("decode: frames must be contiguous (a step of 1)");
        MotionView view;
        view.name = a.reader().names()[i];
        view.format = a.reader().format(i);
        view.motion = a.decode(i, s);
        return view;
      }, py::arg("motion"), py::arg("frames") = py::none(), "The decoded motion (those frames only) as a mocapz.Motion")
      .def("close", &PyArchive::close)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyArchive& a, const py::args&) { a.close(); })
      .def("__repr__", [](const PyArchive& a) {
        return "<mocapz.Archive '" + printable(a.path()) + "': " + std::to_string(a.reader().motion_count()) + " motions>";
      });

  m.def("open", [](const py::object& path, std::uint64_t max_memory) {
    return PyArchive(bytes_of(path), max_memory);
  }, py::arg("path"), py::arg("max_memory") = archive::kDefaultMemoryLimit,
     "Opens an archive (checks its format and version, reads its index). max_memory: the most one read or "
     "decode may allocate, in bytes, as `mocapz extract --max-memory`. Raises mocapz.ArchiveError.");
}

}  // namespace mocapz::python
