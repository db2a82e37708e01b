#include "arrays.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "ironbag/core/simd.hpp"

namespace ironbag::python {

namespace {

static_assert(sizeof(Point) == 3 * sizeof(float), "a Cloud must be N x 3 packed floats");

[[noreturn]] void refuse(const std::string& what, const py::array& a) {
  throw py::value_error(what + " must be an (N, 3) or (H, W, 3) float32/float64 array, got " + describe(a));
}

bool finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

// Any layout, any of the two float types: point by point into `out` (sized v.size()), skipping
// the non-finite ones unless `keep_all`.
template <typename Real>
void copy_strided(const PointsView& v, Cloud& out, bool keep_all) {
  std::size_t n = 0;
  for (py::ssize_t i = 0; i < v.rows; ++i) {
    const char* row = v.data + i * v.row_stride;
    for (py::ssize_t j = 0; j < v.cols; ++j) {
      const char* p = row + j * v.col_stride;
      Real xyz[3];
      for (int c = 0; c < 3; ++c) std::memcpy(&xyz[c], p + c * v.coord_stride, sizeof(Real));
      const Point q(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2]));
      out[n] = q;
      n += keep_all || finite(q) ? 1 : 0;
    }
  }
  out.resize(n);
}

void copy_strided(const PointsView& v, Cloud& out, bool keep_all) {
  if (v.f64) copy_strided<double>(v, out, keep_all);
  else copy_strided<float>(v, out, keep_all);
}

// Packed float32 points (the common case: a C-contiguous (N, 3) or (H, W, 3) array): one copy
// that also finds whether every coordinate is finite (a loop GCC vectorises: a copy and an OR),
// so the data is read once; the point by point path only when some are not.
IRONBAG_HOT_LOOP
bool copy_if_finite(const float* __restrict src, float* __restrict dst, std::size_t count) {
  std::uint32_t bad = 0;
  for (std::size_t k = 0; k < count; ++k) {
    std::uint32_t bits;
    std::memcpy(&bits, src + k, sizeof bits);
    bad |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
    dst[k] = src[k];
  }
  return bad == 0;
}

bool packed_float32(const PointsView& v) {
  constexpr py::ssize_t point = 3 * sizeof(float);
  return !v.f64 && v.coord_stride == sizeof(float) && (v.cols <= 1 || v.col_stride == point) &&
         (v.rows <= 1 || v.row_stride == v.cols * point) &&
         reinterpret_cast<std::uintptr_t>(v.data) % alignof(Point) == 0;
}

// Whether every coordinate is finite: a read-only pass GCC vectorises (an AND, a compare, an OR
// per float; AVX2 or AVX-512 where the CPU has them, ironbag/core/simd.hpp), which also brings
// the points into the cache for the NDT map that reads them next.
IRONBAG_HOT_LOOP
bool all_finite(const float* xyz, std::size_t count) {
  std::uint32_t bad = 0;
  for (std::size_t k = 0; k < count; ++k) {
    std::uint32_t bits;
    std::memcpy(&bits, xyz + k, sizeof bits);
    bad |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  return bad == 0;
}

}  // namespace

std::string describe(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",) " : ") ") + py::str(a.dtype()).cast<std::string>();
}

PointsView points_view(const py::handle& points, const std::string& what) {
  py::array a = py::array::ensure(points);
  if (!a) throw py::value_error(what + " must be an (N, 3) or (H, W, 3) float32/float64 array, got " +
                                py::str(py::type::of(points)).cast<std::string>());
  const bool f32 = a.dtype().is(py::dtype::of<float>()), f64 = a.dtype().is(py::dtype::of<double>());
  if ((a.ndim() != 2 && a.ndim() != 3) || a.shape(a.ndim() - 1) != 3 || !(f32 || f64)) refuse(what, a);
  PointsView v;
  v.data = static_cast<const char*>(a.data());
  v.f64 = f64;
  v.rows = a.shape(0);
  v.row_stride = a.strides(0);
  if (a.ndim() == 3) {
    v.cols = a.shape(1);
    v.col_stride = a.strides(1);
  } else {
    v.cols = 1;
    v.col_stride = 3 * static_cast<py::ssize_t>(a.itemsize());  // never stepped over (one column)
  }
  v.coord_stride = a.strides(a.ndim() - 1);
  v.array = std::move(a);
  return v;
}

void to_cloud(const PointsView& v, Cloud& out) {
  const std::size_t n = v.size();
  out.resize(n);
  if (n == 0) return;
  if (packed_float32(v) && copy_if_finite(reinterpret_cast<const float*>(v.data), out.data()->data(), 3 * n)) return;
  copy_strided(v, out, false);
}

void to_frame(const PointsView& v, Cloud& out) {
  out.resize(v.size());
  copy_strided(v, out, true);
}

std::span<const Point> point_span(const PointsView& v, Cloud& scratch) {
  const auto* xyz = reinterpret_cast<const float*>(v.data);
  if (v.size() > 0 && packed_float32(v) && all_finite(xyz, 3 * v.size()))
    // The floats of a packed array are laid out as Points are (static_assert above): the
    // library reads them as it reads a Cloud's.
    return {reinterpret_cast<const Point*>(xyz), v.size()};
  to_cloud(v, scratch);
  return scratch;
}

Cloud to_cloud(const PointsView& view) {
  Cloud cloud;
  to_cloud(view, cloud);
  return cloud;
}

py::array_t<float> cloud_array(Cloud&& cloud) {
  auto* held = new Cloud(std::move(cloud));
  const auto n = static_cast<py::ssize_t>(held->size());
  return py::array_t<float>({n, py::ssize_t{3}}, {py::ssize_t{sizeof(Point)}, py::ssize_t{sizeof(float)}},
                            held->empty() ? nullptr : held->data()->data(), owner_capsule(held));
}

py::array_t<float> vector_array(VectorXf&& v) {
  auto* held = new VectorXf(std::move(v));
  return py::array_t<float>({static_cast<py::ssize_t>(held->size())}, {py::ssize_t{sizeof(float)}}, held->data(),
                            owner_capsule(held));
}

py::array_t<float> matrix_array(RowMatrixf&& m) {
  auto* held = new RowMatrixf(std::move(m));
  const auto cols = static_cast<py::ssize_t>(held->cols());
  return py::array_t<float>({static_cast<py::ssize_t>(held->rows()), cols},
                            {cols * py::ssize_t{sizeof(float)}, py::ssize_t{sizeof(float)}}, held->data(),
                            owner_capsule(held));
}

py::array read_only(py::array a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::string type_name(const py::handle& object) {
  return py::str(py::type::of(object).attr("__name__")).cast<std::string>();
}

std::optional<Eigen::Vector3d> up_argument(const std::optional<std::vector<double>>& up, const std::string& what) {
  if (!up) return std::nullopt;
  if (up->size() != 3)
    throw py::value_error(what + " must be a sequence of 3 numbers (x, y, z), got " + std::to_string(up->size()));
  return Eigen::Vector3d((*up)[0], (*up)[1], (*up)[2]);
}

void check_direction(const Eigen::Vector3d& v, const std::string& what) {
  if (!(v.allFinite() && v.norm() > 0.0)) throw py::value_error(what + " must be a finite non-zero vector");
}

}  // namespace ironbag::python
