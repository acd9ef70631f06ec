// roughscan.Scenario (the scenario loader) and roughscan.run (the run verb's runner).
#include <atomic>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "app/navigation_run.hpp"
#include "app/report.hpp"
#include "app/runner.hpp"
#include "app/scenario_loader.hpp"
#include "app/verbs.hpp"
#include "python/bindings.hpp"
#include "python/scenario_handle.hpp"

namespace roughscan::python {

namespace {

namespace fs = std::filesystem;

// A Python value as the YAML text of an override: strings as given, everything else as
// JSON (a YAML subset: numbers, true/false, null, lists, mappings).
std::string YamlText(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  return py::module_::import("json").attr("dumps")(value).cast<std::string>();
}

// `overrides` ({"dotted.key": value}) as the loader's overrides, in the dict's order, each
// named "overrides KEY=VALUE" in messages.
std::vector<app::ScenarioOverride> OverridesOf(const py::dict& overrides) {
  std::vector<app::ScenarioOverride> out;
  for (const auto& [key, value] : overrides) {
    const std::string k = py::str(key).cast<std::string>();
    const std::string v = YamlText(value);
    out.push_back({k, v, "overrides " + k + "=" + v});
  }
  return out;
}

ScenarioHandle Load(const fs::path& path, const py::dict& overrides) {
  auto list = OverridesOf(overrides);
  py::gil_scoped_release release;
  return {std::make_shared<const app::Scenario>(app::LoadScenario(path, list))};
}

// A fresh folder under the system's temporary folder for a run without `out`.
fs::path TemporaryRunFolder() {
  static std::atomic<int> counter{0};
  const fs::path dir = fs::temp_directory_path() / ("roughscan_py_" + std::to_string(::getpid()) +
                                                    "_" + std::to_string(counter++));
  fs::create_directories(dir);
  return dir;
}

// roughscan.run: the run verb's runner (or the navigation loop when the scenario enables
// it) with no progress display; the report as a dict, files in `out` when given.
py::object Run(const py::object& what, const py::dict& overrides,
               const std::optional<fs::path>& out, bool figures) {
  std::shared_ptr<const app::Scenario> scenario;
  if (py::isinstance<ScenarioHandle>(what)) {
    if (!overrides.empty())
      throw py::value_error("run: give overrides to Scenario.load, not with a Scenario");
    scenario = what.cast<ScenarioHandle>().scenario;
  } else {
    scenario = Load(what.cast<fs::path>(), overrides).scenario;
  }
  app::RunOptions options;
  options.out_dir = out ? *out : TemporaryRunFolder();
  options.figures = figures && out.has_value();
  options.progress = false;
  options.summary = nullptr;
  app::Json report;
  {
    py::gil_scoped_release release;
    try {
      report = scenario->navigation.enabled ? app::RunNavigation(*scenario, options).report
                                            : app::RunScenario(*scenario, options).report;
    } catch (...) {
      if (!out) fs::remove_all(options.out_dir);
      throw;
    }
    if (!out) fs::remove_all(options.out_dir);
  }
  return ToPython(report);
}

}  // namespace

void BindScenario(py::module_& m) {
  py::class_<ScenarioHandle>(m, "Scenario",
                             "A validated scenario (YAML file plus overrides), as `roughscan run` "
                             "reads it.")
      .def_static("load", &Load, py::arg("path"), py::arg("overrides") = py::dict(),
                  R"(Reads a scenario file and applies `overrides` ({"dotted.key": value}, in
order; strings are YAML text, other values are written as JSON) with the CLI's checks.
Raises FileNotFoundError for a missing file, ValueError with the loader's one-line
message (file:line:column: key '...' must be ..., got ...) for a bad value.)")
      .def(
          "to_dict",
          [](const ScenarioHandle& self) { return ToPython(app::ScenarioToJson(*self.scenario)); },
          "Every key of the scenario with its value (the report's `scenario` section).")
      .def_property_readonly("name", [](const ScenarioHandle& s) { return s.scenario->name; })
      .def_property_readonly("seed", [](const ScenarioHandle& s) { return s.scenario->seed; })
      .def_property_readonly("frames", [](const ScenarioHandle& s) { return s.scenario->frames; })
      .def_property_readonly("backend", [](const ScenarioHandle& s) { return s.scenario->backend; })
      .def_property_readonly("path",
                             [](const ScenarioHandle& s) { return s.scenario->source.file; })
      .def("__repr__", [](const ScenarioHandle& s) {
        return "<roughscan.Scenario '" + s.scenario->name + "' from " +
               s.scenario->source.file.string() + ">";
      });

  m.def("run", &Run, py::arg("scenario"), py::arg("overrides") = py::dict(),
        py::arg("out") = py::none(), py::arg("figures") = false,
        R"(Runs a scenario end to end, as `roughscan run SCENARIO --quiet` does.

scenario: a path (with `overrides` as in Scenario.load) or a Scenario.
out: folder for report.json, series.csv (and figures/ with figures=True); None: no files
  are kept.
Returns the report (report.json) as a dict. The GIL is released during the run.)");
}

}  // namespace roughscan::python
