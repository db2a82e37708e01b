// ironbag.Model and ironbag.Classification (ironbag/classify, docs/method.md §7-8; the model file of
// ironbag/io).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <optional>

#include "bindings.hpp"
#include "classification.hpp"
#include "config.hpp"
#include "ironbag/bag/shape.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/parallel.hpp"
#include "ironbag/classify/model_file.hpp"
#include "model_handle.hpp"

namespace ironbag::python {

ModelHandle::ModelHandle(Model model, std::optional<TrainReport> report)
    : model_(std::make_shared<const Model>(std::move(model))), report_(std::move(report)) {}

ModelHandle::Worker& ModelHandle::worker() {
  std::unique_ptr<Worker>& w = workers_.local();
  if (!w) w = std::make_unique<Worker>(*model_);
  return *w;
}

namespace {

using Result = NamedClassification;

// load_model reports a file it cannot open or read as a ModelFileError; to Python that is a file
// error (IoError, an OSError), with the library's message. Corrupt content stays a ModelFileError.
Model load(const std::string& path) {
  try {
    return load_model(path);
  } catch (const ModelFileError& e) {
    std::error_code ec;
    if (::access(path.c_str(), R_OK) != 0 || !std::filesystem::is_regular_file(path, ec)) {
      const std::string what = e.what();
      const std::size_t prefix = e.path().size() + 2;  // IoError's "<path>: "
      throw IoError(e.path(), what.size() > prefix ? what.substr(prefix) : what);
    }
    throw;
  }
}

Result classify_one(ModelHandle& h, const PointsView& view, bool reject,
                    const std::optional<std::vector<double>>& up = std::nullopt) {
  ClassifyOptions options;
  options.reject = reject;
  options.up = up_argument(up);
  if (options.up) check_direction(*options.up, "up");
  py::gil_scoped_release release;
  ModelHandle::Worker& w = h.worker();
  return h.named(w.classifier.classify(point_span(view, w.cloud), options));
}

// Every cloud on `threads` threads (0 = all cores), each thread with its own classifier; results
// by index, so they never depend on the thread count. The error of the first failing cloud (by
// index) is raised, an InputError naming the cloud.
std::vector<Result> classify_many(ModelHandle& h, const py::iterable& clouds, bool reject, int threads) {
  check_threads(threads);
  std::vector<PointsView> views;
  for (const py::handle& cloud : clouds) views.push_back(points_view(cloud, "clouds[" + std::to_string(views.size()) + "]"));
  std::vector<Classification> out(views.size());
  std::vector<std::exception_ptr> errors(views.size());
  ClassifyOptions options;
  options.reject = reject;
  {
    py::gil_scoped_release release;
    with_threads(threads, [&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, views.size(), 1),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          ModelHandle::Worker& w = h.worker();
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                            try {
                              out[i] = w.classifier.classify(point_span(views[i], w.cloud), options);
                            } catch (...) {
                              errors[i] = std::current_exception();
                            }
                          }
                        });
    });
    for (std::size_t i = 0; i < errors.size(); ++i) {
      if (!errors[i]) continue;
      try {
        std::rethrow_exception(errors[i]);
      } catch (const InputError& e) {
        throw InputError("clouds[" + std::to_string(i) + "]: " + e.what());
      }
    }
  }
  std::vector<Result> results;
  results.reserve(out.size());
  for (Classification& c : out) results.push_back(h.named(std::move(c)));
  return results;
}

