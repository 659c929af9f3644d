// The `mocapz` Python module (docs/PYTHON.md): archives to numpy, motion files to numpy,
// compression. C++ errors arrive as mocapz.Error subclasses carrying the CLI's messages.
#include <ios>

#include "archive/archive_error.hpp"
#include "archive/version.hpp"
#include "bindings.hpp"
#include "mocap/error.hpp"
#include "pipeline/job_config.hpp"

namespace mocapz::python {

PyObject* new_error(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("mocapz.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

// The message as str: a file's name in it that is not UTF-8 shows as U+FFFD, not a second error.
void set_error(PyObject* type, const char* what) { PyErr_SetString(type, printable(what).c_str()); }

void bind_errors(py::module_& m) {
  static PyObject* base = new_error(m, "Error", PyExc_Exception, "Every error mocapz raises");
  const auto both = [&](PyObject* builtin) { return py::make_tuple(py::handle(base), py::handle(builtin)).release().ptr(); };
  static PyObject* input = new_error(m, "InputError", both(PyExc_ValueError),
                                     "A motion file is malformed or unreadable (the message names file, line, column)");
  static PyObject* archive = new_error(m, "ArchiveError", both(PyExc_ValueError), "A file is not a readable mocapz archive");
  static PyObject* config = new_error(m, "ConfigError", both(PyExc_ValueError), "A setting that cannot be applied");
  static PyObject* limit = new_error(m, "FormatLimitError", both(PyExc_ValueError),
                                     "Valid data the chosen output cannot hold, or a motion over the tolerance");
  static PyObject* output = new_error(m, "OutputError", both(PyExc_OSError), "An output file cannot be written");
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const InputError& e) {
      set_error(input, e.what());
    } catch (const archive::ArchiveError& e) {
      set_error(archive, e.what());
    } catch (const pipeline::ConfigError& e) {
      set_error(config, e.what());
    } catch (const FormatLimitError& e) {
      set_error(limit, e.what());
    } catch (const std::ios_base::failure& e) {
      set_error(output, e.what());
    }
  });
}

}  // namespace mocapz::python

PYBIND11_MODULE(mocapz, m) {
  namespace mp = mocapz::python;
  m.doc() = "mocapz: compressed motion-capture archives to numpy (docs/PYTHON.md)";
  m.attr("__version__") = mocapz::kVersion;
  mp::bind_errors(m);
  mp::bind_skeleton(m);
  mp::bind_motion(m);
  mp::bind_archive(m);
  mp::bind_compress(m);
}
