// CAD import, mass properties of meshes, mesh health, repair, clearance and export, against
// closed forms and against each other.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "geometry/cad_cache.h"
#include "geometry/cad_import.h"
#include "geometry/clearance.h"
#include "geometry/mesh_export.h"
#include "geometry/mesh_health.h"
#include "geometry/reference_cad.h"
#include "geometry/shapes.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {
namespace fs = std::filesystem;
using Eigen::Vector3d;
using units::kPi;

// Round-off of sums over a few thousand tetrahedra: 1e-12 relative.
constexpr double kExact = 1e-12;

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

fs::path temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("stewie-" + tag + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(MeshMass, BoxMeshIsExactlyTheBox) {
  const Box box{Vector3d(0.03, 0.02, 0.01)};
  const MassProperties mesh = polyhedron_unit_properties(tessellate(box));
  const MassProperties exact = unit_density_properties(box);
  EXPECT_LT(rel(mesh.mass_kg, exact.mass_kg), kExact);
  EXPECT_LT(mesh.p_BoBcm_B.norm(), 1e-15);
  EXPECT_LT((mesh.I_Bcm_B - exact.I_Bcm_B).norm() / exact.I_Bcm_B.norm(), kExact);
}

TEST(MeshMass, PolygonalPrismAndTubeMatchTheirClosedForms) {
  // An n-gon prism of circumradius r: V = (n/2) r^2 sin(2 pi / n) L, exactly.
  const int n = 48;
  const double r = 0.0125, L = 0.04, ri = 0.008;
  const double k = 0.5 * n * std::sin(2 * kPi / n);
  const MassProperties prism = polyhedron_unit_properties(tessellate(Cylinder{r, L, 0}, n));
  EXPECT_LT(rel(prism.mass_kg, k * r * r * L), kExact);
  // A hollow part: the tube's polygon ring, V = k (r^2 - ri^2) L.
  const MassProperties tube = polyhedron_unit_properties(tessellate(Tube{r, ri, L, 1}, n));
  EXPECT_LT(rel(tube.mass_kg, k * (r * r - ri * ri) * L), kExact);
  // Its axial inertia: a regular polygon's polar moment is (n r^4 / 12) sin(2 pi/n)(2 + cos(2 pi/n))
  // per unit length, so the ring's is the difference of two.
  auto polar = [&](double R) { return n * std::pow(R, 4) / 12.0 * std::sin(2 * kPi / n) * (2 + std::cos(2 * kPi / n)); };
  EXPECT_LT(rel(tube.I_Bcm_B(1, 1), (polar(r) - polar(ri)) * L), 1e-10);
  EXPECT_LT(tube.p_BoBcm_B.norm(), 1e-15);
  // Approaching the circle: the 48-gon's area is within (2/3)(pi/n)^2 of pi r^2.
  EXPECT_LT(rel(prism.mass_kg, kPi * r * r * L), 2.0 / 3.0 * std::pow(kPi / n, 2));
}

TEST(MeshMass, HollowBoxIsOuterMinusInner) {
  // A box with a cubic cavity: the inner surface faces into the cavity (reversed winding).
  TriangleMesh outer = tessellate(Box{Vector3d(0.04, 0.04, 0.04)});
  TriangleMesh inner = tessellate(Box{Vector3d(0.02, 0.02, 0.02)});
  inner = transformed(inner, Eigen::Isometry3d(Eigen::Translation3d(0.005, 0, 0)));
  const int offset = static_cast<int>(outer.vertices.size());
  for (const auto& v : inner.vertices) outer.vertices.push_back(v);
  for (const auto& t : inner.triangles) outer.triangles.push_back({t[0] + offset, t[2] + offset, t[1] + offset});
  const MassProperties hollow = polyhedron_unit_properties(outer);
  EXPECT_NEAR(hollow.mass_kg, 0.04 * 0.04 * 0.04 - 0.02 * 0.02 * 0.02, 1e-18);
  // Centroid shifts away from the offset cavity: -(V_i x_i) / V.
  EXPECT_NEAR(hollow.p_BoBcm_B.x(), -(8e-6 * 0.005) / (6.4e-5 - 8e-6), 1e-15);
  EXPECT_TRUE(check_mesh(outer).is_solid());
}

TEST(MeshMass, RigidMotionMovesCentroidAndRotatesInertia) {
  const TriangleMesh box = tessellate(Box{Vector3d(0.04, 0.01, 0.02)});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.rotate(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  X.pretranslate(Vector3d(0.1, -0.2, 0.05));
  const MassProperties moved = polyhedron_unit_properties(transformed(box, X));
  const MassProperties expected = reexpress(unit_density_properties(Box{Vector3d(0.04, 0.01, 0.02)}), X);
  EXPECT_LT((moved.p_BoBcm_B - expected.p_BoBcm_B).norm(), 1e-14);
  EXPECT_LT((moved.I_Bcm_B - expected.I_Bcm_B).norm() / expected.I_Bcm_B.norm(), 1e-10);
}

TEST(MeshMass, SimpleSolidMeshesAreClosedAndOutward) {
  for (const Shape& s : std::vector<Shape>{Box{Vector3d(0.01, 0.02, 0.03)}, Cylinder{0.01, 0.02, 0}, Cylinder{0.01, 0.02, 1},
                                           Tube{0.01, 0.005, 0.02, 2}, Sphere{0.01}}) {
    const MeshHealth h = check_mesh(tessellate(s));
    EXPECT_TRUE(h.is_solid()) << describe(s) << ": " << (h.problems().empty() ? "" : h.problems().front());
  }
}

// The reference CAD, written once per test binary.
const CadFile& reference_step() {
  static const CadFile file = [] {
    const fs::path dir = temp_dir("cad");
    ReferenceCadParams p;
    for (double a : {90.0, 210.0, 330.0}) p.socket_xy_m.emplace_back(0.037 * std::cos(units::deg_to_rad(a)), 0.037 * std::sin(units::deg_to_rad(a)));
    write_reference_step(p, {{"top_plate", Eigen::Isometry3d::Identity()}}, (dir / "ref.step").string());
    return read_step((dir / "ref.step").string());
  }();
  return file;
}
const CadPart& part(const CadFile& f, const std::string& name) {
  for (const auto& p : f.parts)
    if (p.name == name) return p;
  throw std::runtime_error("no part " + name);
}

TEST(StepImport, ProductNamesSurviveTheAssembly) {
  std::set<std::string> names;
  for (const auto& p : reference_step().parts) names.insert(p.name);
  EXPECT_EQ(names, (std::set<std::string>{"top_plate", "link1", "link2", "ball_joint", "base_plate", "middle_plate", "servo"}));
  EXPECT_EQ(reference_step().format, "STEP");
  EXPECT_TRUE(reference_step().units_from_file);
  for (const auto& p : reference_step().parts) EXPECT_TRUE(check_mesh(p.mesh).is_solid()) << p.name;
}

// The tessellation cache (geometry/cad_cache.h): a cached read is the reader's own answer, to the
// bit, whether the entry is written or read; a damaged entry is recomputed; another file or
// other tolerances are other entries; STEWIE_CACHE_DIR=off reads the file itself.
TEST(CadCache, ACachedReadIsTheReadersAnswerToTheBit) {
  const fs::path cache = temp_dir("cad-cache");
  const std::string step = (fs::path(STEWIE_SOURCE_DIR) / "studies/robots/cad/stewie.step").string();
  setenv("STEWIE_CACHE_DIR", cache.c_str(), 1);
  const Tessellation coarse{1e-4, 0.3};  // coarse, so the test is quick
  const CadFile direct = read_cad(step, LengthUnit::kMillimetre, coarse);
  auto same = [&](const CadFile& f) {
    ASSERT_EQ(f.parts.size(), direct.parts.size());
    EXPECT_EQ(f.format, direct.format);
    EXPECT_EQ(f.file_unit, direct.file_unit);
    EXPECT_EQ(f.units_from_file, direct.units_from_file);
    for (std::size_t i = 0; i < f.parts.size(); ++i) {
      const CadPart &a = f.parts[i], &b = direct.parts[i];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.instances, b.instances);
      EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
      ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
      for (std::size_t v = 0; v < a.mesh.vertices.size(); ++v) ASSERT_EQ(a.mesh.vertices[v], b.mesh.vertices[v]);
      ASSERT_EQ(a.exact_unit_properties.has_value(), b.exact_unit_properties.has_value());
      if (a.exact_unit_properties) {
        EXPECT_EQ(a.exact_unit_properties->mass_kg, b.exact_unit_properties->mass_kg);
        EXPECT_EQ(a.exact_unit_properties->I_Bcm_B, b.exact_unit_properties->I_Bcm_B);
      }
    }
  };
  auto entries = [&] {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(cache)) out.push_back(e.path());
    return out;
  };
  const CadCacheCounts before = cad_cache_counts();
  auto counted = [&](long hits, long misses) {
    EXPECT_EQ(cad_cache_counts().hits - before.hits, hits);
    EXPECT_EQ(cad_cache_counts().misses - before.misses, misses);
  };
  same(read_cad_cached(step, LengthUnit::kMillimetre, coarse));  // written
  counted(0, 1);
  ASSERT_EQ(entries().size(), 1u);
  const CadFile back = read_cad_cached(step, LengthUnit::kMillimetre, coarse);  // read back
  same(back);
  counted(1, 1);
  // Each part's solid check travels with it, and is the checker's own answer.
  for (const CadPart& p : back.parts) EXPECT_EQ(p.solid, std::optional<bool>(check_mesh(p.mesh).is_solid())) << p.name;
  EXPECT_FALSE(direct.parts[0].solid.has_value());
  // Damaged: recomputed and replaced.
  std::ofstream(entries()[0], std::ios::binary | std::ios::trunc) << "stwcad01 not an entry";
  same(read_cad_cached(step, LengthUnit::kMillimetre, coarse));
  counted(1, 2);
  EXPECT_GT(fs::file_size(entries()[0]), 1000u);
  same(read_cad_cached(step, LengthUnit::kMillimetre, coarse));
  counted(2, 2);
  // Other tolerances: another entry, another mesh.
  const CadFile finer = read_cad_cached(step, LengthUnit::kMillimetre, Tessellation{5e-5, 0.3});
  EXPECT_EQ(entries().size(), 2u);
  counted(2, 3);
  EXPECT_NE(finer.parts[0].mesh.vertices.size(), direct.parts[0].mesh.vertices.size());
  // Off: nothing more is written.
  setenv("STEWIE_CACHE_DIR", "off", 1);
  same(read_cad_cached(step, LengthUnit::kMillimetre, coarse));
  EXPECT_EQ(entries().size(), 2u);
  counted(2, 3);
  unsetenv("STEWIE_CACHE_DIR");
  fs::remove_all(cache);
}

