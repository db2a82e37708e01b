// ironbag.train, ironbag.train_folder (ironbag/classify/trainer).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "arrays.hpp"
#include "bindings.hpp"
#include "config.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "model_handle.hpp"

namespace ironbag::python {

namespace {

// Training clouds straight from the caller's arrays: each is converted when training asks for
// it, on the training's threads, without the GIL (the arrays are referenced by the views).
// `objects` and `ups` are empty when not given (every cloud its own object; the camera's -y).
class ArraySource : public TrainingSource {
 public:
  ArraySource(const std::vector<PointsView>& views, const std::vector<int>& labels,
              const std::vector<std::string>& objects, const std::vector<std::optional<Eigen::Vector3d>>& ups,
              std::string what = "clouds")
      : views_(views), labels_(labels), objects_(objects), ups_(ups), what_(std::move(what)) {}
  std::size_t size() const override { return views_.size(); }
  int label(std::size_t i) const override { return labels_[i]; }
  Cloud cloud(std::size_t i) const override { return to_cloud(views_[i]); }
  std::string name(std::size_t i) const override { return what_ + "[" + std::to_string(i) + "]"; }
  std::string object(std::size_t i) const override { return objects_.empty() ? std::string() : objects_[i]; }
  std::optional<Eigen::Vector3d> up(std::size_t i) const override {
    return ups_.empty() ? std::nullopt : ups_[i];
  }

 private:
  const std::vector<PointsView>& views_;
  const std::vector<int>& labels_;
  const std::vector<std::string>& objects_;
  const std::vector<std::optional<Eigen::Vector3d>>& ups_;
  std::string what_;
};

// The per-cloud arguments of train(): one value per cloud, `what` naming them in the message.
void check_count(const py::sequence& values, std::size_t clouds, const char* what) {
  if (values.size() != clouds)
    throw py::value_error("clouds and " + std::string(what) + " differ in number (" + std::to_string(clouds) +
                          " and " + std::to_string(values.size()) + ")");
}

// Every item of `values` as a string; TypeError "what[i] must be <noun> (str), got <type>".
std::vector<std::string> str_items(const py::sequence& values, const char* what, const char* noun) {
  std::vector<std::string> out(values.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const py::object item = values[i];
    if (!py::isinstance<py::str>(item))
      throw py::type_error(std::string(what) + "[" + std::to_string(i) + "] must be " + noun + " (str), got " +
                           type_name(item));
    out[i] = item.cast<std::string>();
  }
  return out;
}

std::vector<std::string> objects_argument(const std::optional<py::sequence>& objects, std::size_t clouds) {
  if (!objects) return {};
  check_count(*objects, clouds, "objects");
  return str_items(*objects, "objects", "an object name");
}

std::vector<std::optional<Eigen::Vector3d>> ups_argument(const std::optional<py::sequence>& ups, std::size_t clouds) {
  if (!ups) return {};
  check_count(*ups, clouds, "ups");
  std::vector<std::optional<Eigen::Vector3d>> out(clouds);
  for (std::size_t i = 0; i < clouds; ++i) {
    const py::object up = (*ups)[i];
    if (up.is_none()) continue;
    const std::string what = "ups[" + std::to_string(i) + "]";
    std::vector<double> xyz;
    try {
      xyz = up.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw py::type_error(what + " must be None or 3 numbers (x, y, z), got " +
                           type_name(up));
    }
    out[i] = up_argument(xyz, what);
    check_direction(*out[i], what);
  }
  return out;
}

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
                  const TrainOptions& options, const TrainingSource* background = nullptr) {
  TrainReport report;
  Model model;
  {
    py::gil_scoped_release release;
    model = train(source, class_names, config, options, &report, background);
  }
  return std::make_shared<ModelHandle>(std::move(model), std::move(report));
}

ModelPtr train_arrays(const py::sequence& clouds, const py::sequence& labels, const ConfigArg& config, int threads,
                      const std::optional<py::function>& progress, const std::optional<py::sequence>& objects,
                      const std::optional<py::sequence>& ups, const std::optional<py::sequence>& background) {
  check_count(labels, clouds.size(), "labels");
  const std::vector<std::string> names = str_items(labels, "labels", "a class name");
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
  const std::vector<std::string> object_names = objects_argument(objects, views.size());
  const std::vector<std::optional<Eigen::Vector3d>> up_vectors = ups_argument(ups, views.size());
  std::vector<PointsView> background_views;
  if (background)
    for (std::size_t i = 0; i < background->size(); ++i)
      background_views.push_back(points_view((*background)[i], "background[" + std::to_string(i) + "]"));
  const std::vector<int> background_labels(background_views.size(), 0);
  const std::vector<std::string> no_objects;
  const std::vector<std::optional<Eigen::Vector3d>> no_ups;
  const ArraySource background_source(background_views, background_labels, no_objects, no_ups, "background");
  const Config c = config_from_py(config);
  return train_on(ArraySource(views, indices, object_names, up_vectors), classes, c, options_for(threads, progress),
                  background_views.empty() ? nullptr : &background_source);
}

ModelPtr train_folder(const std::filesystem::path& root, const ConfigArg& config, int threads,
                      const std::optional<py::function>& progress,
                      const std::optional<std::filesystem::path>& background) {
  const Config c = config_from_py(config);
  const TrainOptions options = options_for(threads, progress);
  io::Dataset dataset, background_set;
  {
    py::gil_scoped_release release;
    dataset = io::list_dataset(root.string());
    if (background) background_set = io::list_dataset(background->string());
  }
  const io::DatasetSource background_source(background_set);
  return train_on(io::DatasetSource(dataset), dataset.classes, c, options, background ? &background_source : nullptr);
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
    ``"signatures"``, ``"copies"`` (the translated and cut copies of ``classifier.grid_copies``
    and ``classifier.cut_copies``, in clouds), ``"background"`` (the background's clouds and
    copies), ``"classifier"`` (the linear fit),
    ``"outliers"``. An exception it raises stops training. Ctrl-C stops training too (at the
    next step).)doc";

}  // namespace