// The C++ side of bench/bench_python.py: `repeat` classifications of one cloud in a C++ loop,
// each timed on its own (seconds), with the classifier the Python calls use.
py::array_t<double> time_classify(ModelHandle& h, const PointsArg& points, int repeat, bool reject) {
  const PointsView view = points_view(points);
  ClassifyOptions options;
  options.reject = reject;
  std::vector<double> seconds(static_cast<std::size_t>(std::max(repeat, 0)));
  {
    py::gil_scoped_release release;
    ModelHandle::Worker& w = h.worker();
    const Cloud cloud = to_cloud(view);  // the C++ side classifies a Cloud of its own
    for (double& s : seconds) {
      const auto t0 = std::chrono::steady_clock::now();
      const Classification c = w.classifier.classify(cloud, options);
      s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  return py::array_t<double>(static_cast<py::ssize_t>(seconds.size()), seconds.data());
}

py::dict report_dict(const TrainReport& r, const std::vector<std::string>& classes) {
  py::dict per_class, seconds;
  for (std::size_t c = 0; c < classes.size() && c < r.clouds_per_class.size(); ++c)
    per_class[py::str(classes[c])] = r.clouds_per_class[c];
  seconds["descriptors"] = r.seconds_descriptors;
  seconds["whitening"] = r.seconds_whitening;
  seconds["kmeans"] = r.seconds_kmeans;
  seconds["signatures"] = r.seconds_signatures;
  seconds["outliers"] = r.seconds_outliers;
  seconds["total"] = r.seconds_total;
  py::dict d;
  d["clouds"] = r.clouds;
  d["skipped_clouds"] = r.skipped_clouds;
  d["skipped_names"] = r.skipped_names;
  d["clouds_per_class"] = per_class;
  d["descriptors"] = r.descriptors;
  d["whitened_dim"] = r.whitened_dim;
  d["kmeans_iterations"] = r.kmeans.iterations;
  d["kmeans_converged"] = r.kmeans.converged;
  d["background_clouds"] = r.background_clouds;
  d["skipped_background"] = r.skipped_background;
  d["seconds"] = seconds;
  return d;
}

// A read-only view of a matrix of the model, kept valid by the Python Model `self`.
py::array model_matrix(const py::object& self, const RowMatrixf& m) {
  return read_only(py::array_t<float>({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())},
                                      {static_cast<py::ssize_t>(m.cols() * sizeof(float)), py::ssize_t{sizeof(float)}},
                                      m.data(), self));
}

void define_classification(py::module_& m) {
  py::class_<Result> classification_class(m, "Classification", R"doc(The result of :meth:`Model.classify`: the class, the kNN weights and the
outlier test (docs/method.md §7-8). Compare with ``ironbag classify --json``: the same fields.)doc");
  in_package(classification_class)
      .def_property_readonly(
          "label", [](const Result& r) { return r.name(r.c.label); },
          "str or None: the class, or None when outlier rejection says unknown.")
      .def_property_readonly(
          "label_index", [](const Result& r) { return r.c.label; },
          "int: index of ``label`` in ``Model.class_names``, -1 when unknown.")
      .def_property_readonly(
          "nearest_class", [](const Result& r) { return r.name(r.c.nearest_class); },
          "str: the classifier's answer (kNN winner or most probable class), before rejection.")
      .def_property_readonly(
          "nearest_index", [](const Result& r) { return r.c.nearest_class; },
          "int: index of ``nearest_class`` in ``Model.class_names``.")
      .def_property_readonly(
          "weights", &Result::weights,
          "dict: per class (name -> float), the largest wins: the kNN weight (docs/method.md §7) or the linear "
          "classifier's probability (docs/method.md §10).")
      .def_property_readonly(
          "d2", [](const Result& r) { return r.c.d2; },
          "float: squared Mahalanobis distance of the signature to ``nearest_class`` (docs/method.md §8).")
      .def_property_readonly(
          "threshold", [](const Result& r) { return r.c.threshold; },
          "float: the model's rejection threshold (chi-squared quantile at ``outlier.p``, or the neighbour "
          "distance calibrated on held-out training objects, docs/method.md §10).")
      .def_property_readonly(
          "score", [](const Result& r) { return r.c.score; },
          "float: what the rejection compares with ``threshold``: ``d2`` (outlier.method chi_squared) or the "
          "distance to the k-th nearest training signature of ``nearest_class`` (neighbour).")
      .def_property_readonly(
          "rejected", [](const Result& r) { return r.c.rejected; },
          "bool: ``score > threshold`` with rejection on (then ``label`` is None).")
      .def_property_readonly(
          "background", [](const Result& r) { return r.c.background; },
          "float: for a model trained with a background (``train_folder(..., background=...)``), the linear "
          "classifier's probability that the cloud is background, which rejects it from "
          "``classifier.background_probability`` on (``weights`` are the known classes' without it); 0 otherwise.")
      .def_property_readonly(
          "cells", [](const Result& r) { return r.c.cells; }, "int: NDT cells of the cloud.")
      .def_property_readonly(
          "descriptors", [](const Result& r) { return r.c.descriptors; },
          "int: IRON descriptors the signature was made of.")
      .def_property_readonly(
          "signature",
          [](const py::object& self) {
            const VectorXf& s = self.cast<const Result&>().c.signature;
            return read_only(py::array_t<float>({s.size()}, {py::ssize_t{sizeof(float)}}, s.data(), self));
          },
          "numpy.ndarray: (K,) float32, the cloud's signature (sums to 1), a read-only view.")
      .def_property_readonly(
          "shape",
          [](const py::object& self) {
            const VectorXf& s = self.cast<const Result&>().c.shape;
            return read_only(py::array_t<float>({s.size()}, {py::ssize_t{sizeof(float)}}, s.data(), self));
          },
          "numpy.ndarray: (S,) float32, the cloud's shape features (docs/method.md §10; S = 89 for the "
          "default method: 43, 16 upright ones and 30 cell shapes), a read-only view; empty for a model without them.")
      .def(
          "to_dict",
          [](const Result& r) {
            py::dict d;
            d["label"] = r.c.label < 0 ? py::str("unknown") : py::str(r.name(r.c.label));
            d["nearest_class"] = r.name(r.c.nearest_class);
            d["weights"] = r.weights();
            d["d2"] = r.c.d2;
            d["score"] = r.c.score;
            d["threshold"] = r.c.threshold;
            d["rejected"] = r.c.rejected;
            if (r.background_class) {
              d["background"] = r.c.background;
              d["background_rejected"] = r.c.background_rejected;
            }
            d["cells"] = r.c.cells;
            d["descriptors"] = r.c.descriptors;
            return d;
          },
          R"doc(The fields of ``ironbag classify --json`` (without ``path``).

Returns
-------
dict
    ``label`` (the class or ``"unknown"``, as the command prints it), ``nearest_class``,
    ``weights``, ``d2``, ``score`` (printed by the command for the neighbour rejection only),
    ``threshold``, ``rejected``, ``background`` and ``background_rejected`` (a model with a
    background only), ``cells``, ``descriptors``.
)doc")
      .def("__repr__", [](const Result& r) {
        return "<ironbag.Classification " + (r.c.label < 0 ? std::string("unknown") : (*r.names)[static_cast<std::size_t>(r.c.label)]) +
               " (nearest " + (*r.names)[static_cast<std::size_t>(r.c.nearest_class)] + ", d2 " +
               std::to_string(r.c.d2) + (r.c.rejected ? ", rejected)>" : ")>");
      });
}

}  // namespace

