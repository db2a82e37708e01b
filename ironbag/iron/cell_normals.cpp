#include "ironbag/iron/cell_normals.hpp"

#include <cmath>
#include <limits>

#include "ironbag/iron/detail/kernels.hpp"

namespace ironbag {

namespace {

// std::max by value: std::max returns a reference, and references to temporaries keep GCC from
// vectorising the loop.
[[gnu::always_inline]] inline double max_of(double a, double b) { return a < b ? b : a; }
[[gnu::always_inline]] inline double min_of(double a, double b) { return b < a ? b : a; }

// The eigenvalue filter and the normal of n cells (docs/method.md §2), in one branch-free loop
// that vectorises; detail/kernels.hpp compiles it for each instruction set. Eigen's closed form
// (SelfAdjointEigenSolver::computeDirect) takes an atan2 and a sincos per cell, one cell at a
// time, with branches; no packaged library solves many 3x3 eigenproblems at once.
//
// Eigenvalues: the covariance is scaled by its largest entry, shifted by m = trace / 3 and
// divided by p = sqrt(|C - m I|_F^2 / 6); the shifted eigenvalues t of B = (C - m I) / p are the
// roots of t^3 - 3 t - det(B) = 0, all in [-2, 2]. The smallest, t0 in [-2, -1], is found by
// Newton's method from g = -1 - sqrt((2 - det B) / 3): f(g) <= 0 and f is concave and rising
// left of t0, so the steps approach t0 from the left and never overshoot. Eight steps reach full
// precision whenever t0 is a simple root (every cell with l0 well below l1, that is every cell
// the filter keeps); near the double root t0 = -1 (l0 = l1) convergence is linear, and such
// cells fail the filter (l0 / l1 > max_planarity_ratio) by a wide margin. The other two roots
// follow from the quadratic left after dividing out t0: t = (-t0 +- sqrt(12 - 3 t0^2)) / 2.
//
// The normal is the null vector of C - l0 I: the largest cross product of two of its rows. For
// the cells the filter keeps, l0 <= 0.9 l1, so the cross product is well conditioned.
//
// Raw restrict parameters, as GCC honours restrict on parameters (also once inlined) and not on
// struct fields. ok[i] is a double (1 or 0) because GCC does not vectorise the select into a
// 64-bit integer.
[[gnu::always_inline]] inline void solve(std::size_t n, const double* __restrict xx, const double* __restrict xy,
                                         const double* __restrict xz, const double* __restrict yy,
                                         const double* __restrict yz, const double* __restrict zz,
                                         double max_planarity_ratio, double min_linearity_ratio,
                                         double* __restrict nx, double* __restrict ny, double* __restrict nz,
                                         double* __restrict ok) {
  constexpr double kHuge = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < n; ++i) {
    // Scaled by the largest entry, so no square below under- or overflows.
    const double scale = max_of(max_of(max_of(std::abs(xx[i]), std::abs(xy[i])), std::abs(xz[i])),
                                max_of(max_of(std::abs(yy[i]), std::abs(yz[i])), std::abs(zz[i])));
    const bool nonzero = (scale > 0.0) & (scale <= kHuge);
    const double inv_scale = 1.0 / (nonzero ? scale : 1.0);
    const double s00 = xx[i] * inv_scale, s01 = xy[i] * inv_scale, s02 = xz[i] * inv_scale,
                 s11 = yy[i] * inv_scale, s12 = yz[i] * inv_scale, s22 = zz[i] * inv_scale;
    const double m = (s00 + s11 + s22) / 3.0;
    const double a00 = s00 - m, a11 = s11 - m, a22 = s22 - m;
    const double p2 = (a00 * a00 + a11 * a11 + a22 * a22 + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12)) / 6.0;
    const bool spread = p2 > 0.0;  // otherwise C = m I: l0 = l1, dropped
    const double p = std::sqrt(spread ? p2 : 1.0), inv_p = 1.0 / p;
    const double b00 = a00 * inv_p, b11 = a11 * inv_p, b22 = a22 * inv_p, b01 = s01 * inv_p, b02 = s02 * inv_p,
                 b12 = s12 * inv_p;
    const double det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
    const double half_det = min_of(1.0, max_of(-1.0, 0.5 * det));
    double t = -1.0 - std::sqrt((2.0 / 3.0) * (1.0 - half_det));
    for (int step = 0; step < 8; ++step) {
      const double f = min_of(0.0, (t * t - 3.0) * t - 2.0 * half_det);
      const double slope = max_of(1e-300, 3.0 * (t * t - 1.0));
      t -= f / slope;
    }
    const double root = std::sqrt(max_of(0.0, 12.0 - 3.0 * t * t));
    const double e0 = m + p * t, e1 = m + p * ((-t - root) * 0.5), e2 = m + p * ((-t + root) * 0.5);
    const double l0 = max_of(0.0, e0), l1 = max_of(0.0, e1), l2 = max_of(0.0, e2);
    const bool positive = (l1 > 0.0) & (l2 > 0.0);
    const double planarity = l0 / (positive ? l1 : 1.0), linearity = l1 / (positive ? l2 : 1.0);
    // Rows of S - l0 I (S = C / scale: the same null vector).
    const double r00 = s00 - e0, r11 = s11 - e0, r22 = s22 - e0;
    // row0 x row1, row0 x row2, row1 x row2 of [[r00 s01 s02] [s01 r11 s12] [s02 s12 r22]].
    const double c01x = s01 * s12 - s02 * r11, c01y = s02 * s01 - r00 * s12, c01z = r00 * r11 - s01 * s01;
    const double c02x = s01 * r22 - s02 * s12, c02y = s02 * s02 - r00 * r22, c02z = r00 * s12 - s01 * s02;
    const double c12x = r11 * r22 - s12 * s12, c12y = s12 * s02 - s01 * r22, c12z = s01 * s12 - r11 * s02;
    const double n01 = c01x * c01x + c01y * c01y + c01z * c01z, n02 = c02x * c02x + c02y * c02y + c02z * c02z,
                 n12 = c12x * c12x + c12y * c12y + c12z * c12z;
    const bool first = (n01 >= n02) & (n01 >= n12), second = !(n01 >= n02) & (n02 >= n12);
    const double bx = first ? c01x : (second ? c02x : c12x), by = first ? c01y : (second ? c02y : c12y),
                 bz = first ? c01z : (second ? c02z : c12z);
    const double norm_sq = max_of(n01, max_of(n02, n12));
    const bool has_normal = norm_sq > 0.0;
    const double length = std::sqrt(has_normal ? norm_sq : 1.0);
    const double ux = bx / length, uy = by / length, uz = bz / length;
    const bool fx = std::abs(ux) <= kHuge, fy = std::abs(uy) <= kHuge, fz = std::abs(uz) <= kHuge;
    const bool finite = fx & fy & fz;
    nx[i] = ux, ny[i] = uy, nz[i] = uz;
    // & rather than &&: short-circuit branches would keep the loop from vectorising.
    const bool pass = nonzero & spread & positive & !(planarity > max_planarity_ratio) &
                      !(linearity < min_linearity_ratio) & has_normal & finite;
    ok[i] = pass ? 1.0 : 0.0;
  }
}