// STEP files another tool wrote (Debian's occt-misc: linkrods.step, written by Matra Datavision's
// Euclid in 1998, and screw.step): each is one product and no assembly, so its one instance is
// the product itself, unmoved, as read_step counts it; and the tessellation cache gives the
// reader's own answer for it to the bit.
TEST(StepImport, FilesAnotherToolWroteReadAsOneUnmovedInstanceAndCacheExactly) {
  const fs::path cache = temp_dir("cad-cache-foreign");
  setenv("STEWIE_CACHE_DIR", cache.c_str(), 1);
  const Tessellation coarse{1e-4, 0.3};
  for (const char* name : {"linkrods.step", "screw.step"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string("/usr/share/opencascade/data/step/") + name;
    ASSERT_TRUE(fs::exists(path)) << path << ": install Debian's occt-misc (./stewie does)";
    const CadFile direct = read_step(path, coarse);
    const std::vector<StepInstance> instances = read_step_instances(path);
    ASSERT_EQ(direct.parts.size(), 1u);
    ASSERT_EQ(instances.size(), 1u);
    EXPECT_EQ(instances[0].product, direct.parts[0].name);
    EXPECT_EQ(direct.parts[0].instances, 1);
    EXPECT_TRUE(instances[0].X_WP.isApprox(Eigen::Isometry3d::Identity(), 0.0)) << instances[0].X_WP.matrix();
    for (int pass = 0; pass < 2; ++pass) {  // written, then read back
      const CadFile cached = read_cad_cached(path, LengthUnit::kMillimetre, coarse);
      ASSERT_EQ(cached.parts.size(), 1u);
      EXPECT_EQ(cached.parts[0].mesh.triangles, direct.parts[0].mesh.triangles);
      EXPECT_EQ(cached.parts[0].mesh.vertices, direct.parts[0].mesh.vertices);
      EXPECT_EQ(cached.parts[0].exact_unit_properties->mass_kg, direct.parts[0].exact_unit_properties->mass_kg);
    }
  }
  unsetenv("STEWIE_CACHE_DIR");
  fs::remove_all(cache);
}

// Tessellation bound for curved parts: with chordal deviation 1 um and angular 0.05 rad, a facet
// spans at most 2 alpha of a circle of radius r, alpha = min(sqrt(2 delta / r), 0.025); the
// inscribed polygon's area is short by (2/3) alpha^2 = 4.2e-4 relative at r = 2.5 mm. 1e-3
// bounds it (the sphere's error is of the same order), 2e-3 for r^4 inertias.
constexpr double kTessellationVolume = 1e-3;
constexpr double kTessellationInertia = 2e-3;

TEST(StepImport, Ap203Ap214Ap242AllReadWithTheirNames) {
  const fs::path dir = temp_dir("schemas");
  ReferenceCadParams p;
  p.socket_xy_m = {{0.0, 0.037}};
  // FILE_SCHEMA names: AP203 is CONFIG_CONTROL_DESIGN, AP214 AUTOMOTIVE_DESIGN, AP242 AP242_...
  for (const auto& [schema, tag] : std::vector<std::pair<StepSchema, std::string>>{
           {StepSchema::kAP203, "CONFIG_CONTROL_DESIGN"}, {StepSchema::kAP214, "AUTOMOTIVE_DESIGN"}, {StepSchema::kAP242, "AP242"}}) {
    const std::string path = (dir / (tag + ".step")).string();
    write_reference_step(p, {{"link2", Eigen::Isometry3d::Identity()}}, path, schema);
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(tag), std::string::npos) << "schema line for " << tag;
    const CadFile f = read_step(path);
    EXPECT_EQ(f.parts.size(), 7u) << tag;
    const CadPart& rod = part(f, "link2");
    EXPECT_LT(rel(rod.exact_unit_properties->mass_kg, kPi * 0.0025 * 0.0025 * 0.064), 1e-9) << tag;
  }
  fs::remove_all(dir);
}

TEST(StepImport, CurvedPartsMatchClosedFormsWithinTheTessellationBound) {
  const CadPart& rod = part(reference_step(), "link2");  // r 2.5 mm, 64 mm along x
  const double r = 0.0025, L = 0.064, V = kPi * r * r * L;
  const MassProperties mesh = polyhedron_unit_properties(rod.mesh);
  EXPECT_LT(rel(mesh.mass_kg, V), kTessellationVolume);
  EXPECT_LT(rel(mesh.I_Bcm_B(0, 0), V * r * r / 2), kTessellationInertia);
  EXPECT_NEAR(mesh.p_BoBcm_B.x(), L / 2, 1e-9);
  // OpenCASCADE's exact B-rep integration agrees with the closed form to round-off.
  ASSERT_TRUE(rod.exact_unit_properties.has_value());
  EXPECT_LT(rel(rod.exact_unit_properties->mass_kg, V), 1e-9);
  EXPECT_LT(rel(rod.exact_unit_properties->I_Bcm_B(0, 0), V * r * r / 2), 1e-9);
  const CadPart& ball = part(reference_step(), "ball_joint");  // r 6 mm
  const double Vs = 4.0 / 3.0 * kPi * std::pow(0.006, 3);
  EXPECT_LT(rel(polyhedron_unit_properties(ball.mesh).mass_kg, Vs), kTessellationVolume);
  EXPECT_LT(rel(ball.exact_unit_properties->mass_kg, Vs), 1e-9);
  // A polyhedral part (the servo box) is exact.
  const CadPart& servo = part(reference_step(), "servo");
  EXPECT_LT(rel(polyhedron_unit_properties(servo.mesh).mass_kg, 0.0118 * 0.0222 * 0.0227), kExact);
  // Every part: tessellated mesh against B-rep, volume and centroid.
  for (const auto& p : reference_step().parts) {
    const MassProperties m = polyhedron_unit_properties(p.mesh);
    EXPECT_LT(rel(m.mass_kg, p.exact_unit_properties->mass_kg), kTessellationVolume) << p.name;
    EXPECT_LT((m.p_BoBcm_B - p.exact_unit_properties->p_BoBcm_B).norm(), 1e-6) << p.name;
  }
}