void define_classify(py::module_& m) {
  define_classification(m);
  py::class_<ModelHandle, ModelPtr> model_class(m, "Model", R"doc(A trained IRON-BAG model: the code book, the training signatures and the
class Gaussians, with the parameters it was trained with. Made by :func:`train`,
:func:`train_folder` or :meth:`Model.load`.

Immutable, and safe to share between threads: :meth:`classify`, :meth:`classify_many` and
:meth:`signature` release the GIL, and each thread that calls them classifies with its own
classifier (made on its first call and kept while the model lives).)doc");
  in_package(model_class)
      .def_static(
          "load",
          [](const std::filesystem::path& path) {
            Model model;
            {
              py::gil_scoped_release release;
              model = load(path.string());
            }
            return std::make_shared<ModelHandle>(std::move(model));
          },
          py::arg("path"),
          R"doc(Loads a model file (written by :meth:`save` or ``ironbag train``).

Parameters
----------
path : str or os.PathLike
    The model file.

Returns
-------
Model

Raises
------
IoError
    The file cannot be opened or read (an ``OSError``).
ModelFileError
    The file is corrupt, truncated, of a future version or not a model (a ``ValueError``).
)doc")
      .def(
          "save",
          [](const ModelHandle& h, const std::filesystem::path& path) {
            py::gil_scoped_release release;
            save_model(h.model(), path.string());
          },
          py::arg("path"),
          R"doc(Writes the model file (docs/model-format.md): versioned, checksummed, written to a temporary
file beside ``path`` and renamed, so a crash never leaves a half-written model.

Parameters
----------
path : str or os.PathLike
    The model file to write (replaced when it exists).

Raises
------
IoError
    The file cannot be written (an ``OSError``).
)doc")
      .def_property_readonly(
          "class_names", [](const ModelHandle& h) { return h.model().class_names; },
          "list of str: the classes, in the order of their indices (sorted by name when trained here).")
      .def_property_readonly(
          "config", [](const ModelHandle& h) { return config_to_py(h.model().config); },
          "dict: the parameters the model was trained with (a copy; the fields of :func:`default_config`).")
      .def_property_readonly(
          "num_signatures", [](const ModelHandle& h) { return h.model().signatures.rows(); },
          "int: the training signatures the kNN searches (one per usable training cloud).")
      .def_property_readonly(
          "words", [](const ModelHandle& h) { return h.model().codebook.rows(); },
          "int: K, the code book's size and the length of a signature.")
      .def_property_readonly(
          "descriptor_dim", [](const ModelHandle& h) { return h.model().whitening.input_dim(); },
          "int: the length of an IRON descriptor (48 with the paper's parameters).")
      .def_property_readonly(
          "whitened_dim", [](const ModelHandle& h) { return h.model().whitening.output_dim(); },
          "int: the length of a whitened descriptor (docs/method.md §4).")
      .def_property_readonly(
          "background", [](const ModelHandle& h) { return h.model().background; },
          "bool: trained with a background, things of no class it refuses as unknown (docs/method.md §10).")
      .def_property_readonly(
          "threshold", [](const ModelHandle& h) { return h.model().threshold; },
          "float: the rejection threshold, the chi-squared(K-1) quantile at ``outlier.p`` (docs/method.md §8).")
      .def_property_readonly(
          "signatures", [](const py::object& self) { return model_matrix(self, self.cast<const ModelHandle&>().model().signatures); },
          "numpy.ndarray: (num_signatures, K) float32, the training signatures (a read-only view).")
      .def_property_readonly(
          "labels",
          [](const py::object& self) {
            const std::vector<int>& l = self.cast<const ModelHandle&>().model().labels;
            return read_only(py::array_t<std::int32_t>({static_cast<py::ssize_t>(l.size())},
                                                       {py::ssize_t{sizeof(int)}}, l.data(), self));
          },
          "numpy.ndarray: (num_signatures,) int32, the class index of each training signature (a read-only view).")
      .def_property_readonly(
          "codebook", [](const py::object& self) { return model_matrix(self, self.cast<const ModelHandle&>().model().codebook); },
          "numpy.ndarray: (K, whitened_dim) float32, the code words (a read-only view; docs/method.md §5).")
      .def_property_readonly(
          "train_report",
          [](const ModelHandle& h) -> py::object {
            if (!h.report()) return py::none();
            return report_dict(*h.report(), h.model().class_names);
          },
          R"doc(dict or None: what training reported (None for a loaded model): ``clouds``, ``skipped_clouds``
and ``skipped_names`` (clouds that gave no descriptor), ``clouds_per_class``, ``descriptors``,
``whitened_dim``, ``kmeans_iterations``, ``kmeans_converged``, ``background_clouds`` and
``skipped_background`` (the background's clouds used and without a descriptor), ``seconds`` per
stage.)doc")
      .def(
          "classify",
          [](ModelHandle& h, const PointsArg& points, bool reject, const std::optional<std::vector<double>>& up) {
            return classify_one(h, points_view(points), reject, up);
          },
          py::arg("points"), py::arg("reject") = true, py::arg("up") = py::none(),
          R"doc(Classifies one cloud: NDT map, IRON descriptors, signature, weighted kNN, outlier test.

Releases the GIL: Python threads classify in parallel.

Parameters
----------
points : numpy.ndarray
    (N, 3) or organized (H, W, 3) float32 or float64 array [m], in the frame of the training
    scans. Points with a NaN or infinite coordinate are skipped, as the file readers skip them.
    A C-contiguous float32 array without NaNs is read in place (no copy); other arrays are
    copied, point by point.
reject : bool, optional
    Outlier rejection on (default): a cloud far from its nearest class is labelled None.
up : sequence of 3 float, optional
    Up (gravity's opposite) in the cloud's frame for the upright shape features: the floor's
    normal, an IMU, the camera's pose (docs/method.md §10). Default: the camera's -y.

Returns
-------
Classification

Raises
------
ValueError
    ``points`` is not an (N, 3) or (H, W, 3) float32/float64 array.
InputError
    The cloud gives no IRON descriptor (too few points, an empty or all-NaN array; a
    ``ValueError``).
)doc")
      .def("classify_many", &classify_many, py::arg("clouds"), py::arg("reject") = true, py::arg("threads") = 0,
           R"doc(Classifies many clouds in parallel (TBB), one classifier per thread.

The results are those of :meth:`classify` on each cloud, whatever the thread count. Releases
the GIL.

Parameters
----------
clouds : iterable of numpy.ndarray
    Each as the ``points`` of :meth:`classify`.
reject : bool, optional
    Outlier rejection on (default).
threads : int, optional
    Threads to use; 0 (default) = all cores.

Returns
-------
list of Classification
    One per cloud, in order.

Raises
------
ValueError
    A cloud is not an (N, 3) or (H, W, 3) float32/float64 array (the message names it).
InputError
    A cloud gives no IRON descriptor: the first such cloud, named ``clouds[i]`` in the message.
)doc")
      .def(
          "classify_signature",
          [](ModelHandle& h, const py::array_t<float, py::array::c_style | py::array::forcecast>& signature,
             bool reject, const std::optional<py::array_t<float, py::array::c_style | py::array::forcecast>>& shape) {
            if (signature.ndim() != 1 || signature.shape(0) != h.model().codebook.rows())
              throw py::value_error("signature must be a (" + std::to_string(h.model().codebook.rows()) +
                                    ",) float32 array");
            const int shape_size = ShapeFeatures::size(h.model().config.shape);
            if (shape && (shape->ndim() != 1 || shape->shape(0) != shape_size))
              throw py::value_error("shape must be a (" + std::to_string(shape_size) + ",) float32 array");
            const Eigen::Map<const VectorXf> s(signature.data(), signature.shape(0));
            const VectorXf f = shape ? VectorXf(Eigen::Map<const VectorXf>(shape->data(), shape->shape(0))) : VectorXf();
            py::gil_scoped_release release;
            return h.named(h.worker().classifier.classify_signature(s, reject, f));
          },
          py::arg("signature"), py::arg("reject") = true, py::arg("shape") = py::none(),
          R"doc(Classifies a signature (from :meth:`signature` or :meth:`encode`): the classifier and the
outlier test alone (docs/method.md §7-8, or §10 for the default method).

Parameters
----------
signature : numpy.ndarray
    (K,) array, K = ``words``; converted to float32.
reject : bool, optional
    Outlier rejection on (default).
shape : numpy.ndarray, optional
    (S,) shape features (``Classification.shape`` of a classified cloud); needed by a model
    with shape features (the default method, docs/method.md §10), ignored otherwise.

Returns
-------
Classification
    ``cells`` and ``descriptors`` are 0 (no cloud was seen).
)doc")
      .def("_time_classify", &time_classify, py::arg("points"), py::arg("repeat") = 1000, py::arg("reject") = true,
           R"doc(Benchmark helper: times ``repeat`` C++ classifications of ``points`` in a C++ loop.

Returns
-------
numpy.ndarray
    (repeat,) float64, seconds of each call.
)doc")
      .def("__repr__", [](const ModelHandle& h) {
        std::string names;
        for (const std::string& n : h.model().class_names) names += (names.empty() ? "" : ", ") + n;
        return "<ironbag.Model: " + std::to_string(h.model().class_names.size()) + " classes (" + names + "), " +
               std::to_string(h.model().signatures.rows()) + " signatures, " +
               std::to_string(h.model().codebook.rows()) + " words>";
      });
}

}  // namespace ironbag::python