void define_train(py::module_& m) {
  m.def("train", &train_arrays, py::arg("clouds"), py::arg("labels"), py::arg("config") = py::none(),
        py::arg("threads") = 0, py::arg("progress") = py::none(), py::arg("objects") = py::none(),
        py::arg("ups") = py::none(), py::arg("background") = py::none(),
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
objects : sequence of str, optional
    The physical object each cloud shows (clouds of one object share its name), as the object
    folders of a data set: the default rejection is calibrated on objects held out of the
    training set, so that it expects new objects of a known class. None (default): every
    cloud is its own object, which calibrates on held-out clouds and rejects new objects more.
ups : sequence, optional
    Up (gravity's opposite) in each cloud's frame, for the upright shape features: one entry per
    cloud, None or 3 numbers (an (N, 3) array works). None (default): the camera's -y for
    every cloud, right for a sensor mounted level. Give the ups the clouds will be classified
    with (``Model.classify(points, up=...)``), as ``train_folder`` takes them from the
    manifests.
background : sequence of numpy.ndarray, optional
    Clouds of things that belong to no class (as ``clouds``; each weighs the same). The linear
    classifier learns them as one more class, weighted by ``classifier.background_weight``, and
    the model rejects a cloud it finds likely enough to be one of them (``Model.background``,
    docs/method.md §10). Needs the default method (InputError with ``classifier.method`` knn).

Returns
-------
Model
    With ``train_report`` filled in.

Raises
------
ValueError
    A cloud is not an (N, 3) or (H, W, 3) float32/float64 array; labels, objects or ups differ
    from clouds in number; an up is not 3 finite numbers, or is zero.
TypeError
    A label or an object name is not a str, or an up is not a sequence of numbers.
InputError
    A class has fewer than two clouds with a descriptor (a ``ValueError``).
ConfigError
    A bad config field (a ``ValueError``).
)doc").c_str());

  m.def("train_folder", &train_folder, py::arg("path"), py::arg("config") = py::none(), py::arg("threads") = 0,
        py::arg("progress") = py::none(), py::arg("background") = py::none(),
        (std::string(R"doc(Trains a model on a data set folder, as ``ironbag train --data`` does (the same model for the
same config).

Parameters
----------
path : str or os.PathLike
    The data set: ``DIR/<class>/<object>/<scan>.<ext>`` (or ``DIR/<class>/<scan>.<ext>``), any
    format :func:`read_cloud` reads. The classes are the folder names, sorted.
)doc") + kConfigDoc + R"doc(
background : str or os.PathLike, optional
    A data set of things that belong to no class, as ``ironbag train --background`` takes it
    (any class folders; every object weighs the same): see :func:`train`.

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
