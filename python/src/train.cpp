// ironbag.train, ironbag.train_folder (ironbag/classify/trainer).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "bindings.hpp"
#include "config.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "model_handle.hpp"

namespace ironbag::python {

namespace {

// Training clouds straight from the caller's arrays: each is converted when training asks for
// it, on the training's threads, without the GIL (the arrays are referenced by the views).
class ArraySource : public TrainingSource {
 public:
  ArraySource(const std::vector<PointsView>& views, const std::vector<int>& labels) : views_(views), labels_(labels) {}
  std::size_t size() const override { return views_.size(); }
  int label(std::size_t i) const override { return labels_[i]; }
  Cloud cloud(std::size_t i) const override { return to_cloud(views_[i]); }
  std::string name(std::size_t i) const override { return "clouds[" + std::to_string(i) + "]"; }

 private:
  const std::vector<PointsView>& views_;
  const std::vector<int>& labels_;
};

// Training's progress events to `callback(stage, done, total)` (when given), with the GIL; a
// pending KeyboardInterrupt (or an exception of the callback) stops training.
TrainOptions options_for(int threads, const std::optional<py::function>& callback) {
  TrainOptions options;
  options.threads = check_threads(threads);
  options.progress = [callback](const TrainProgress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (callback) (*callback)(to_string(p.stage), p.done, p.total);
  };
  return options;
}

ModelPtr train_on(const TrainingSource& source, const std::vector<std::string>& class_names, const Config& config,
                  const TrainOptions& options) {
  TrainReport report;
  Model model;
  {
    py::gil_scoped_release release;
    model = train(source, class_names, config, options, &report);
  }
  return std::make_shared<ModelHandle>(std::move(model), std::move(report));
}

ModelPtr train_arrays(const py::sequence& clouds, const py::sequence& labels, const ConfigArg& config, int threads,
                      const std::optional<py::function>& progress) {
  if (clouds.size() != labels.size())
    throw py::value_error("clouds and labels differ in number (" + std::to_string(clouds.size()) + " and " +
                          std::to_string(labels.size()) + ")");
  std::vector<std::string> names(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const py::object label = labels[i];
    if (!py::isinstance<py::str>(label))
      throw py::type_error("labels[" + std::to_string(i) + "] must be a class name (str), got " +
                           py::str(py::type::of(label).attr("__name__")).cast<std::string>());
    names[i] = label.cast<std::string>();
  }
  std::vector<std::string> classes = names;  // sorted by code point, as Python's sorted()
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  std::vector<int> indices(names.size());
  for (std::size_t i = 0; i < names.size(); ++i)
    indices[i] = static_cast<int>(std::lower_bound(classes.begin(), classes.end(), names[i]) - classes.begin());
  std::vector<PointsView> views;
  views.reserve(clouds.size());
  for (std::size_t i = 0; i < clouds.size(); ++i)
    views.push_back(points_view(clouds[i], "clouds[" + std::to_string(i) + "]"));
  const Config c = config_from_py(config);
  return train_on(ArraySource(views, indices), classes, c, options_for(threads, progress));
}

ModelPtr train_folder(const std::filesystem::path& root, const ConfigArg& config, int threads,
                      const std::optional<py::function>& progress) {
  const Config c = config_from_py(config);
  const TrainOptions options = options_for(threads, progress);
  io::Dataset dataset;
  {
    py::gil_scoped_release release;
    dataset = io::list_dataset(root.string());
  }
  return train_on(io::DatasetSource(dataset), dataset.classes, c, options);
}

constexpr const char* kConfigDoc = R"doc(config : dict, optional
    Parameters overriding the paper's defaults, the fields of the ``--config`` JSON of
    ``ironbag train`` (:func:`default_config` lists them all), e.g.
    ``{"codebook": {"words": 100}, "knn": {"neighbours": 9}, "seed": 3}``. A bad field raises
    ConfigError naming it.
threads : int, optional
    Threads to use; 0 (default) = all cores. The model does not depend on it.
progress : callable, optional
    Called as ``progress(stage, done, total)`` between steps of training, with ``stage`` one of
    ``"descriptors"``, ``"whitening"``, ``"kmeans"`` (done = iteration, total = the limit),
    ``"signatures"``, ``"outliers"``. An exception it raises stops training. Ctrl-C stops
    training too (at the next step).)doc";

}  // namespace

void define_train(py::module_& m) {
  m.def("train", &train_arrays, py::arg("clouds"), py::arg("labels"), py::arg("config") = py::none(),
        py::arg("threads") = 0, py::arg("progress") = py::none(),
        (std::string(R"doc(Trains a model on clouds held in memory.

The GIL is released while training runs (on ``threads`` threads); each cloud is converted when
training reaches it, so the arrays must not change until it returns.

Parameters
----------
clouds : sequence of numpy.ndarray
    Each an (N, 3) or (H, W, 3) float32/float64 array [m]; NaN points are skipped.
labels : sequence of str
    The class name of each cloud. The model's classes are the distinct names, sorted
    (``Model.class_names``); every class needs at least two clouds that give a descriptor.
)doc") + kConfigDoc + R"doc(

Returns
-------
Model
    With ``train_report`` filled in.

Raises
------
ValueError
    A cloud is not an (N, 3) or (H, W, 3) float32/float64 array, or clouds and labels differ
    in number.
TypeError
    A label is not a str.
InputError
    A class has fewer than two clouds with a descriptor (a ``ValueError``).
ConfigError
    A bad config field (a ``ValueError``).
)doc").c_str());

  m.def("train_folder", &train_folder, py::arg("path"), py::arg("config") = py::none(), py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        (std::string(R"doc(Trains a model on a data set folder, as ``ironbag train --data`` does (the same model for the
same config).

Parameters
----------
path : str or os.PathLike
    The data set: ``DIR/<class>/<object>/<scan>.<ext>`` (or ``DIR/<class>/<scan>.<ext>``), any
    format :func:`read_cloud` reads. The classes are the folder names, sorted.
)doc") + kConfigDoc + R"doc(

Returns
-------
Model
    With ``train_report`` filled in (``skipped_names`` are paths).

Raises
------
IoError
    The folder cannot be listed or holds no scan, or a scan cannot be read (an ``OSError``).
FormatError
    A scan breaks its format (a ``ValueError``).
InputError
    A class has fewer than two scans with a descriptor (a ``ValueError``).
ConfigError
    A bad config field (a ``ValueError``).
)doc").c_str());
}

}  // namespace ironbag::python