TEST(MeshImport, SamePartFromStepStlObjPlyAgrees) {
  const fs::path dir = temp_dir("formats");
  const CadPart& crank = part(reference_step(), "link1");
  const MassProperties step = polyhedron_unit_properties(crank.mesh);
  write_stl(crank.mesh, (dir / "link1.stl").string(), LengthUnit::kMillimetre);
  write_obj(crank.mesh, (dir / "link1.obj").string(), LengthUnit::kMillimetre);
  write_ply(crank.mesh, (dir / "link1.ply").string(), LengthUnit::kMillimetre);
  for (const char* f : {"link1.stl", "link1.obj", "link1.ply"}) {
    const CadFile file = read_mesh_file((dir / f).string(), LengthUnit::kMillimetre);
    ASSERT_EQ(file.parts.size(), 1u) << f;
    const MeshHealth h = check_mesh(file.parts[0].mesh);
    EXPECT_TRUE(h.is_solid()) << f;
    EXPECT_EQ(h.duplicate_vertices, 0) << f;
    const MassProperties m = polyhedron_unit_properties(file.parts[0].mesh);
    // STL stores float32 (7 digits); OBJ and PLY 9 digits: 1e-6 relative covers both.
    EXPECT_LT(rel(m.mass_kg, step.mass_kg), 1e-6) << f;
    EXPECT_LT((m.p_BoBcm_B - step.p_BoBcm_B).norm(), 1e-9) << f;
    EXPECT_LT((m.I_Bcm_B - step.I_Bcm_B).norm() / step.I_Bcm_B.norm(), 1e-5) << f;
  }
  // The same file read as metres is 1000x larger: units come from the caller for STL.
  const CadFile as_m = read_mesh_file((dir / "link1.stl").string(), LengthUnit::kMetre);
  EXPECT_NEAR(polyhedron_unit_properties(as_m.parts[0].mesh).mass_kg / step.mass_kg, 1e9, 1e3);
  fs::remove_all(dir);
}

TEST(MeshImport, AsciiStlAndOffReadAsTheSameTetrahedron) {
  // A right tetrahedron with legs 10 mm: V = 1000/6 mm3, centroid at 2.5 mm on each axis.
  const fs::path dir = temp_dir("ascii");
  std::ofstream(dir / "t.stl") << "solid t\n"
      "facet normal 0 0 -1\n outer loop\n vertex 0 0 0\n vertex 0 10 0\n vertex 10 0 0\n endloop\nendfacet\n"
      "facet normal 0 -1 0\n outer loop\n vertex 0 0 0\n vertex 10 0 0\n vertex 0 0 10\n endloop\nendfacet\n"
      "facet normal -1 0 0\n outer loop\n vertex 0 0 0\n vertex 0 0 10\n vertex 0 10 0\n endloop\nendfacet\n"
      "facet normal 1 1 1\n outer loop\n vertex 10 0 0\n vertex 0 10 0\n vertex 0 0 10\n endloop\nendfacet\n"
      "endsolid t\n";
  std::ofstream(dir / "t.off") << "OFF\n4 4 0\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  for (const char* f : {"t.stl", "t.off"}) {
    const CadFile file = read_mesh_file((dir / f).string(), LengthUnit::kMillimetre);
    ASSERT_EQ(file.parts.size(), 1u) << f;
    EXPECT_TRUE(check_mesh(file.parts[0].mesh).is_solid()) << f;
    const MassProperties m = polyhedron_unit_properties(file.parts[0].mesh);
    EXPECT_NEAR(m.mass_kg, 1e-6 / 6.0, 1e-18) << f;
    EXPECT_LT((m.p_BoBcm_B - Vector3d::Constant(0.0025)).norm(), 1e-15) << f;
  }
  fs::remove_all(dir);
}

TEST(MeshImport, GltfExportReadsBackInMetresWithTheRobotsUpAsYUp) {
  // glTF is y-up: the export turns the robot's z-up world so that a viewer (here assimp, which
  // applies the node transforms) sees the plate 0.1 m *up*, along +y.
  const fs::path dir = temp_dir("gltf");
  const CadPart& plate = part(reference_step(), "top_plate");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translate(Vector3d(0, 0, 0.1));
  write_gltf({{"plate", &plate.mesh, X}}, (dir / "a.gltf").string());
  const CadFile back = read_mesh_file((dir / "a.gltf").string(), LengthUnit::kMillimetre);  // glTF: metres
  ASSERT_EQ(back.parts.size(), 1u);
  EXPECT_EQ(back.units, LengthUnit::kMetre);
  EXPECT_EQ(back.parts[0].mesh.triangles.size(), plate.mesh.triangles.size());
  Eigen::Isometry3d z_up_to_y_up = Eigen::Isometry3d::Identity();
  z_up_to_y_up.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // (x, y, z) -> (x, z, -y)
  const Box3 b = bounding_box(back.parts[0].mesh), a = bounding_box(transformed(plate.mesh, z_up_to_y_up * X));
  EXPECT_LT((b.min - a.min).norm() + (b.max - a.max).norm(), 1e-7);  // float32 positions
  EXPECT_NEAR(0.5 * (b.min.y() + b.max.y()), 0.1 - 0.002, 1e-6);  // the 4 mm plate's middle, 0.1 m up
  fs::remove_all(dir);
}

