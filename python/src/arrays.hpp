#pragma once
// numpy arrays <-> the library's types at the module's boundary.
// Points come in as (N, 3) or organized (H, W, 3) float32/float64 arrays of any strides: the
// shape and dtype are checked with the GIL held (PointsView); the library then reads the array
// itself when its layout allows, or a Cloud the points are copied into, GIL released or not
// (point_span, to_cloud). Results go out without a copy: the array views memory that a capsule
// (or the Python object that owns it) keeps alive.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ironbag/core/types.hpp"

namespace ironbag::python {

namespace py = pybind11;

/// A cloud argument as given (an array, or anything numpy turns into one), checked by points_view
/// rather than by pybind11, so that a wrong one gets the message of points_view; it reads
/// "numpy.ndarray" in signatures.
struct PointsArg {
  py::object object;
};

/// Where a point array's coordinates are: point (i, j) of an outer grid of rows x cols points
/// (cols = 1 for an (N, 3) array) has its x at data + i * row_stride + j * col_stride and y, z
/// coord_stride bytes further. Holds a reference to the array, so the view stays valid after the
/// GIL is released (as long as nobody resizes the array, which numpy forbids while it is shared).
struct PointsView {
  py::array array;
  const char* data = nullptr;
  py::ssize_t rows = 0, cols = 1;
  py::ssize_t row_stride = 0, col_stride = 0, coord_stride = 0;
  bool f64 = false;
  std::size_t size() const { return static_cast<std::size_t>(rows * cols); }
};

/// Checks that `points` is an (N, 3) or (H, W, 3) float32/float64 array (anything numpy turns
/// into one is accepted, so nested lists of floats too). Throws ValueError naming the expected
/// and the actual shape and dtype; `what` names the argument ("points", "clouds[3]").
PointsView points_view(const py::handle& points, const std::string& what = "points");
inline PointsView points_view(const PointsArg& points) { return points_view(points.object); }

/// "(5, 2) int64": an array's shape and dtype, for error messages.
std::string describe(const py::array& a);

/// The name of an object's type ("int", "str"), for error messages.
std::string type_name(const py::handle& object);

/// The finite points of `view` as floats (a point with a NaN or infinite coordinate, after the
/// conversion to float, is skipped, as the file readers skip it), into `out` (its storage reused).
/// Needs no GIL.
void to_cloud(const PointsView& view, Cloud& out);
Cloud to_cloud(const PointsView& view);

/// The finite points of `view` for the library, without a copy when the layout allows: the
/// array's own memory when it is packed float32 (a C-contiguous (N, 3) or (H, W, 3) float32
/// array) with every coordinate finite, else to_cloud(view, scratch). Needs no GIL; valid while
/// the view's array and `scratch` are.
std::span<const Point> point_span(const PointsView& view, Cloud& scratch);

/// Every point of `view` in order as floats, NaN kept (a frame: the per-point results are indexed
/// like the input, and an organized frame keeps its layout), into `out` (its storage reused).
/// Needs no GIL.
void to_frame(const PointsView& view, Cloud& out);

/// A capsule that deletes `held` when the last array over its memory goes.
template <typename T>
py::capsule owner_capsule(T* held) {
  return py::capsule(held, [](void* p) { delete static_cast<T*>(p); });
}

/// A Cloud as an (N, 3) float32 array, without a copy.
py::array_t<float> cloud_array(Cloud&& cloud);
/// A float vector as a (K,) float32 array, without a copy.
py::array_t<float> vector_array(VectorXf&& v);
/// A row-major float matrix as a (rows, cols) float32 array, without a copy.
py::array_t<float> matrix_array(RowMatrixf&& m);

/// Marks an array read-only (views of a shared Model or of a result object).
py::array read_only(py::array a);

/// An `up` argument (a sequence of 3 numbers, or None) as a vector; ValueError for another length,
/// naming the argument `what`.
std::optional<Eigen::Vector3d> up_argument(const std::optional<std::vector<double>>& up,
                                           const std::string& what = "up");

/// ValueError "<what> must be a finite non-zero vector" unless `v` is one.
void check_direction(const Eigen::Vector3d& v, const std::string& what);

}  // namespace ironbag::python

namespace pybind11::detail {
template <>
struct type_caster<ironbag::python::PointsArg> {
  PYBIND11_TYPE_CASTER(ironbag::python::PointsArg, const_name("numpy.ndarray"));
  bool load(handle source, bool) {
    value.object = reinterpret_borrow<object>(source);
    return true;
  }
};
}  // namespace pybind11::detail