[[gnu::always_inline]] inline void solve(const detail::CellColumns& c, double max_planarity_ratio,
                                         double min_linearity_ratio) {
  solve(c.n, c.xx, c.xy, c.xz, c.yy, c.yz, c.zz, max_planarity_ratio, min_linearity_ratio, c.nx, c.ny, c.nz, c.ok);
}

}  // namespace

namespace detail {

void cell_normals_scalar(const CellColumns& cells, double max_planarity_ratio, double min_linearity_ratio) {
  solve(cells, max_planarity_ratio, min_linearity_ratio);
}
#if IRONBAG_HAVE_DISPATCH
IRONBAG_TARGET_AVX2 void cell_normals_avx2(const CellColumns& cells, double max_planarity_ratio,
                                           double min_linearity_ratio) {
  solve(cells, max_planarity_ratio, min_linearity_ratio);
}
#endif
#if IRONBAG_HAVE_AVX512
IRONBAG_TARGET_AVX512 void cell_normals_avx512(const CellColumns& cells, double max_planarity_ratio,
                                               double min_linearity_ratio) {
  solve(cells, max_planarity_ratio, min_linearity_ratio);
}
#endif

}  // namespace detail

bool cell_normal(const Eigen::Matrix3d& covariance, const IronConfig& config, Eigen::Vector3d& normal) {
  const Eigen::Matrix3d& v = covariance;
  const double xx = v(0, 0), xy = v(0, 1), xz = v(0, 2), yy = v(1, 1), yz = v(1, 2), zz = v(2, 2);
  double ok = 0.0;
  const detail::CellColumns one{1, &xx, &xy, &xz, &yy, &yz, &zz, &normal.x(), &normal.y(), &normal.z(), &ok};
  detail::iron_kernels().cell_normals(one, config.max_planarity_ratio, config.min_linearity_ratio);
  return ok != 0.0;
}

}  // namespace ironbag
