#include "config.hpp"

#include "bindings.hpp"

namespace ironbag::python {

std::string dict_to_json(const py::dict& dict) {
  return py::module_::import("json").attr("dumps")(dict).cast<std::string>();
}

py::dict json_to_dict(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

Config config_from_py(const ConfigArg& config) {
  return config ? config_from_json(dict_to_json(*config), "config") : Config{};
}

py::dict config_to_py(const Config& config) { return json_to_dict(config_to_json(config)); }

int check_threads(int threads) {
  if (threads < 0) throw py::value_error("threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
  return threads;
}

void define_config(py::module_& m) {
  m.def(
      "default_config", [] { return config_to_py(Config{}); },
      R"doc(The default parameters (the paper's, section VI-A), as a dict.

Returns
-------
dict
    Every field of the configuration, nested as in the ``--config`` JSON of the ``ironbag``
    command: ``ndt``, ``iron``, ``whitening``, ``codebook``, ``signature``, ``knn``,
    ``outlier`` and ``seed``. Any subset of it can be passed as ``config`` to :func:`train`,
    :func:`train_folder`, :func:`ndt_map` and :func:`iron_descriptors`.
)doc");
}

}  // namespace ironbag::python