TEST(BrokenFiles, ClearErrorsAndNoCrash) {
  const fs::path dir = temp_dir("broken");
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const CadError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // Empty and missing.
  std::ofstream(dir / "empty.step").close();
  EXPECT_NE(error_of([&] { read_step((dir / "empty.step").string()); }).find("the file is empty"), std::string::npos);
  EXPECT_NE(error_of([&] { read_cad((dir / "none.stl").string(), LengthUnit::kMillimetre); }).find("none.stl: cannot open the mesh file: No such file or directory"), std::string::npos);
  // Truncated STEP: the first third of a real file.
  {
    const fs::path src = fs::path(STEWIE_SOURCE_DIR) / "studies/robots/cad/stewie.step";
    std::ifstream in(src);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut.step") << text.substr(0, text.size() / 3);
    const std::string e = error_of([&] { read_step((dir / "cut.step").string()); });
    EXPECT_NE(e.find("cut.step"), std::string::npos) << e;
  }
  // Garbage in a mesh extension.
  std::ofstream(dir / "junk.stl") << "this is not a mesh\n";
  EXPECT_NE(error_of([&] { read_mesh_file((dir / "junk.stl").string(), LengthUnit::kMillimetre); }).find("junk.stl"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(MeshHealth, OpenNonManifoldAndSelfIntersectingMeshesAreReported) {
  TriangleMesh open = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  open.triangles.pop_back();
  const MeshHealth h = check_mesh(open);
  EXPECT_FALSE(h.closed);
  EXPECT_EQ(h.boundary_edges, 3);
  EXPECT_FALSE(h.is_solid());
  ASSERT_FALSE(h.problems().empty());
  EXPECT_NE(h.problems().front().find("open"), std::string::npos);
  ASSERT_FALSE(h.faults.empty());

  TriangleMesh fin = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  fin.vertices.emplace_back(0.0, 0.0, 0.02);  // a fin on an existing edge: three faces on one edge
  fin.triangles.push_back({0, 1, static_cast<int>(fin.vertices.size()) - 1});
  const MeshHealth hf = check_mesh(fin);
  EXPECT_GE(hf.nonmanifold_edges, 1);
  EXPECT_FALSE(hf.is_solid());

  TriangleMesh two = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  const TriangleMesh other = transformed(tessellate(Box{Vector3d(0.01, 0.01, 0.01)}),
                                         Eigen::Isometry3d(Eigen::Translation3d(0.004, 0.003, 0.002)));
  const int off = static_cast<int>(two.vertices.size());
  for (const auto& v : other.vertices) two.vertices.push_back(v);
  for (const auto& t : other.triangles) two.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  const MeshHealth hs = check_mesh(two);
  EXPECT_TRUE(hs.closed);
  EXPECT_GT(hs.self_intersections, 0);
  EXPECT_FALSE(hs.is_solid());
}

TEST(MeshHealth, SafeRepairsAreReportedAndNothingElseChanges) {
  const TriangleMesh good = tessellate(Cylinder{0.01, 0.02, 2}, 24);
  const double V = polyhedron_unit_properties(good).mass_kg;
  // Flip three triangles: inconsistent orientation.
  TriangleMesh flipped = good;
  for (int i : {0, 5, 9}) std::swap(flipped.triangles[i][1], flipped.triangles[i][2]);
  const MeshHealth h = check_mesh(flipped);
  EXPECT_FALSE(h.consistently_oriented);
  const RepairResult r = repair_mesh(flipped);
  EXPECT_TRUE(check_mesh(r.mesh).is_solid());
  EXPECT_NEAR(polyhedron_unit_properties(r.mesh).mass_kg, V, 1e-15);
  ASSERT_FALSE(r.actions.empty());
  // Inward-facing: reversed as a whole, and said so.
  TriangleMesh inward = good;
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  EXPECT_FALSE(check_mesh(inward).outward);
  const RepairResult ri = repair_mesh(inward);
  EXPECT_TRUE(check_mesh(ri.mesh).outward);
  EXPECT_NE(ri.actions.back().find("outward"), std::string::npos);
  // Duplicate vertices are counted, then merged by the repair.
  TriangleMesh dup = good;
  dup.vertices.push_back(dup.vertices[dup.triangles[0][0]]);
  dup.triangles[0][0] = static_cast<int>(dup.vertices.size()) - 1;
  EXPECT_EQ(check_mesh(dup).duplicate_vertices, 1);
  const RepairResult rd = repair_mesh(dup);
  EXPECT_EQ(check_mesh(rd.mesh).duplicate_vertices, 0);
  EXPECT_NE(rd.actions.front().find("merged 1 duplicate"), std::string::npos);
  // A good mesh needs no repair.
  EXPECT_TRUE(repair_mesh(good).actions.empty());
}

// A 10 mm cube centred on the origin with its +z face (two triangles) missing: an open box
// whose hole is the top square, so its 4 boundary edges are the square's sides at z = +5 mm.
TriangleMesh open_box() {
  TriangleMesh m = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : m.triangles) {
    bool top = true;
    for (int k = 0; k < 3; ++k) top = top && m.vertices[t[k]].z() > 0.0;
    if (!top) kept.push_back(t);
  }
  m.triangles = kept;
  return m;
}

// ASCII STL in mm, every facet with its own three corners (as STL stores them).
void write_ascii_stl(const TriangleMesh& m, const fs::path& path) {
  std::ofstream f(path);
  f << "solid t\n";
  for (const auto& t : m.triangles) {
    f << "facet normal 0 0 0\n outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vector3d v = units::m_to_mm(m.vertices[t[k]]);
      f << "  vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    f << " endloop\nendfacet\n";
  }
  f << "endsolid t\n";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `stewie ARGS`, returns its exit status and its stdout + stderr in *out.
int run_stewie(const std::string& args, const fs::path& dir, std::string* out) {
  const fs::path log = dir / "log.txt";
  const int st = std::system((std::string(STEWIE_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
  *out = slurp(log);
  fs::remove(log);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Files in dir, by name.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

TEST(MeshHealth, BoundaryEdgeExamplesAreTheEdgesEndpoints) {
  const MeshHealth h = check_mesh(open_box());
  ASSERT_EQ(h.boundary_edges, 4);
  // Every boundary example is one side of the missing top square: two of its corners, 10 mm
  // apart along x or y, at z = +5 mm, with the midpoint as its point; all four sides appear.
  std::set<std::pair<std::array<long, 3>, std::array<long, 3>>> sides;
  auto key = [](const Vector3d& p) { return std::array<long, 3>{std::lround(p.x() * 1e4), std::lround(p.y() * 1e4), std::lround(p.z() * 1e4)}; };
  int examples = 0;
  for (const auto& f : h.faults) {
    if (f.kind != FaultKind::kBoundaryEdge) continue;
    ++examples;
    ASSERT_TRUE(f.edge.has_value());
    const auto& [a, b] = *f.edge;
    for (const Vector3d& p : {a, b}) {
      EXPECT_NEAR(std::abs(p.x()), 0.005, 1e-15);
      EXPECT_NEAR(std::abs(p.y()), 0.005, 1e-15);
      EXPECT_NEAR(p.z(), 0.005, 1e-15);
    }
    EXPECT_NEAR((a - b).norm(), 0.01, 1e-15);
    EXPECT_NEAR((a - b).cwiseAbs().minCoeff(), 0.0, 1e-15);  // a side, not the diagonal
    EXPECT_LT((f.point - 0.5 * (a + b)).norm(), 1e-15);
    const auto ka = key(a), kb = key(b);
    sides.insert(ka < kb ? std::make_pair(ka, kb) : std::make_pair(kb, ka));
  }
  EXPECT_EQ(examples, 4);
  EXPECT_EQ(sides.size(), 4u);
  // The message keeps its text and names the first example's two endpoints in mm.
  const std::vector<std::string> problems = h.problems();
  ASSERT_EQ(problems.size(), 1u);
  const std::string& line = problems.front();
  EXPECT_EQ(line.rfind("4 boundary edges: the mesh is open (has holes), so it encloses no volume", 0), 0u) << line;
  const FaultLocation& first = *std::find_if(h.faults.begin(), h.faults.end(), [](const FaultLocation& f) { return f.kind == FaultKind::kBoundaryEdge; });
  for (const Vector3d& p : {(*first.edge)[0], (*first.edge)[1]}) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%.3f, %.3f, %.3f]", units::m_to_mm(p.x()), units::m_to_mm(p.y()), units::m_to_mm(p.z()));
    EXPECT_NE(line.find(buf), std::string::npos) << buf << " in: " << line;
  }
  EXPECT_NE(line.find(" mm, of triangle "), std::string::npos) << line;
  EXPECT_EQ(line.find("near"), std::string::npos) << line;  // not a triangle's centroid
}

TEST(MeshHealth, OutwardIsUndefinedUnlessTheMeshEnclosesAVolume) {
  const MeshHealth open = check_mesh(open_box());
  EXPECT_FALSE(open.outward_defined());
  const MeshHealth closed = check_mesh(tessellate(Box{Vector3d(0.01, 0.01, 0.01)}));
  EXPECT_TRUE(closed.outward_defined());
  EXPECT_TRUE(closed.outward);
}

TEST(GeometryCli, RepairOfAnOpenBoxWritesNothingAndExits1) {
  const fs::path dir = temp_dir("cli-repair-open");
  write_ascii_stl(open_box(), dir / "open.stl");
  std::string out;
  // OUT does not exist: it is not created.
  EXPECT_EQ(run_stewie("geometry repair " + (dir / "open.stl").string() + " " + (dir / "out.stl").string(), dir, &out), 1) << out;
  EXPECT_FALSE(fs::exists(dir / "out.stl")) << out;
  EXPECT_NE(out.find("still wrong: 4 boundary edges: the mesh is open"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing written"), std::string::npos) << out;
  EXPECT_EQ(out.find("wrote "), std::string::npos) << out;
  EXPECT_EQ(listing(dir), (std::set<std::string>{"open.stl"}));  // no temporary left either
  // OUT exists: it is left exactly as it was.
  const std::string before = "an earlier, good file\n";
  std::ofstream(dir / "out.stl") << before;
  EXPECT_EQ(run_stewie("geometry repair " + (dir / "open.stl").string() + " " + (dir / "out.stl").string(), dir, &out), 1) << out;
  EXPECT_EQ(slurp(dir / "out.stl"), before);
  EXPECT_EQ(listing(dir), (std::set<std::string>{"open.stl", "out.stl"}));
  fs::remove_all(dir);
}

TEST(GeometryCli, RepairWritesAGoodResultThroughATemporaryFile) {
  const fs::path dir = temp_dir("cli-repair-good");
  TriangleMesh inward = tessellate(Box{Vector3d(0.01, 0.02, 0.03)});
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  write_ascii_stl(inward, dir / "inward.stl");
  std::ofstream(dir / "fixed.stl") << "old\n";
  std::string out;
  // Success: OUT is replaced by the repaired solid and no temporary file is left beside it.
  EXPECT_EQ(run_stewie("geometry repair " + (dir / "inward.stl").string() + " " + (dir / "fixed.stl").string(), dir, &out), 0) << out;
  EXPECT_NE(out.find("wrote "), std::string::npos) << out;
  EXPECT_EQ(listing(dir), (std::set<std::string>{"inward.stl", "fixed.stl"}));
  const CadFile back = read_mesh_file((dir / "fixed.stl").string(), LengthUnit::kMillimetre);
  ASSERT_EQ(back.parts.size(), 1u);
  EXPECT_TRUE(check_mesh(back.parts[0].mesh).is_solid());
  EXPECT_NEAR(polyhedron_unit_properties(back.parts[0].mesh).mass_kg, 6e-6, 1e-12);
  // A failed write (OUT is a directory, so the final rename fails) is an error (exit 2) that
  // leaves the directory as it was and no temporary file.
  fs::create_directories(dir / "taken.stl" / "inside");
  EXPECT_EQ(run_stewie("geometry repair " + (dir / "inward.stl").string() + " " + (dir / "taken.stl").string(), dir, &out), 2) << out;
  EXPECT_TRUE(fs::is_directory(dir / "taken.stl" / "inside"));
  EXPECT_EQ(listing(dir), (std::set<std::string>{"inward.stl", "fixed.stl", "taken.stl"}));
  fs::remove_all(dir);
}

TEST(GeometryCli, InspectSaysOutwardIsNotApplicableToAnOpenMesh) {
  const fs::path dir = temp_dir("cli-inspect-open");
  write_ascii_stl(open_box(), dir / "open.stl");
  write_ascii_stl(tessellate(Box{Vector3d(0.01, 0.01, 0.01)}), dir / "box.stl");
  std::string out;
  EXPECT_EQ(run_stewie("geometry inspect " + (dir / "open.stl").string(), dir, &out), 1) << out;
  EXPECT_NE(out.find("outward not applicable"), std::string::npos) << out;
  EXPECT_EQ(out.find("outward false"), std::string::npos) << out;
  EXPECT_NE(out.find("problem: 4 boundary edges: the mesh is open (has holes), so it encloses no volume (e.g. the edge from ["),
            std::string::npos) << out;
  EXPECT_EQ(run_stewie("geometry inspect " + (dir / "open.stl").string() + " --json", dir, &out), 1) << out;
  const nlohmann::json p = nlohmann::json::parse(out).at("parts").at(0);
  EXPECT_TRUE(p.at("outward").is_null()) << p.dump();
  const nlohmann::json& f = p.at("fault_examples").at(0);
  EXPECT_EQ(f.at("kind"), "boundary_edge");
  ASSERT_EQ(f.at("edge_m").size(), 2u);
  EXPECT_NEAR(f.at("edge_m").at(0).at(2).get<double>(), 0.005, 1e-9);
  EXPECT_NEAR(f.at("edge_m").at(1).at(2).get<double>(), 0.005, 1e-9);
  // A closed box still says true, as a boolean.
  EXPECT_EQ(run_stewie("geometry inspect " + (dir / "box.stl").string(), dir, &out), 0) << out;
  EXPECT_NE(out.find("outward true"), std::string::npos) << out;
  EXPECT_EQ(run_stewie("geometry inspect " + (dir / "box.stl").string() + " --json", dir, &out), 0) << out;
  EXPECT_TRUE(nlohmann::json::parse(out).at("parts").at(0).at("outward").get<bool>());
  fs::remove_all(dir);
}

TEST(GltfExport, RootNodeTurnsTheRobotsZUpIntoGltfsYUp) {
  const TriangleMesh box = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  const nlohmann::json doc = nlohmann::json::parse(gltf_document({{"box", &box, Eigen::Isometry3d::Identity()}}));
  // The scene's one root node holds every part.
  const auto& roots = doc.at("scenes").at(doc.at("scene").get<int>()).at("nodes");
  ASSERT_EQ(roots.size(), 1u);
  const auto& root = doc.at("nodes").at(roots.at(0).get<int>());
  ASSERT_EQ(root.at("children").size(), 1u);
  const auto& r = root.at("rotation");  // glTF order: x, y, z, w
  ASSERT_EQ(r.size(), 4u);
  const Eigen::Quaterniond q(r[3].get<double>(), r[0].get<double>(), r[1].get<double>(), r[2].get<double>());
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  EXPECT_LT((R * Vector3d::UnitZ() - Vector3d::UnitY()).norm(), 1e-12);  // robot up is glTF up
  EXPECT_LT((R * Vector3d::UnitX() - Vector3d::UnitX()).norm(), 1e-12);  // x stays x
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);                               // not mirrored
}

TEST(Clearance, KnownDistancesAndInterference) {
  const double spacing = 0.5e-3;
  ClearanceModel model({tessellate(Box{Vector3d(0.01, 0.01, 0.01)}), tessellate(Box{Vector3d(0.01, 0.01, 0.01)})}, spacing);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  // Face to face, 3 mm apart: exact.
  const ClearanceResult faces = model.distance(0, I, 1, Eigen::Isometry3d(Eigen::Translation3d(0.013, 0.002, 0)));
  EXPECT_FALSE(faces.intersecting);
  EXPECT_NEAR(faces.distance_m, 0.003, 1e-12);
  // Crossed edges: A turned 45 deg about x puts an edge along x on top, at z = 5 sqrt(2) mm;
  // B turned 45 deg about y puts an edge along y at its bottom. With B's centre 2 mm higher than
  // touching, the closest points are the two edges' midpoints (edge interiors, not vertices),
  // 2 mm apart: the samples find it to within spacing / 2, never below.
  const double h = 0.005 * std::sqrt(2.0);
  Eigen::Isometry3d XA = Eigen::Isometry3d::Identity();
  XA.rotate(Eigen::AngleAxisd(kPi / 4, Vector3d::UnitX()));
  Eigen::Isometry3d XB = Eigen::Isometry3d::Identity();
  XB.translate(Vector3d(0, 0, 2 * h + 0.002));
  XB.rotate(Eigen::AngleAxisd(kPi / 4, Vector3d::UnitY()));
  const ClearanceResult edges = model.distance(0, XA, 1, XB);
  EXPECT_FALSE(edges.intersecting);
  EXPECT_GE(edges.distance_m, 0.002 - 1e-12);
  EXPECT_LE(edges.distance_m, 0.002 + spacing / 2);
  // Overlap: exact intersection.
  const ClearanceResult hit = model.distance(0, I, 1, Eigen::Isometry3d(Eigen::Translation3d(0.009, 0, 0)));
  EXPECT_TRUE(hit.intersecting);
  EXPECT_EQ(hit.distance_m, 0.0);
  // A cutoff below the distance leaves it unresolved but never smaller.
  EXPECT_EQ(model.distance(0, I, 1, Eigen::Isometry3d(Eigen::Translation3d(0.013, 0, 0)), 0.001).distance_m, 0.001);
}

// ---------------------------------------------------------------------------------------------
// Declared counts: a header that declares more than its file can hold fails at once, by name.

std::string error_text(const std::function<void()>& f) {
  try {
    f();
  } catch (const CadError& e) {
    return e.what();
  }
  return "(no error)";
}

// The tetrahedron of AsciiStlAndOffReadAsTheSameTetrahedron, as OFF with the given vertex count
// in its header, padded with a comment to exactly `bytes` bytes.
std::string tetrahedron_off(const std::string& vertex_count, std::size_t bytes) {
  std::string s = "OFF\n" + vertex_count + " 4 0\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  if (s.size() + 2 <= bytes) s += "#" + std::string(bytes - s.size() - 2, 'x') + "\n";
  return s;
}

TEST(MeshImport, HeaderCountsBeyondTheFileSizeFailFastNamingTheCounts) {
  const fs::path dir = temp_dir("counts");
  // OFF: 309 bytes declaring 5,000,000 vertices. assimp would allocate for all of them (5 GB
  // and a minute in `geometry inspect`); the check refuses before assimp sees the file.
  const std::string big = tetrahedron_off("5000000", 309);
  ASSERT_EQ(big.size(), 309u);
  std::ofstream(dir / "big.off") << big;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_text([&] { read_mesh_file((dir / "big.off").string(), LengthUnit::kMillimetre); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 5.0);  // a sanity bound, not a benchmark: it takes milliseconds
  EXPECT_NE(e.find("big.off"), std::string::npos) << e;
  EXPECT_NE(e.find("declares 5000000 vertices"), std::string::npos) << e;
  // 309 - 16 header bytes = 293; the 4 faces take at least 8, so at most (293 + 1 - 8) / 6 = 47.
  EXPECT_NE(e.find("can hold at most 47 vertices"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 6 bytes"), std::string::npos) << e;
  // The same file with its true count loads.
  std::ofstream(dir / "good.off") << tetrahedron_off("4", 309);
  const CadFile off = read_mesh_file((dir / "good.off").string(), LengthUnit::kMillimetre);
  ASSERT_EQ(off.parts.size(), 1u);
  EXPECT_NEAR(polyhedron_unit_properties(off.parts[0].mesh).mass_kg, 1e-6 / 6.0, 1e-18);
  // A count past 2^32 that assimp's 32-bit reader would wrap to a small one is refused too.
  std::ofstream(dir / "wrap.off") << tetrahedron_off("4294967300", 309);
  EXPECT_NE(error_text([&] { read_mesh_file((dir / "wrap.off").string(), LengthUnit::kMillimetre); })
                .find("declares 4294967300 vertices"), std::string::npos);

  // Binary STL: exactly 84 + 50 n bytes. Truncated by 20 bytes, with a plain header and with a
  // header that starts with "solid" (as many exporters write, so it is not judged ASCII).
  TriangleMesh box = tessellate(Box{Vector3d(0.01, 0.01, 0.01)});
  for (const std::string name : {"box", "solid box"}) {
    box.name = name;
    write_stl(box, (dir / "full.stl").string(), LengthUnit::kMillimetre);
    const std::string bytes = slurp(dir / "full.stl");
    ASSERT_EQ(bytes.size(), 84u + 50u * 12u);
    EXPECT_EQ(read_mesh_file((dir / "full.stl").string(), LengthUnit::kMillimetre).parts.size(), 1u) << name;
    std::ofstream(dir / "cut.stl", std::ios::binary) << bytes.substr(0, bytes.size() - 20);
    const std::string es = error_text([&] { read_mesh_file((dir / "cut.stl").string(), LengthUnit::kMillimetre); });
    EXPECT_NE(es.find("cut.stl"), std::string::npos) << es;
    EXPECT_NE(es.find("declares 12 triangles, which take 84 + 50 x 12 = 684 bytes, but the file has 664 bytes: room for "
                      "11 whole triangles"), std::string::npos) << name << ": " << es;
  }
  // A count whose 84 + 50 n wraps to the file's size in 32 bits (assimp's own test) is a lie too.
  {
    std::string bytes = slurp(dir / "full.stl").substr(0, 88);
    const std::uint32_t n = 85899346;  // 84 + 50 n = 2^32 + 88
    std::memcpy(bytes.data() + 80, &n, 4);
    std::ofstream(dir / "wrap.stl", std::ios::binary) << bytes;
    const std::string es = error_text([&] { read_mesh_file((dir / "wrap.stl").string(), LengthUnit::kMillimetre); });
    EXPECT_NE(es.find("declares 85899346 triangles"), std::string::npos) << es;
    EXPECT_NE(es.find("the file has 88 bytes"), std::string::npos) << es;
  }

  // PLY: ASCII, its vertex count raised from 8 to 4,000,000 (each ASCII vertex, three numbers,
  // takes at least 6 bytes), and binary, whose vertex takes exactly 12.
  write_ply(box, (dir / "box.ply").string(), LengthUnit::kMillimetre);
  std::string ply = slurp(dir / "box.ply");
  ASSERT_NE(ply.find("element vertex 8\n"), std::string::npos);
  EXPECT_EQ(read_mesh_file((dir / "box.ply").string(), LengthUnit::kMillimetre).parts.size(), 1u);
  std::ofstream(dir / "lie.ply") << std::string(ply).replace(ply.find("element vertex 8\n"), 17, "element vertex 4000000\n");
  const std::string ep = error_text([&] { read_mesh_file((dir / "lie.ply").string(), LengthUnit::kMillimetre); });
  EXPECT_NE(ep.find("lie.ply"), std::string::npos) << ep;
  EXPECT_NE(ep.find("declares 4000000 vertices (element vertex 4000000)"), std::string::npos) << ep;
  EXPECT_NE(ep.find("can hold at most"), std::string::npos) << ep;
  EXPECT_NE(ep.find("an ASCII vertex takes at least 6 bytes"), std::string::npos) << ep;
  {
    // Binary little-endian: the 8 corners as floats, the 12 triangles as uchar 3 + 3 ints.
    std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
                      "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& v : box.vertices)
      for (int k = 0; k < 3; ++k) {
        const float f = static_cast<float>(units::m_to_mm(v[k]));
        bin.append(reinterpret_cast<const char*>(&f), 4);
      }
    for (const auto& t : box.triangles) {
      bin.push_back(3);
      for (int k = 0; k < 3; ++k) bin.append(reinterpret_cast<const char*>(&t[k]), 4);
    }
    std::ofstream(dir / "bin.ply", std::ios::binary) << bin;
    const CadFile good = read_mesh_file((dir / "bin.ply").string(), LengthUnit::kMillimetre);
    ASSERT_EQ(good.parts.size(), 1u);
    EXPECT_NEAR(polyhedron_unit_properties(good.parts[0].mesh).mass_kg, 1e-6, 1e-15);
    std::ofstream(dir / "binlie.ply", std::ios::binary)
        << std::string(bin).replace(bin.find("element vertex 8\n"), 17, "element vertex 5000000\n");
    const std::string eb = error_text([&] { read_mesh_file((dir / "binlie.ply").string(), LengthUnit::kMillimetre); });
    EXPECT_NE(eb.find("declares 5000000 vertices"), std::string::npos) << eb;
    // 8 x 12 + 12 x 13 = 252 bytes of data; the faces need at least 12 (their counts): (252 - 12) / 12 = 20.
    EXPECT_NE(eb.find("the 252 bytes after the header can hold at most 20 (a binary vertex takes at least 12 bytes)"),
              std::string::npos) << eb;
  }
  fs::remove_all(dir);
}

// Inputs the fuzzer (tests/fuzz, docs/fuzzing.md) found to crash, hang or abort inside assimp
// 5.2.5: each is now refused before assimp's failing step, with what is wrong.
TEST(BrokenFiles, MeshesThatCrashedAssimpAreClearErrors) {
  const fs::path findings = fs::path(STEWIE_SOURCE_DIR) / "tests/fuzz/findings";
  const std::pair<const char*, const char*> cases[] = {
      // the header stops inside "element": assimp read past the end of its buffer (SEGV)
      {"assimp-ply-unended-header-segv.ply", "line 8 of the PLY header: expected a line of text (no control characters), found 'elemen???"},
      // "end_header" followed by a vertical tab instead of a line break: the same read past the end
      {"assimp-ply-end-header-vt-segv.ply", "line 6 of the PLY header: expected a line of text (no control characters), found 'end_header???"},
      // NUL bytes after "ply": assimp seeked forever (hang)
      {"assimp-ply-nul-after-magic-hang.ply", "line 1 of the PLY header: expected a line of text (no control characters), found 'ply???"},
      // "element 999...999vertex 4": assimp took the name's digits for the count, 2^32 - 1, and
      // asked for 103 GB at once; the count is checked as assimp reads it
      {"assimp-ply-digit-name-oom.ply", "line 4 of the PLY header, '9999999999999999999999999999999999999999...', declares "
                                        "over 1.8e19 '999999999999999999999999...' elements (assimp reads the count of an "
                                        "element it does not know from its name's digits)"},
      // a binary face with a corner count of 0: assimp's triangulation asserted (abort)
      {"assimp-ply-face-without-corners-abort.ply", "face 0 of mesh 0 has no corners"},
      // an ASCII face line with words in it, then lines assimp reads as a list of 3333333333 corners:
      // it reserved gigabytes for them (a hang, then out of memory)
      {"assimp-ply-huge-list-hang.ply", "PLY element face 3 (of 4) has a list of 333333333333 items, but its line has only 0 numbers after the length"},
      // both faces have a corner count assimp skips (0, then none at all): SEGV on the empty mesh
      {"assimp-off-every-face-skipped-segv.off", "face 1 of the OFF file (line 4 after the header) has 0 corners: expected 1 to 9"},
      // a face line "6" with no indices after it, among faces assimp skips: assimp read on past
      // the line and out of its buffer (SEGV; the CI fuzz smoke's finding after the OFF checks
      // were loosened to let the corpus's invalid.off through)
      {"assimp-off-face-without-its-indices-segv.off", "face 1 of the OFF file (line 5 after the header) has 6 corners but 0 indices"},
      // two faces assimp skips ("0 10 0", "0 0 FF") before a good one ("2 0 0 FF"): its two passes
      // over the faces disagreed and it crashed after reading (SEGV; the CI fuzz smoke's finding),
      // so a face of 0 or over 9 corners is refused wherever it is
      {"assimp-off-skipped-face-segv.off", "face 1 of the OFF file (line 3 after the header) has 0 corners: expected 1 to 9"},
      // "nOFF"'s dimension written as 8888888 and 98 zeros: assimp's strtoul10 wraps it to 0 (10^32
      // is 0 modulo 2^32), takes the next numbers for 404634779 vertices and asked for 4.9 GB
      {"assimp-off-wrapped-dimension-oom.off", "the nOFF header's dimension is past 2^32 (assimp would read it as 0"},
  };
  for (const auto& [file, expected] : cases) {
    const std::string e = error_text([&] { read_mesh_file((findings / file).string(), LengthUnit::kMillimetre); });
    EXPECT_NE(e.find(file), std::string::npos) << e;
    EXPECT_NE(e.find(expected), std::string::npos) << file << ": " << e;
  }
}

// ---------------------------------------------------------------------------------------------
// Real headers assimp reads are not refused: only what would crash assimp or exhaust memory is.

// The tetrahedron as an ASCII PLY, with `extra` header lines after the format line.
std::string tetrahedron_ply(const std::string& extra) {
  return "ply\nformat ascii 1.0\n" + extra +
         "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\n"
         "property list uchar int vertex_indices\nend_header\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n"
         "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
}

TEST(MeshImport, PlyHeaderLinesAssimpIgnoresAreNotRefused) {
  const fs::path dir = temp_dir("ply-header");
  // Blender 2.47 wrote its banner without "comment" (assimp-testmodels PLY/Wuson.ply); other
  // exporters write obj_info, words after a count, or properties of types assimp skips.
  const std::pair<const char*, std::string> cases[] = {
      {"blender247.ply", tetrahedron_ply("Created by Blender3D 247 - www.blender.org, source file: \n")},
      {"obj_info.ply", tetrahedron_ply("obj_info scanner 3\ncomment a comment\n")},
      {"stray_property.ply", tetrahedron_ply("property float before_any_element\n")},
      {"uppercase.ply", "PLY" + tetrahedron_ply("").substr(3)},
  };
  for (const auto& [name, text] : cases) {
    std::ofstream(dir / name) << text;
    std::string e = "(read)";
    double volume = 0;
    try {
      const CadFile f = read_mesh_file((dir / name).string(), LengthUnit::kMillimetre);
      volume = polyhedron_unit_properties(f.parts.at(0).mesh).mass_kg;
    } catch (const CadError& err) {
      e = err.what();
    }
    EXPECT_EQ(e, "(read)") << name;
    EXPECT_NEAR(volume, 1e-6 / 6.0, 1e-18) << name;
  }
  fs::remove_all(dir);
}

// assimp 5.2 reads a comment line between elements as an element whose count is the number after
// "comment" (24 bytes of memory each: "comment 999999999" is 24 GB), and skips a line of data
// for each. Checked against the file's size like any count (here 100000 lines in 59 bytes, small
// enough that the test is harmless without the check).
TEST(MeshImport, PlyCommentThatAssimpCountsAsAnElementIsCheckedAgainstTheFileSize) {
  const fs::path dir = temp_dir("ply-comment-count");
  std::ofstream(dir / "c.ply") << tetrahedron_ply("comment 100000 bottles\n");
  const std::string e = error_text([&] { read_mesh_file((dir / "c.ply").string(), LengthUnit::kMillimetre); });
  EXPECT_NE(e.find("c.ply: line 3 of the PLY header, '100000', declares 100000 '100000' elements (assimp reads the "
                   "count of an element it does not know from its name's digits), but the 59 bytes after the header "
                   "can hold at most 28 (an ASCII '100000' element takes at least 1 byte)"), std::string::npos) << e;
  // A comment whose first word is not a number is an element of none.
  std::ofstream(dir / "ok.ply") << tetrahedron_ply("comment made by hand\n");
  EXPECT_EQ(read_mesh_file((dir / "ok.ply").string(), LengthUnit::kMillimetre).parts.size(), 1u);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Mesh values: a face corner past the vertices, a vertex that is no point.

TEST(MeshValues, AFaceIndexPastTheVerticesIsAnErrorInEveryReader) {
  const fs::path dir = temp_dir("index-range");
  // The tetrahedron with its last face's last corner changed from 3 to 7 (4 vertices).
  std::string off = tetrahedron_off("4", 0);
  off.replace(off.rfind("3 1 2 3"), 7, "3 1 2 7");
  std::ofstream(dir / "t.off") << off;
  std::string ply = tetrahedron_ply("");
  ply.replace(ply.rfind("3 1 2 3"), 7, "3 1 2 7");
  std::ofstream(dir / "t.ply") << ply;
  std::ofstream(dir / "t.obj") << "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 8\n";
  const std::pair<const char*, const char*> cases[] = {
      // assimp's OFF reader takes the index for the last vertex, silently: checked before it
      {"t.off", "t.off: face 4 of the OFF file (line 8 after the header) names vertex 7, but the file declares 4 "
                "vertices (0 to 3)"},
      {"t.ply", "t.ply: face 3 of mesh 0 names vertex 7, but the mesh has 4 vertices"},
      {"t.obj", "t.obj: cannot read the mesh: OBJ: vertex index out of range"},
  };
  for (const auto& [name, expected] : cases) {
    const std::string e = error_text([&] { read_mesh_file((dir / name).string(), LengthUnit::kMillimetre); });
    EXPECT_NE(e.find(expected), std::string::npos) << name << ": " << e;
  }
  // `repair` writes nothing and fails (it wrote the clamped mesh and exited 0).
  std::string out;
  EXPECT_EQ(run_stewie("geometry repair " + (dir / "t.off").string() + " " + (dir / "out.stl").string(), dir, &out), 2) << out;
  EXPECT_NE(out.find("names vertex 7"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out.stl"));
  fs::remove_all(dir);
}

TEST(MeshValues, NanInfAndHugeVerticesAreErrorsNamingTheFileAndTheVertex) {
  const fs::path dir = temp_dir("vertex-values");
  // The tetrahedron with its vertex 2, (0, 10, 0), replaced. assimp reads single precision, so
  // 1e308 arrives as inf; 1e38 mm (1e35 m) and 2e9 mm (2000 km) are past the 1e6 m bound.
  const std::pair<const char*, const char*> values[] = {
      {"nan", "its y coordinate is not a number"},
      {"inf", "its y coordinate is infinite"},
      {"1e308", "its y coordinate is infinite"},
      {"1e38", "its y coordinate is too far out"},
      {"2e9", "its y coordinate is too far out"},
  };
  for (const auto& [value, what] : values) {
    const std::string v = value;
    std::string off = tetrahedron_off("4", 0);
    off.replace(off.find("0 10 0"), 6, "0 " + v + " 0");
    std::ofstream(dir / "t.off") << off;
    std::string ply = tetrahedron_ply("");
    ply.replace(ply.find("0 10 0"), 6, "0 " + v + " 0");
    std::ofstream(dir / "t.ply") << ply;
    std::ofstream(dir / "t.obj") << "v 0 0 0\nv 10 0 0\nv 0 " + v + " 0\nv 0 0 10\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream(dir / "t.stl") << "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 " + v +
                                        " 0\nvertex 10 0 0\nendloop\nendfacet\nendsolid t\n";
    for (const char* name : {"t.off", "t.ply", "t.obj", "t.stl"}) {
      const std::string e = error_text([&] { read_mesh_file((dir / name).string(), LengthUnit::kMillimetre); });
      SCOPED_TRACE(std::string(name) + " with " + v + ": " + e);
      EXPECT_EQ(e.rfind((dir / name).string() + ": vertex ", 0), 0u);
      EXPECT_NE(e.find(what), std::string::npos);
      EXPECT_NE(e.find("expected finite coordinates within 1e+06 m of the origin (1e+09 mm)"), std::string::npos);
      EXPECT_NE(e.find(" of face "), std::string::npos);  // and where the file uses it
    }
    // The PLY's vertices are the file's own: vertex 2, as the file wrote it.
    const std::string e = error_text([&] { read_mesh_file((dir / "t.ply").string(), LengthUnit::kMillimetre); });
    const std::string shown = v == "nan" ? "nan" : v == "inf" || v == "1e308" ? "inf" : v == "1e38" ? "1e+38" : "2e+09";
    EXPECT_NE(e.find("vertex 2 of mesh 0 is (0, " + shown + ", 0) mm"), std::string::npos) << e;
    // The command line says the same, and no CGAL text.
    std::string out;
    EXPECT_EQ(run_stewie("geometry inspect " + (dir / "t.obj").string(), dir, &out), 2) << out;
    EXPECT_NE(out.find("t.obj: vertex "), std::string::npos) << out;
    EXPECT_EQ(out.find("CGAL"), std::string::npos) << out;
  }
  // In metres, 1e6 itself is the last coordinate allowed.
  {
    std::string off = tetrahedron_off("4", 0);
    off.replace(off.find("0 10 0"), 6, "0 1e6 0");
    std::ofstream(dir / "edge.off") << off;
    EXPECT_EQ(read_mesh_file((dir / "edge.off").string(), LengthUnit::kMetre).parts.size(), 1u);
    off.replace(off.find("0 1e6 0"), 7, "0 1.000001e6 0");
    std::ofstream(dir / "past.off") << off;
    EXPECT_NE(error_text([&] { read_mesh_file((dir / "past.off").string(), LengthUnit::kMetre); }).find("too far out"),
              std::string::npos);
  }
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// STEP units: the file's own, and the figures'.

// A box [0, a] x [0, b] x [0, c], in the file's length unit `si_unit` (a STEP SI_UNIT such as
// "$,.METRE." or ".MILLI.,.METRE."), written as a minimal AP214 file by hand: one product.
std::string box_step(double a, double b, double c, const std::string& si_unit) {
  std::ostringstream d;
  int id = 0;
  auto add = [&](const std::string& entity) {
    d << "#" << ++id << " = " << entity << ";\n";
    return "#" + std::to_string(id);
  };
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    std::string s = buf;
    if (s.find_first_of(".eE") == std::string::npos) s += ".";
    return s;
  };
  auto point = [&](double x, double y, double z) { return add("CARTESIAN_POINT('',(" + num(x) + "," + num(y) + "," + num(z) + "))"); };
  auto direction = [&](double x, double y, double z) { return add("DIRECTION('',(" + num(x) + "," + num(y) + "," + num(z) + "))"); };
  std::array<std::array<double, 3>, 8> p;
  for (int i = 0; i < 8; ++i) p[i] = {i & 1 ? a : 0.0, i & 2 ? b : 0.0, i & 4 ? c : 0.0};
  std::array<std::string, 8> vertex;
  for (int i = 0; i < 8; ++i) vertex[i] = add("VERTEX_POINT('',"+ point(p[i][0], p[i][1], p[i][2]) + ")");
  // Faces as corner loops, counter-clockwise seen from outside, with their outward normals.
  const int loops[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const double normals[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
  std::map<std::pair<int, int>, std::string> edges;
  auto edge = [&](int i, int j) {
    const std::pair<int, int> key{std::min(i, j), std::max(i, j)};
    auto it = edges.find(key);
    if (it == edges.end()) {
      const auto& s = p[key.first];
      const auto& e = p[key.second];
      const double dx = e[0] - s[0], dy = e[1] - s[1], dz = e[2] - s[2];
      const double len = std::max({std::abs(dx), std::abs(dy), std::abs(dz)});
      const std::string line = add("LINE(''," + point(s[0], s[1], s[2]) + "," +
                                   add("VECTOR(''," + direction(dx / len, dy / len, dz / len) + "," + num(len) + ")") + ")");
      it = edges.emplace(key, add("EDGE_CURVE(''," + vertex[key.first] + "," + vertex[key.second] + "," + line + ",.T.)")).first;
    }
    return add("ORIENTED_EDGE('',*,*," + it->second + "," + (i < j ? ".T." : ".F.") + ")");
  };
  std::string faces;
  for (int f = 0; f < 6; ++f) {
    std::string oriented;
    for (int k = 0; k < 4; ++k) oriented += (k ? "," : "") + edge(loops[f][k], loops[f][(k + 1) % 4]);
    const std::string bound = add("FACE_OUTER_BOUND(''," + add("EDGE_LOOP('',(" + oriented + "))") + ",.T.)");
    const auto& o = p[loops[f][0]];
    const auto& n = normals[f];
    const std::string axis = add("AXIS2_PLACEMENT_3D(''," + point(o[0], o[1], o[2]) + "," + direction(n[0], n[1], n[2]) + "," +
                                 direction(n[1] != 0 || n[2] != 0 ? 1 : 0, n[0] != 0 ? 1 : 0, 0) + ")");
    faces += (f ? "," : "") + add("ADVANCED_FACE('',(" + bound + ")," + add("PLANE(''," + axis + ")") + ",.T.)");
  }
  const std::string brep = add("MANIFOLD_SOLID_BREP('box'," + add("CLOSED_SHELL('',(" + faces + "))") + ")");
  const std::string length = add("( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(" + si_unit + ") )");
  const std::string angle = add("( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) )");
  const std::string solid = add("( NAMED_UNIT(*) SI_UNIT($,.STERADIAN.) SOLID_ANGLE_UNIT() )");
  const std::string uncertainty = add("UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07)," + length + ",'distance_accuracy_value','')");
  const std::string context = add("( GEOMETRIC_REPRESENTATION_CONTEXT(3) GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((" + uncertainty +
                                  ")) GLOBAL_UNIT_ASSIGNED_CONTEXT((" + length + "," + angle + "," + solid +
                                  ")) REPRESENTATION_CONTEXT('',''))");
  const std::string origin = add("AXIS2_PLACEMENT_3D(''," + point(0, 0, 0) + "," + direction(0, 0, 1) + "," + direction(1, 0, 0) + ")");
  const std::string shape_rep = add("ADVANCED_BREP_SHAPE_REPRESENTATION('',(" + brep + "," + origin + ")," + context + ")");
  const std::string app = add("APPLICATION_CONTEXT('automotive design')");
  add("APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000," + app + ")");
  const std::string product = add("PRODUCT('box','box','',(" + add("PRODUCT_CONTEXT(''," + app + ",'mechanical')") + "))");
  const std::string definition = add("PRODUCT_DEFINITION('design',''," + add("PRODUCT_DEFINITION_FORMATION('',''," + product + ")") + "," +
                                     add("PRODUCT_DEFINITION_CONTEXT('part definition'," + app + ",'design')") + ")");
  add("SHAPE_DEFINITION_REPRESENTATION(" + add("PRODUCT_DEFINITION_SHAPE('',''," + definition + ")") + "," + shape_rep + ")");
  return "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('a box'),'2;1');\nFILE_NAME('box.step','2024-01-01T00:00:00',(''),(''),'','','');\n"
         "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n" + d.str() + "ENDSEC;\nEND-ISO-10303-21;\n";
}

TEST(GeometryCli, InspectNamesTheStepFilesOwnUnitApartFromTheFiguresUnit) {
  const fs::path dir = temp_dir("cli-step-units");
  // The same 10 x 20 x 30 mm box, written in metres and in millimetres.
  std::ofstream(dir / "box_m.step") << box_step(0.01, 0.02, 0.03, "$,.METRE.");
  std::ofstream(dir / "box_mm.step") << box_step(10, 20, 30, ".MILLI.,.METRE.");
  std::string out;
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box_m.step").string(), dir, &out), 0) << out;
  EXPECT_NE(out.find("STEP file, 1 part(s), file units m; figures in mm\n"), std::string::npos) << out;
  EXPECT_EQ(out.find("units mm"), std::string::npos) << out;
  EXPECT_NE(out.find("box [0.000, 0.000, 0.000] .. [10.000, 20.000, 30.000] mm"), std::string::npos) << out;  // converted
  EXPECT_NE(out.find("volume 6000 mm3"), std::string::npos) << out;
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box_m.step").string() + " --json", dir, &out), 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("file_units"), "m");
  EXPECT_EQ(j.at("units"), "m");
  EXPECT_EQ(j.at("units_source"), "file");
  EXPECT_EQ(j.at("figures_units"), "m");  // JSON lengths are SI
  const auto& bb = j.at("parts").at(0).at("bounding_box_m");
  EXPECT_NEAR(bb.at(1).at(0).get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(bb.at(1).at(2).get<double>(), 0.03, 1e-12);
  EXPECT_NEAR(j.at("parts").at(0).at("volume_m3").get<double>(), 6e-6, 1e-15);
  // Millimetres: the same figures, the file's unit says mm.
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box_mm.step").string(), dir, &out), 0) << out;
  EXPECT_NE(out.find("file units mm; figures in mm\n"), std::string::npos) << out;
  EXPECT_NE(out.find("box [0.000, 0.000, 0.000] .. [10.000, 20.000, 30.000] mm"), std::string::npos) << out;
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box_mm.step").string() + " --json", dir, &out), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("file_units"), "mm");
  // The reader says so too.
  const CadFile m = read_step((dir / "box_m.step").string());
  EXPECT_EQ(m.file_unit, "m");
  EXPECT_EQ(m.units, LengthUnit::kMetre);
  EXPECT_TRUE(m.units_from_file);
  // A mesh has no unit of its own: it is read in the caller's.
  write_ascii_stl(tessellate(Box{Vector3d(0.01, 0.01, 0.01)}), dir / "box.stl");
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box.stl").string(), dir, &out), 0) << out;
  EXPECT_NE(out.find("file units none (read as mm, the default); figures in mm\n"), std::string::npos) << out;
  ASSERT_EQ(run_stewie("geometry inspect " + (dir / "box.stl").string() + " --units m --json", dir, &out), 0) << out;
  const nlohmann::json js = nlohmann::json::parse(out);
  EXPECT_TRUE(js.at("file_units").is_null()) << js.dump();
  EXPECT_EQ(js.at("units"), "m");
  EXPECT_EQ(js.at("units_source"), "--units");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stewie::geometry
