// Shape variants for training data: the draw's bounds and determinism, the transform of a
// mesh (size, placement and outward winding), and how the data set spreads its scans over them.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/variants.hpp"
#include "sim_meshes.hpp"

namespace ironbag::sim {
namespace {

// Signed volume by the divergence theorem: positive when every triangle winds outward.
double signed_volume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

TEST(SimVariants, VariantZeroIsTheModelOddOnesAreMirroredAndFactorsStayInTheirBounds) {
  ShapeVariation v;
  v.variants = 9;
  v.scale = 0.2;
  v.aspect = 0.1;
  const std::vector<VariantTransform> t = draw_variants(v, 7);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t[0].scale, Eigen::Vector3d::Ones());
  EXPECT_FALSE(t[0].mirrored);
  const double hi = 1.2 * 1.1;
  for (std::size_t k = 1; k < t.size(); ++k) {
    EXPECT_EQ(t[k].mirrored, k % 2 == 1) << k;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(t[k].scale[a], hi) << k;
      EXPECT_GE(t[k].scale[a], 1.0 / hi) << k;
    }
    EXPECT_NE(t[k].scale, Eigen::Vector3d::Ones()) << k;
  }
  // The same seed draws the same factors, another seed others; a variant's factors do not
  // depend on how many variants are drawn.
  EXPECT_EQ(draw_variants(v, 7)[5].scale, t[5].scale);
  EXPECT_NE(draw_variants(v, 8)[5].scale, t[5].scale);
  v.variants = 6;
  EXPECT_EQ(draw_variants(v, 7)[5].scale, t[5].scale);
  // No scale or aspect change: only the mirroring is left.
  v.scale = v.aspect = 0.0;
  for (const auto& x : draw_variants(v, 7)) EXPECT_EQ(x.scale, Eigen::Vector3d::Ones());
}

TEST(SimVariants, BadVariationsAreRefused) {
  ShapeVariation v;
  v.variants = 0;
  EXPECT_THROW(draw_variants(v, 1), InputError);
  v.variants = 2;
  v.scale = -0.1;
  EXPECT_THROW(v.validate(), InputError);
  v.scale = 0.1;
  v.aspect = 1.5;
  EXPECT_THROW(v.validate(), InputError);
  v.aspect = std::nan("");
  EXPECT_THROW(v.validate(), InputError);
}

TEST(SimVariants, AppliedVariantScalesEachAxisStaysOnTheFloorAndKeepsOutwardWinding) {
  const Mesh box = test::box_mesh({-0.2f, -0.1f, 0.0f}, {0.2f, 0.1f, 0.8f});
  ASSERT_NEAR(signed_volume(box), 0.4 * 0.2 * 0.8, 1e-6);
  for (bool mirrored : {false, true}) {
    const VariantTransform t{Eigen::Vector3d(1.1, 0.9, 1.2), mirrored};
    const Mesh m = apply_variant(box, t);
    const Box b = bounding_box(m);
    EXPECT_NEAR(b.min.x(), -0.22, 1e-6);
    EXPECT_NEAR(b.max.x(), 0.22, 1e-6);
    EXPECT_NEAR(b.min.y(), -0.09, 1e-6);
    EXPECT_NEAR(b.max.y(), 0.09, 1e-6);
    EXPECT_NEAR(b.min.z(), 0.0, 1e-7) << "still standing on the floor";
    EXPECT_NEAR(b.max.z(), 0.96, 1e-6);
    EXPECT_NEAR(signed_volume(m), 0.44 * 0.18 * 0.96, 1e-6) << "outward winding, mirrored " << mirrored;
  }
  // A mirrored asymmetric mesh: a vertex at +x lands at -x.
  Mesh wedge = box;
  wedge.vertices[1].x() = 0.5f;
  const Mesh m = apply_variant(wedge, {Eigen::Vector3d::Ones(), true});
  EXPECT_FLOAT_EQ(m.vertices[1].x(), -0.5f);
  EXPECT_FLOAT_EQ(m.vertices[1].y(), wedge.vertices[1].y());
}

}  // namespace
}  // namespace ironbag::sim
