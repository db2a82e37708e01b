#include "config.hpp"

#include "bindings.hpp"

namespace ironbag::python {

Config config_from_py(const ConfigArg& config) {
  if (!config) return Config{};
  const std::string text = py::module_::import("json").attr("dumps")(*config).cast<std::string>();
  return config_from_json(text, "config");
}

py::dict config_to_py(const Config& config) {
  return py::module_::import("json").attr("loads")(config_to_json(config));
}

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
