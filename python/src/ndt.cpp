// ironbag.NdtMap, ironbag.ndt_map (ironbag/ndt, docs/method.md §1).
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "config.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag::python {

namespace {

// A view of one field of every cell, read-only, kept alive by the NdtMap object `self`: the cells
// are an array of structs, so the view steps sizeof(NdtCell) from one cell to the next.
template <typename T>
py::array cell_field(const py::object& self, const T* first, std::vector<py::ssize_t> inner_shape,
                     std::vector<py::ssize_t> inner_strides) {
  const NdtMap& map = self.cast<const NdtMap&>();
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(map.cells.size())};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(sizeof(NdtCell))};
  shape.insert(shape.end(), inner_shape.begin(), inner_shape.end());
  strides.insert(strides.end(), inner_strides.begin(), inner_strides.end());
  if (map.cells.empty()) return py::array_t<T>(shape);
  return read_only(py::array_t<T>(shape, strides, first, self));
}

}  // namespace

void define_ndt(py::module_& m) {
  constexpr py::ssize_t d = sizeof(double), i = sizeof(int);
  static_assert(sizeof(int) == sizeof(std::int32_t));
  py::class_<NdtMap> ndtmap_class(m, "NdtMap", R"doc(An NDT map (docs/method.md §1): the cells of a voxel grid aligned to the world
grid (cell index = floor(coordinate / cell size)) that hold enough points, each with the mean
and covariance of its points. Made by :func:`ndt_map`; :func:`iron_descriptors` takes it.

The array properties are read-only views of the map (no copy), kept valid by the map.)doc");
  in_package(ndtmap_class)
      .def_property_readonly(
          "cell_size", [](const NdtMap& map) { return map.cell_size_m; }, "float: edge of a cell [m].")
      .def_property_readonly(
          "means",
          [](const py::object& self) {
            const NdtMap& map = self.cast<const NdtMap&>();
            return cell_field<double>(self, map.cells.empty() ? nullptr : map.cells[0].mean.data(), {3}, {d});
          },
          "numpy.ndarray: (M, 3) float64, the mean of each cell's points [m].")
      .def_property_readonly(
          "covariances",
          [](const py::object& self) {
            const NdtMap& map = self.cast<const NdtMap&>();
            // Eigen stores the 3 x 3 matrix by columns: element (r, c) is r + 3 c doubles in.
            return cell_field<double>(self, map.cells.empty() ? nullptr : map.cells[0].covariance.data(), {3, 3},
                                      {d, 3 * d});
          },
          "numpy.ndarray: (M, 3, 3) float64, each cell's covariance (divided by the count, not count - 1) [m^2].")
      .def_property_readonly(
          "counts",
          [](const py::object& self) {
            const NdtMap& map = self.cast<const NdtMap&>();
            return cell_field<std::int32_t>(self, map.cells.empty() ? nullptr : &map.cells[0].points, {}, {});
          },
          "numpy.ndarray: (M,) int32, the points counted in each cell.")
      .def_property_readonly(
          "indices",
          [](const py::object& self) {
            const NdtMap& map = self.cast<const NdtMap&>();
            return cell_field<std::int32_t>(self, map.cells.empty() ? nullptr : map.cells[0].index.data(), {3}, {i});
          },
          "numpy.ndarray: (M, 3) int32, each cell's integer voxel coordinates.")
      .def("__len__", [](const NdtMap& map) { return map.cells.size(); })
      .def("__repr__", [](const NdtMap& map) {
        return "<ironbag.NdtMap: " + std::to_string(map.cells.size()) + " cells of " +
               std::to_string(map.cell_size_m) + " m>";
      });

  m.def(
      "ndt_map",
      [](const PointsArg& points, std::optional<double> cell_size, const ConfigArg& config, std::uint64_t seed) {
        Config c = config_from_py(config);
        if (cell_size) {
          c.ndt.cell_size_m = *cell_size;
          c.validate();
        }
        const PointsView view = points_view(points);
        py::gil_scoped_release release;
        Cloud scratch;
        return NdtBuilder(c.ndt).build(point_span(view, scratch), seed);
      },
      py::arg("points"), py::arg("cell_size") = py::none(), py::arg("config") = py::none(), py::arg("seed") = 0,
      R"doc(Builds the NDT map of a cloud (docs/method.md §1), as classification does.

Parameters
----------
points : numpy.ndarray
    (N, 3) or organized (H, W, 3) float32 or float64 array [m]. Points with a NaN or infinite
    coordinate are skipped.
cell_size : float, optional
    Edge of a cell [m]; default ``config["ndt"]["cell_size_m"]``, which defaults to the paper's
    0.05.
config : dict, optional
    Parameters as in :func:`train`; the ``ndt`` section is used (``min_points_per_cell``,
    ``max_points_per_cell``, ``subsample_fraction``, ``max_range_m``).
seed : int, optional
    Drives the subsampling only (when ``subsample_fraction`` < 1).

Returns
-------
NdtMap
    The cells in order of their first point: ``means`` (M, 3), ``covariances`` (M, 3, 3),
    ``counts`` (M,), ``indices`` (M, 3).

Raises
------
ValueError
    ``points`` is not an (N, 3) or (H, W, 3) float32/float64 array.
ConfigError
    A parameter is out of range (a ``ValueError``).
)doc");
}

}  // namespace ironbag::python
