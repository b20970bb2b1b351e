// Mass properties of simple solids against closed forms computed here by other means.
#include <gtest/gtest.h>

#include "geometry/body.h"
#include "geometry/materials.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Round-off tolerance for sums of a few products of O(1) numbers.
constexpr double kExact = 1e-12;

TEST(MassProperties, BoxMatchesClosedForm) {
  const Box box{Vector3d(0.3, 0.2, 0.1)};
  const MassProperties mp = unit_density_properties(box);
  EXPECT_NEAR(mp.mass_kg, 0.006, kExact);
  // I_xx = m (b^2 + c^2) / 12
  EXPECT_NEAR(mp.I_Bcm_B(0, 0), 0.006 * (0.04 + 0.01) / 12, kExact);
  EXPECT_NEAR(mp.I_Bcm_B(1, 1), 0.006 * (0.09 + 0.01) / 12, kExact);
  EXPECT_NEAR(mp.I_Bcm_B(2, 2), 0.006 * (0.09 + 0.04) / 12, kExact);
}

TEST(MassProperties, TwoBoxesCombineIntoOne) {
  // Two 1x1x1 cubes side by side along x are one 2x1x1 box: an independent route through
  // combine() and the parallel-axis theorem.
  Part a{"a", Box{Vector3d(1, 1, 1)}, Eigen::Isometry3d(Eigen::Translation3d(0.5, 0, 0)), "x", 1.0, {}};
  Part b{"b", Box{Vector3d(1, 1, 1)}, Eigen::Isometry3d(Eigen::Translation3d(-0.5, 0, 0)), "x", 1.0, {}};
  const MassProperties both = body_mass_properties(Body{"ab", {a, b}});
  const MassProperties one = unit_density_properties(Box{Vector3d(2, 1, 1)});
  EXPECT_NEAR(both.mass_kg, one.mass_kg, kExact);
  EXPECT_LT(both.p_BoBcm_B.norm(), kExact);
  EXPECT_LT((both.I_Bcm_B - one.I_Bcm_B).norm(), kExact);
}

TEST(MassProperties, TubeIsCylinderMinusCore) {
  const Tube tube{0.02, 0.015, 0.1, 0};
  const MassProperties t = unit_density_properties(tube);
  const MassProperties outer = unit_density_properties(Cylinder{0.02, 0.1, 0});
  const MassProperties inner = unit_density_properties(Cylinder{0.015, 0.1, 0});
  EXPECT_NEAR(t.mass_kg, outer.mass_kg - inner.mass_kg, kExact);
  EXPECT_LT((t.I_Bcm_B - (outer.I_Bcm_B - inner.I_Bcm_B)).norm(), kExact);
}

TEST(MassProperties, SphereAndCylinderClosedForm) {
  const double pi = units::kPi;
  const MassProperties s = unit_density_properties(Sphere{0.1});
  EXPECT_NEAR(s.mass_kg, 4.0 / 3.0 * pi * 1e-3, kExact);
  EXPECT_NEAR(s.I_Bcm_B(1, 1), 0.4 * s.mass_kg * 0.01, kExact);
  const MassProperties c = unit_density_properties(Cylinder{0.1, 0.4, 2});
  EXPECT_NEAR(c.I_Bcm_B(2, 2), 0.5 * c.mass_kg * 0.01, kExact);
  EXPECT_NEAR(c.I_Bcm_B(0, 0), c.mass_kg * (3 * 0.01 + 0.16) / 12, kExact);
}

TEST(MassProperties, RotationReexpressesInertia) {
  // A box long in x, turned 90 deg about z, is the same box long in y.
  Part p{"p", Box{Vector3d(0.4, 0.1, 0.1)}, Eigen::Isometry3d(Eigen::AngleAxisd(units::kPi / 2, Vector3d::UnitZ())),
         "x", 1.0, {}};
  const MassProperties turned = part_mass_properties(p);
  const MassProperties along_y = unit_density_properties(Box{Vector3d(0.1, 0.4, 0.1)});
  EXPECT_LT((turned.I_Bcm_B - along_y.I_Bcm_B).norm(), kExact);
}

TEST(MassProperties, DeclaredMassScalesDensityAndKeepsShape) {
  Part p{"p", Cylinder{0.01, 0.05, 0}, Eigen::Isometry3d::Identity(), "Al6061", 2700.0, 0.013};
  const MassProperties declared = part_mass_properties(p);
  EXPECT_NEAR(declared.mass_kg, 0.013, kExact);
  p.declared_mass_kg.reset();
  const MassProperties geometric = part_mass_properties(p);
  EXPECT_NEAR(geometric.mass_kg, 2700.0 * units::kPi * 1e-4 * 0.05, kExact);
  // Radius of gyration is unchanged by a density scale.
  EXPECT_NEAR(declared.I_Bcm_B(0, 0) / declared.mass_kg, geometric.I_Bcm_B(0, 0) / geometric.mass_kg, kExact);
}

TEST(Materials, LookupIsCaseInsensitiveAndUnknownIsEmpty) {
  ASSERT_TRUE(find_material("al6061").has_value());
  EXPECT_DOUBLE_EQ(find_material("Al6061")->density_kgpm3, 2700.0);
  EXPECT_FALSE(find_material("unobtainium").has_value());
}

}  // namespace
}  // namespace stewie::geometry
