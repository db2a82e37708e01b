#pragma once
// Config <-> Python dict: the dict has the fields of the CLI's --config JSON
// ({"ndt": {"cell_size_m": 0.05, ...}, "codebook": {"words": 50, ...}, "seed": 1}), and goes
// through the library's own JSON reader, so a bad field raises ConfigError naming it.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "ironbag/core/config.hpp"

namespace ironbag::python {

namespace py = pybind11;

/// The paper's defaults with the fields of `config` (when given) overridden.
using ConfigArg = std::optional<py::dict>;
Config config_from_py(const ConfigArg& config);
/// Every field, as nested dicts.
py::dict config_to_py(const Config& config);
/// A dict as JSON text, and JSON text as nested dicts (Python's json module): the settings cross
/// the boundary through the library's own JSON readers and writers.
std::string dict_to_json(const py::dict& dict);
py::dict json_to_dict(const std::string& text);
/// threads >= 0 (0 = all cores), else ValueError.
int check_threads(int threads);

}  // namespace ironbag::python
