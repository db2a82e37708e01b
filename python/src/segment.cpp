// ironbag.ScenePipeline, ironbag.segment, ironbag.Scene and ironbag.SceneObject: whole depth
// frames split into objects and each object classified (ironbag/segment/scene.hpp, paper VI-E,
// docs/method.md §9), as `ironbag scene` does.
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "classification.hpp"
#include "config.hpp"
#include "ironbag/segment/scene.hpp"
#include "ironbag/segment/scene_config.hpp"
#include "model_handle.hpp"

namespace ironbag::python {

namespace {

using SceneConfigArg = std::optional<py::dict>;

SceneConfig scene_config_from_py(const SceneConfigArg& config) {
  return config ? scene_config_from_json(dict_to_json(*config), "config") : SceneConfig{};
}

py::dict scene_config_to_py(const SceneConfig& config) { return json_to_dict(scene_config_to_json(config)); }

py::array_t<double> vec3(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (py::ssize_t k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

// One object of a frame, a copy owned by Python.
struct ObjectResult {
  int id = 0;
  NamedClassification classification;
  bool described = false;
  Eigen::Vector3d centroid, box_min, box_max;
  std::optional<std::array<double, 2>> height_above_floor_m;
  int cells = 0;
  std::vector<std::uint32_t> points;
};
using ObjectPtr = std::shared_ptr<ObjectResult>;

// A frame's result, a copy owned by Python: valid after the pipeline's next frame.
struct SceneCopy {
  std::vector<ObjectPtr> objects;
  std::optional<Plane> floor;
  std::vector<Plane> walls;
  std::size_t input_points = 0, finite_points = 0, floor_points = 0, wall_points = 0, cells = 0;
  std::vector<int> point_cluster, point_label;
  std::array<double, static_cast<int>(SceneStage::Count)> seconds{};
  std::vector<py::ssize_t> shape;  // the input's, without the last axis
};

// Copies the pipeline's result (no GIL needed: no Python object is made).
SceneCopy copy_result(const SceneResult& r, const ModelHandle& h, std::vector<py::ssize_t> shape) {
  SceneCopy s;
  s.objects.reserve(r.objects.size());
  for (const SceneObject& o : r.objects) {
    auto obj = std::make_shared<ObjectResult>();
    obj->id = o.id;
    obj->classification = h.named(o.classification);
    obj->described = o.described;
    obj->centroid = o.centroid;
    obj->box_min = o.box_min;
    obj->box_max = o.box_max;
    obj->height_above_floor_m = o.height_above_floor_m;
    obj->cells = o.cells;
    obj->points = o.points;
    s.objects.push_back(std::move(obj));
  }
  s.floor = r.floor;
  s.walls = r.walls;
  s.input_points = r.input_points;
  s.finite_points = r.finite_points;
  s.floor_points = r.floor_points;
  s.wall_points = r.wall_points;
  s.cells = r.cells;
  s.point_cluster = r.point_cluster;
  s.point_label = r.point_label;
  s.seconds = r.seconds;
  s.shape = std::move(shape);
  return s;
}

std::vector<py::ssize_t> frame_shape(const PointsView& v) {
  if (v.array.ndim() == 3) return {v.rows, v.cols};
  return {v.rows};
}

py::dict plane_dict(const Plane& p) {
  py::dict d;
  d["normal"] = vec3(p.normal);
  d["offset"] = p.offset;
  return d;
}

// A read-only int32 view of a vector of `self`, shaped like the input frame.
py::array per_point(const py::object& self, const std::vector<int>& values, const std::vector<py::ssize_t>& shape) {
  std::vector<py::ssize_t> strides(shape.size(), py::ssize_t{sizeof(int)});
  if (shape.size() == 2) strides[0] = shape[1] * py::ssize_t{sizeof(int)};
  static_assert(sizeof(int) == sizeof(std::int32_t));
  return read_only(py::array_t<std::int32_t>(shape, strides, reinterpret_cast<const std::int32_t*>(values.data()), self));
}

// The pipeline for Python: keeps the Model alive (`model` is declared first, so it goes last) and
// the frame buffer; one frame at a time (the pipeline is not thread-safe: a mutex, taken with the
// GIL released).
class PyScenePipeline {
 public:
  PyScenePipeline(ModelPtr model, SceneConfig config)
      : model_(std::move(model)), pipeline_(model_->model(), std::move(config)) {}

  SceneCopy process(const PointsArg& points) {
    const PointsView view = points_view(points);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    to_frame(view, frame_);
    return copy_result(pipeline_.process(frame_), *model_, frame_shape(view));
  }
  const SceneConfig& config() const { return pipeline_.config(); }
  const ModelPtr& model() const { return model_; }

 private:
  ModelPtr model_;
  ScenePipeline pipeline_;
  Cloud frame_;
  std::mutex mutex_;
};

SceneConfig with_overrides(SceneConfig config, const std::optional<std::vector<double>>& up, bool reject,
                           bool remove_floor) {
  if (up) config.up = up_argument(up);
  if (!reject) config.reject = false;
  if (!remove_floor) config.remove_floor = false;
  return config;
}

py::dict object_dict(const ObjectResult& o) {
  const Classification& c = o.classification.c;
  py::dict d;
  d["id"] = o.id;
  d["label"] = c.label < 0 ? py::str("unknown") : py::str(o.classification.name(c.label));
  d["nearest_class"] = o.described ? py::str(o.classification.name(c.nearest_class)) : py::str("unknown");
  d["described"] = o.described;
  d["weights"] = o.classification.weights();
  d["d2"] = c.d2;
  d["threshold"] = c.threshold;
  d["rejected"] = c.rejected;
  d["centroid"] = py::make_tuple(o.centroid.x(), o.centroid.y(), o.centroid.z());
  d["box_min"] = py::make_tuple(o.box_min.x(), o.box_min.y(), o.box_min.z());
  d["box_max"] = py::make_tuple(o.box_max.x(), o.box_max.y(), o.box_max.z());
  d["cells"] = o.cells;
  d["descriptors"] = c.descriptors;
  d["points"] = o.points.size();
  d["height_above_floor_m"] = o.height_above_floor_m
                                  ? py::object(py::make_tuple((*o.height_above_floor_m)[0], (*o.height_above_floor_m)[1]))
                                  : py::object(py::none());
  return d;
}

void define_scene_object(py::module_& m) {
  py::class_<ObjectResult, ObjectPtr> cls(m, "SceneObject", R"doc(One object of a frame (from :attr:`Scene.objects`): a DBSCAN cluster of the frame's NDT
cells, classified from its own cells (docs/method.md §9). The fields of an object of
``ironbag scene --json``; immutable, a copy owned by Python.)doc");
  in_package(cls)
      .def_property_readonly("id", [](const ObjectResult& o) { return o.id; },
                             "int: 0, 1, ... in order of the cluster's first cell; the value of "
                             ":attr:`Scene.point_cluster` at its points.")
      .def_property_readonly("label", [](const ObjectResult& o) { return o.classification.name(o.classification.c.label); },
                             "str or None: the class, or None when unknown (rejected, or no descriptor).")
      .def_property_readonly("label_index", [](const ObjectResult& o) { return o.classification.c.label; },
                             "int: index of ``label`` in ``Model.class_names``, -1 when unknown; the value of "
                             ":attr:`Scene.point_label` at its points.")
      .def_property_readonly(
          "nearest_class",
          [](const ObjectResult& o) {
            return o.described ? o.classification.name(o.classification.c.nearest_class) : py::object(py::none());
          },
          "str or None: the kNN winner, before rejection (None when the object gave no descriptor).")
      .def_property_readonly("weights", [](const ObjectResult& o) { return o.classification.weights(); },
                             "dict: the kNN weight or linear-classifier probability of every class (name -> float; empty without a descriptor).")
      .def_property_readonly("d2", [](const ObjectResult& o) { return o.classification.c.d2; },
                             "float: squared Mahalanobis distance of its signature to ``nearest_class`` "
                             "(docs/method.md §8).")
      .def_property_readonly("threshold", [](const ObjectResult& o) { return o.classification.c.threshold; },
                             "float: the model's rejection threshold.")
      .def_property_readonly("rejected", [](const ObjectResult& o) { return o.classification.c.rejected; },
                             "bool: ``d2 > threshold`` with rejection on (then ``label`` is None).")
      .def_property_readonly("described", [](const ObjectResult& o) { return o.described; },
                             "bool: its cells gave at least one IRON descriptor.")
      .def_property_readonly("descriptors", [](const ObjectResult& o) { return o.classification.c.descriptors; },
                             "int: IRON descriptors its signature was made of.")
      .def_property_readonly("classification", [](const ObjectResult& o) { return o.classification; },
                             ":class:`Classification`: its classification (a copy), with the signature.")
      .def_property_readonly("centroid", [](const ObjectResult& o) { return vec3(o.centroid); },
                             "numpy.ndarray: (3,) float64, the mean of its points, camera frame [m].")
      .def_property_readonly("box_min", [](const ObjectResult& o) { return vec3(o.box_min); },
                             "numpy.ndarray: (3,) float64, the low corner of its points' axis-aligned box [m].")
      .def_property_readonly("box_max", [](const ObjectResult& o) { return vec3(o.box_max); },
                             "numpy.ndarray: (3,) float64, the high corner of its points' axis-aligned box [m].")
      .def_property_readonly(
          "height_above_floor",
          [](const ObjectResult& o) -> py::object {
            if (!o.height_above_floor_m) return py::none();
            return py::make_tuple((*o.height_above_floor_m)[0], (*o.height_above_floor_m)[1]);
          },
          "tuple of 2 float or None: with a floor, the lowest and highest distance of its points above "
          "it [m].")
      .def_property_readonly("cells", [](const ObjectResult& o) { return o.cells; }, "int: its NDT cells.")
      .def_property_readonly(
          "points",
          [](const py::object& self) {
            const std::vector<std::uint32_t>& p = self.cast<const ObjectResult&>().points;
            return read_only(py::array_t<std::uint32_t>({static_cast<py::ssize_t>(p.size())},
                                                        {py::ssize_t{sizeof(std::uint32_t)}}, p.data(), self));
          },
          "numpy.ndarray: (P,) uint32, indices of its points into the input's points in flattened "
          "order (``points.reshape(-1, 3)[obj.points]``), increasing; a read-only view.")
      .def("to_dict", &object_dict, R"doc(The fields of an object of ``ironbag scene --json``.

Returns
-------
dict
    ``id``, ``label`` (``"unknown"`` when unknown, as the command prints it), ``nearest_class``,
    ``described``, ``weights``, ``d2``, ``threshold``, ``rejected``, ``centroid``, ``box_min``,
    ``box_max`` (3-tuples), ``cells``, ``descriptors``, ``points`` (the count) and
    ``height_above_floor_m`` (a 2-tuple or None).
)doc")
      .def("__repr__", [](const ObjectResult& o) {
        const Classification& c = o.classification.c;
        return "<ironbag.SceneObject " + std::to_string(o.id) + ": " +
               (c.label < 0 ? std::string("unknown") : (*o.classification.names)[static_cast<std::size_t>(c.label)]) +
               ", " + std::to_string(o.cells) + " cells, " + std::to_string(o.points.size()) + " points>";
      });
}

void define_scene(py::module_& m) {
  py::class_<SceneCopy> cls(m, "Scene", R"doc(The result of :meth:`ScenePipeline.process` or :func:`segment`: a frame split into objects
(docs/method.md §9), the fields of ``ironbag scene --json`` plus the per-point results.
Immutable, and a copy owned by Python: it stays valid after the pipeline's next frame.)doc");
  in_package(cls)
      .def_property_readonly("objects", [](const SceneCopy& s) { return s.objects; },
                             "list of SceneObject: the frame's objects, by id.")
      .def_property_readonly(
          "point_cluster", [](const py::object& self) {
            const SceneCopy& s = self.cast<const SceneCopy&>();
            return per_point(self, s.point_cluster, s.shape);
          },
          "numpy.ndarray: int32, shaped like the input without its last axis ((N,) or (H, W)): the id "
          "of the object of each point, -1 for a floor, wall, noise or non-finite point (read-only).")
      .def_property_readonly(
          "point_label", [](const py::object& self) {
            const SceneCopy& s = self.cast<const SceneCopy&>();
            return per_point(self, s.point_label, s.shape);
          },
          "numpy.ndarray: int32, shaped as ``point_cluster``: the class index of each point's object, "
          "-1 on an object of no known class, -2 for a point on no object (read-only).")
      .def_property_readonly(
          "floor", [](const SceneCopy& s) { return s.floor ? py::object(plane_dict(*s.floor)) : py::object(py::none()); },
          "dict or None: the floor plane when found, ``normal`` ((3,) float64, unit) and ``offset`` [m], "
          "camera frame: ``normal @ p + offset`` is a point's height above it.")
      .def_property_readonly(
          "walls",
          [](const SceneCopy& s) {
            py::list l;
            for (const Plane& p : s.walls) l.append(plane_dict(p));
            return l;
          },
          "list of dict: the walls removed, as ``floor``.")
      .def_property_readonly(
          "seconds",
          [](const SceneCopy& s) {
            py::dict d;
            for (int k = 0; k < static_cast<int>(SceneStage::Count); ++k)
              d[to_string(static_cast<SceneStage>(k))] = s.seconds[static_cast<std::size_t>(k)];
            return d;
          },
          "dict: wall time of each stage [s], named as ``ironbag scene --json`` prints them (prepare, "
          "floor, ndt_map, dbscan, descriptors, classify, objects).")
      .def_property_readonly(
          "total_seconds",
          [](const SceneCopy& s) {
            double t = 0.0;
            for (double x : s.seconds) t += x;
            return t;
          },
          "float: the sum of ``seconds``.")
      .def_property_readonly("input_points", [](const SceneCopy& s) { return s.input_points; },
                             "int: points of the input, non-finite ones included.")
      .def_property_readonly("finite_points", [](const SceneCopy& s) { return s.finite_points; },
                             "int: points of the input with finite coordinates (within ``max_range_m``).")
      .def_property_readonly("floor_points", [](const SceneCopy& s) { return s.floor_points; },
                             "int: points removed as the floor.")
      .def_property_readonly("wall_points", [](const SceneCopy& s) { return s.wall_points; },
                             "int: points removed as walls.")
      .def_property_readonly("cells", [](const SceneCopy& s) { return s.cells; },
                             "int: NDT cells of the frame after the floor and walls are removed.")
      .def("__len__", [](const SceneCopy& s) { return s.objects.size(); }, "The number of objects.")
      .def("__repr__", [](const SceneCopy& s) {
        return "<ironbag.Scene: " + std::to_string(s.objects.size()) + " objects, floor " +
               (s.floor ? "found" : "not found") + ", " + std::to_string(s.input_points) + " points>";
      });
}

}  // namespace

void define_segment(py::module_& m) {
  define_scene_object(m);
  define_scene(m);
  m.def(
      "default_scene_config", [] { return scene_config_to_py(SceneConfig{}); },
      R"doc(The default settings of the frame pipeline, as a dict.

Returns
-------
dict
    Every field of the ``ironbag scene --config`` JSON: ``remove_floor``, ``floor``,
    ``level_max_angle_deg``, ``noise_model``, ``noise``, ``walls``, ``up``, ``dbscan``,
    ``cluster_min_points_per_cell``, ``stacking``, ``fragments``, ``min_object_cells``,
    ``min_object_height_m``, ``max_range_m``, ``reject``, ``acceptance`` (0.7; ``None``: the
    model's own) and ``seed``. Any subset of it can be
    passed as ``config`` to :class:`ScenePipeline` and :func:`segment`.
)doc");

  py::class_<PyScenePipeline> cls(m, "ScenePipeline", R"doc(The frame pipeline (docs/method.md §9): remove the floor (and walls), build the frame's NDT map,
split its cells into objects with DBSCAN and classify every object, as ``ironbag scene`` does.

Reused from frame to frame (a video), it keeps its buffers. One frame at a time: calls from
several threads on one pipeline wait for each other; give each thread its own pipeline (they
may share the model). The pipeline keeps the model alive.)doc");
  in_package(cls)
      .def(py::init([](ModelPtr model, const SceneConfigArg& config) {
             return std::make_unique<PyScenePipeline>(std::move(model), scene_config_from_py(config));
           }),
           py::arg("model").none(false), py::arg("config") = py::none(),
           R"doc(Parameters
----------
model : Model
    The trained model the objects are classified with.
config : dict, optional
    Any subset of :func:`default_scene_config` (the ``ironbag scene --config`` JSON); missing
    fields keep their defaults.

Raises
------
ConfigError
    An unknown key, a wrong type or a value out of range (named in the message).
)doc")
      .def("process", &PyScenePipeline::process, py::arg("points"),
           R"doc(Processes one frame. Releases the GIL.

Parameters
----------
points : numpy.ndarray
    (N, 3) or organized (H, W, 3) float32 or float64 array [m], camera frame (x right, y down,
    z forward). Every point is kept in its place, NaN and infinite ones too (they belong to no
    object), so that the per-point results are indexed like the input.

Returns
-------
Scene
    A copy, valid after the next call.

Raises
------
ValueError
    ``points`` is not an (N, 3) or (H, W, 3) float32/float64 array.
)doc")
      .def_property_readonly("config", [](const PyScenePipeline& p) { return scene_config_to_py(p.config()); },
                             "dict: the pipeline's settings, every field (a copy).")
      .def_property_readonly("model", &PyScenePipeline::model, "Model: the model it classifies with.");

  m.def(
      "segment",
      [](const PointsArg& points, ModelPtr model, const SceneConfigArg& config,
         const std::optional<std::vector<double>>& up, bool reject, bool remove_floor) {
        PyScenePipeline pipeline(std::move(model),
                                 with_overrides(scene_config_from_py(config), up, reject, remove_floor));
        return pipeline.process(points);
      },
      py::arg("points"), py::arg("model").none(false), py::arg("config") = py::none(), py::arg("up") = py::none(),
      py::arg("reject") = true, py::arg("remove_floor") = true,
      R"doc(Splits one frame into objects and classifies each: a :class:`ScenePipeline` for one frame
(for a video, keep a pipeline instead).

Parameters
----------
points : numpy.ndarray
    As for :meth:`ScenePipeline.process`.
model : Model
config : dict, optional
    Any subset of :func:`default_scene_config`.
up : sequence of 3 float, optional
    "Up" in the camera frame (e.g. ``(0, -1, 0)``, y down): the floor's normal stays near it
    (sets the config's ``up``, as ``ironbag scene --up``).
reject : bool, optional
    False turns outlier rejection off (as ``--no-reject``); True (default) keeps the config's
    ``reject`` (on by default).
remove_floor : bool, optional
    False keeps the floor (as ``--no-floor``); True (default) keeps the config's
    ``remove_floor`` (on by default).

Returns
-------
Scene

Raises
------
ValueError
    ``points`` is not an (N, 3) or (H, W, 3) float32/float64 array, or ``up`` has not 3 numbers.
ConfigError
    A bad ``config`` field (named in the message).
)doc");
}

}  // namespace ironbag::python
