// mocapz.compress: the database job of `mocapz compress`, with settings as keyword arguments
// and progress reported to a Python callable.
#include <tbb/global_control.h>

#include <filesystem>
#include <optional>

#include "archive/archive.hpp"
#include "bindings.hpp"
#include "mocap/error.hpp"
#include "pipeline/database_job.hpp"
#include "pipeline/job_config.hpp"

namespace fs = std::filesystem;

namespace mocapz::python {
namespace {


std::vector<std::string> input_paths(const py::object& inputs) {
  if (py::isinstance<py::str>(inputs) || py::isinstance<py::bytes>(inputs) || py::hasattr(inputs, "__fspath__"))
    return {bytes_of(inputs)};
  std::vector<std::string> paths;
  for (const py::handle& p : inputs) paths.push_back(bytes_of(p));
  return paths;
}

// The config file, then the keyword settings (as one JSON object: types as Python gave them).
pipeline::JobConfig job_config(const py::object& config, const py::dict& settings) {
  pipeline::JobConfig job;
  if (!config.is_none()) pipeline::apply_config_file(bytes_of(config), job);
  if (!settings.empty()) {
    const std::string text = py::module_::import("json").attr("dumps")(settings).cast<std::string>();
    pipeline::apply_config_text(text, "compress() settings", job);
  }
  if (const std::string e = pipeline::validate(job); !e.empty()) throw pipeline::ConfigError(e);
  return job;
}

py::dict summary(const pipeline::JobResult& r, const std::string& output) {
  py::dict d;
  d["motions"] = r.contents.database.motions.size();
  py::list failed;
  for (const pipeline::InputFailure& f : r.failures) failed.append(py::make_tuple(text(f.path), text(f.message)));
  d["failed"] = failed;
  d["notes"] = texts(r.notes);
  d["frames"] = r.frames;
  d["seconds_of_motion"] = r.seconds_of_motion;
  d["input_bytes"] = r.input_bytes;
  const auto bytes = fs::file_size(output);
  d["archive_bytes"] = bytes;
  d["ratio"] = bytes > 0 ? double(r.input_bytes) / double(bytes) : 0.0;
  py::dict error;
  error["rms_cm"] = r.error.rms_cm;
  error["p99_cm"] = r.error.p99_cm;
  error["max_cm"] = r.error.max_cm;
  d["error"] = error;
  return d;
}

}  // namespace

void bind_compress(py::module_& m) {
  m.def(
      "compress",
      [](const py::object& inputs, const py::object& output, const py::object& config, const py::object& threads,
         const py::object& progress, const py::object& asf, bool strict, const py::kwargs& settings) {
        const std::string out = bytes_of(output);
        const pipeline::JobConfig job_settings = job_config(config, settings);
        const fs::path folder = fs::path(out).parent_path().empty() ? fs::path(".") : fs::path(out).parent_path();
        if (!fs::is_directory(folder)) throw std::ios_base::failure(out + ": cannot write here (folder " + folder.string() + " missing)");
        pipeline::JobOptions job;
        job.inputs = input_paths(inputs);
        if (!asf.is_none()) job.asf_override = bytes_of(asf);
        job.load = job_settings.load;
        job.codec = job_settings.codec;
        // The callback runs with the GIL taken; its first exception stops further calls and
        // is raised when the job returns (before anything is written).
        std::optional<py::error_already_set> callback_error;
        if (!progress.is_none())
          job.progress = [&](const pipeline::JobProgress& p) {
            py::gil_scoped_acquire gil;
            if (callback_error) return;
            try {
              progress(p.stage, p.done, p.total, p.frames_done, p.frames_total);
            } catch (py::error_already_set& e) {
              callback_error = std::move(e);
            }
          };
        std::optional<tbb::global_control> limit;
        if (!threads.is_none()) limit.emplace(tbb::global_control::max_allowed_parallelism, std::max(1, threads.cast<int>()));
        pipeline::JobResult result;
        {
          py::gil_scoped_release release;
          result = pipeline::run_database_job(job);
        }
        if (callback_error) throw std::move(*callback_error);
        if (result.contents.database.motions.empty()) {
          const std::string why = result.failures.empty() ? "no motion files found" : result.failures[0].message;
          throw InputError(job.inputs.empty() ? "" : job.inputs[0], 0, 0, "no motion could be read (" + why + "); no archive written");
        }
        if (strict && !result.failures.empty())
          throw InputError(result.failures[0].path, 0, 0,
                           std::to_string(result.failures.size()) + " input(s) failed and strict=True; no archive written: " +
                               result.failures[0].message);
        {
          py::gil_scoped_release release;
          archive::write_archive(out, result.contents);
        }
        if (!result.over_tolerance.empty())
          throw FormatLimitError(result.over_tolerance[0] + ": a joint is over the " +
                                 std::to_string(job.codec.tolerance_cm) + " cm tolerance after every fix-up (" +
                                 std::to_string(result.over_tolerance.size()) + " motion(s); the archive holds them as they are)");
        py::dict d = summary(result, out);
        if (!result.failures.empty())
          py::module_::import("warnings").attr("warn")(std::to_string(result.failures.size()) + " input(s) failed: " +
                                                       printable(result.failures[0].message));
        return d;
      },
      py::arg("inputs"), py::arg("output"), py::arg("config") = py::none(), py::arg("threads") = py::none(),
      py::arg("progress") = py::none(), py::arg("asf") = py::none(), py::arg("strict") = false,
      "Compresses every motion under `inputs` (files and folders) into the archive `output`, as "
      "`mocapz compress`. config: a JSON settings file; **settings: any setting of configs/default.json "
      "(tolerance_cm=0.5, amc_fps=60, ...), applied after it. progress(stage, done, total, frames_done, frames_total) is called as the "
      "job advances. Inputs that fail are skipped, listed in the result's 'failed' and warned about "
      "(strict=True raises instead). Returns a summary dict (motions, ratio, error, ...).");
}

}  // namespace mocapz::python
