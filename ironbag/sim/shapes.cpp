#include "ironbag/sim/shapes.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <limits>

#include "ironbag/core/error.hpp"

namespace ironbag::sim {

namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kSizeJitter = 0.1;       // each scan's object is scaled by 1 +- 10%
constexpr double kMinDistanceM = 1.2;     // camera distance range to the object centre
constexpr double kMaxDistanceM = 3.0;
constexpr double kOversample = 3.0;       // surface samples per z-buffer pixel
constexpr double kMinCutKeep = 0.4;       // a cut view keeps at least this share of the object
constexpr int kParamSteps = 24;           // tessellation of curved surfaces
constexpr double kMaxObjectRadiusM = 0.8; // every shape fits in this sphere at scale 1
constexpr std::size_t kMinPoints = 500;   // views with fewer points are drawn again

struct Triangle {
  Vec3 a, b, c;
};
using Mesh = std::vector<Triangle>;

void add_quad(Mesh& m, const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  m.push_back({p0, p1, p2});
  m.push_back({p0, p2, p3});
}

void add_box(Mesh& m, const Vec3& centre, const Vec3& size) {
  const Vec3 h = size / 2;
  auto v = [&](int sx, int sy, int sz) { return Vec3(centre + Vec3(sx * h.x(), sy * h.y(), sz * h.z())); };
  add_quad(m, v(-1, -1, -1), v(1, -1, -1), v(1, 1, -1), v(-1, 1, -1));
  add_quad(m, v(-1, -1, 1), v(1, -1, 1), v(1, 1, 1), v(-1, 1, 1));
  add_quad(m, v(-1, -1, -1), v(1, -1, -1), v(1, -1, 1), v(-1, -1, 1));
  add_quad(m, v(-1, 1, -1), v(1, 1, -1), v(1, 1, 1), v(-1, 1, 1));
  add_quad(m, v(-1, -1, -1), v(-1, 1, -1), v(-1, 1, 1), v(-1, -1, 1));
  add_quad(m, v(1, -1, -1), v(1, 1, -1), v(1, 1, 1), v(1, -1, 1));
}

// A parametric surface f(u, v), u and v in [0, 1], tessellated into a grid.
template <typename F>
void add_surface(Mesh& m, F f) {
  for (int i = 0; i < kParamSteps; ++i)
    for (int j = 0; j < kParamSteps; ++j) {
      const double u0 = double(i) / kParamSteps, u1 = double(i + 1) / kParamSteps;
      const double v0 = double(j) / kParamSteps, v1 = double(j + 1) / kParamSteps;
      add_quad(m, f(u0, v0), f(u1, v0), f(u1, v1), f(u0, v1));
    }
}

void add_disc(Mesh& m, double radius, double z) {
  add_surface(m, [&](double u, double v) {
    return Vec3(radius * v * std::cos(2 * kPi * u), radius * v * std::sin(2 * kPi * u), z);
  });
}

Mesh make_mesh(Shape shape) {
  Mesh m;
  switch (shape) {
    case Shape::Box: add_box(m, Vec3::Zero(), Vec3(0.8, 0.5, 0.4)); break;
    case Shape::Sphere:
      add_surface(m, [](double u, double v) {
        const double th = 2 * kPi * u, ph = kPi * v;
        return Vec3(0.4 * std::sin(ph) * std::cos(th), 0.4 * std::sin(ph) * std::sin(th), 0.4 * std::cos(ph));
      });
      break;
    case Shape::Cylinder:
      add_surface(m, [](double u, double v) {
        return Vec3(0.25 * std::cos(2 * kPi * u), 0.25 * std::sin(2 * kPi * u), v - 0.5);
      });
      add_disc(m, 0.25, -0.5);
      add_disc(m, 0.25, 0.5);
      break;
    case Shape::Cone:
      add_surface(m, [](double u, double v) {
        const double r = 0.35 * (1 - v);
        return Vec3(r * std::cos(2 * kPi * u), r * std::sin(2 * kPi * u), 0.9 * v - 0.45);
      });
      add_disc(m, 0.35, -0.45);
      break;
    case Shape::Torus:
      add_surface(m, [](double u, double v) {
        const double a = 2 * kPi * u, b = 2 * kPi * v, r = 0.4 + 0.12 * std::cos(b);
        return Vec3(r * std::cos(a), r * std::sin(a), 0.12 * std::sin(b));
      });
      break;
    case Shape::Table:
      add_box(m, Vec3(0, 0, 0.72), Vec3(1.0, 0.6, 0.04));
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) add_box(m, Vec3(sx * 0.45, sy * 0.25, 0.35), Vec3(0.05, 0.05, 0.7));
      break;
    case Shape::Chair:
      add_box(m, Vec3(0, 0, 0.45), Vec3(0.45, 0.45, 0.04));
      add_box(m, Vec3(0, 0.21, 0.7), Vec3(0.45, 0.03, 0.5));
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) add_box(m, Vec3(sx * 0.2, sy * 0.2, 0.22), Vec3(0.035, 0.035, 0.44));
      break;
  }
  return m;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace

const std::vector<Shape>& all_shapes() {
  static const std::vector<Shape> shapes{Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Cone,
                                         Shape::Torus, Shape::Table, Shape::Chair};
  return shapes;
}

std::string to_string(Shape shape) {
  switch (shape) {
    case Shape::Box: return "box";
    case Shape::Sphere: return "sphere";
    case Shape::Cylinder: return "cylinder";
    case Shape::Cone: return "cone";
    case Shape::Torus: return "torus";
    case Shape::Table: return "table";
    case Shape::Chair: return "chair";
  }
  return "?";
}

Shape shape_from_string(const std::string& name) {
  for (Shape s : all_shapes())
    if (to_string(s) == name) return s;
  throw InputError("unknown shape '" + name + "' (box, sphere, cylinder, cone, torus, table, chair)");
}

namespace {
Cloud scan_once(Shape shape, std::mt19937_64& rng, const ShapeScanOptions& options) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, options.noise_sigma_m);

  // Pose: random size jitter and rotation, centre in front of a camera at the origin looking
  // along +z.
  const double scale = options.scale * (1.0 + kSizeJitter * (2 * uni(rng) - 1));
  const Eigen::Matrix3d rot = random_rotation(rng);
  const double distance = kMinDistanceM + (kMaxDistanceM - kMinDistanceM) * uni(rng);
  const Vec3 centre(0.0, 0.0, distance);

  // Area-weighted surface samples, kOversample per pixel of a z-buffer whose pixel is about
  // `spacing` wide at the object: the z-buffer keeps what the camera sees (self-occlusion).
  Mesh mesh = make_mesh(shape);
  std::vector<double> cumulative;
  double area = 0.0;
  for (Triangle& t : mesh) {
    t = {rot * t.a * scale + centre, rot * t.b * scale + centre, rot * t.c * scale + centre};
    area += 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    cumulative.push_back(area);
  }
  const double pixel = options.spacing_m / distance;  // angular pixel size (tan approx.)
  const auto samples = static_cast<std::size_t>(kOversample * area / (options.spacing_m * options.spacing_m));
  // Dense z-buffer over the object's angular extent (its bounding sphere seen from the camera).
  const double extent = kMaxObjectRadiusM * scale / (distance - kMaxObjectRadiusM * scale);
  const int half = static_cast<int>(std::ceil(extent / pixel)) + 1;
  const int side = 2 * half;
  std::vector<double> depth(static_cast<std::size_t>(side) * side, std::numeric_limits<double>::infinity());
  std::vector<Vec3> nearest(depth.size());
  for (std::size_t s = 0; s < samples; ++s) {
    const double pick = uni(rng) * area;
    const auto tri = std::min<std::size_t>(
        mesh.size() - 1, static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()));
    const Triangle& t = mesh[tri];
    double u = uni(rng), v = uni(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Vec3 p = t.a + u * (t.b - t.a) + v * (t.c - t.a);
    const int px = static_cast<int>(std::floor(p.x() / p.z() / pixel)) + half;
    const int py = static_cast<int>(std::floor(p.y() / p.z() / pixel)) + half;
    if (px < 0 || py < 0 || px >= side || py >= side) continue;
    const std::size_t cell = static_cast<std::size_t>(py) * side + px;
    const double range = p.squaredNorm();
    if (range < depth[cell]) depth[cell] = range, nearest[cell] = p;
  }

  // Some views cut the object, as the image border does: keep one side of a random plane.
  Eigen::Vector3d cut_normal = Vec3::Zero();
  double cut_offset = -std::numeric_limits<double>::infinity();
  if (uni(rng) < options.cut_probability) {
    cut_normal = Vec3(2 * uni(rng) - 1, 2 * uni(rng) - 1, 0).normalized();
    cut_offset = (kMinCutKeep - 0.5) * 0.5 * scale * (0.5 + uni(rng));
  }
  Cloud cloud;
  for (std::size_t cell = 0; cell < depth.size(); ++cell) {
    if (!std::isfinite(depth[cell])) continue;
    const Vec3& p = nearest[cell];
    if (cut_normal.dot(p - centre) < cut_offset) continue;
    cloud.emplace_back(static_cast<float>(p.x() + noise(rng)), static_cast<float>(p.y() + noise(rng)),
                       static_cast<float>(p.z() + noise(rng)));
  }
  return cloud;
}

}  // namespace

Cloud scan_shape(Shape shape, std::uint64_t seed, const ShapeScanOptions& options) {
  // A view that sees almost nothing (a table top edge-on, a tiny cut) is not a scan anyone
  // would record: draw another pose from the same random stream.
  std::mt19937_64 rng(seed);
  constexpr int kMaxTries = 20;
  Cloud cloud;
  for (int attempt = 0; attempt < kMaxTries; ++attempt) {
    cloud = scan_once(shape, rng, options);
    if (cloud.size() >= kMinPoints) break;
  }
  return cloud;
}

}  // namespace ironbag::sim
