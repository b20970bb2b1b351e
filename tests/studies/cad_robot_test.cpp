// The reference robot through the CAD path: its STEP matches the generator, its study agrees in
// kind with the simple-solid robot, its clearance matches a hand calculation, and a user's bad
// CAD gets a clear error.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>

#include "dynamics/robot_builder.h"
#include "geometry/cad_import.h"
#include "geometry/units.h"
#include "loads/statics/clearance_sweep.h"
#include "loads/statics/quasi_static.h"
#include "geometry/mesh_export.h"
#include "geometry/shapes.h"
#include "studies/input/config.h"
#include "studies/cli/geometry_commands.h"
#include "studies/cli/starter_files.h"
#include "studies/input/robot_file.h"
#include "studies/run/run.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("stewie-" + tag + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReferenceCad, CommittedStepMatchesTheGenerator) {
  // Regenerate from the parametric robot and compare every product with the committed file.
  const fs::path dir = temp_dir("regen");
  make_reference_cad(reference_solids_robot_path(), dir.string());
  const auto fresh = geometry::read_step((dir / "stewie.step").string());
  const auto committed = geometry::read_step(std::string(STEWIE_SOURCE_DIR) + "/studies/robots/cad/stewie.step");
  ASSERT_EQ(fresh.parts.size(), committed.parts.size());
  for (std::size_t i = 0; i < fresh.parts.size(); ++i) {
    EXPECT_EQ(fresh.parts[i].name, committed.parts[i].name);
    const auto& a = *fresh.parts[i].exact_unit_properties;
    const auto& b = *committed.parts[i].exact_unit_properties;
    EXPECT_NEAR(a.mass_kg, b.mass_kg, 1e-9 * b.mass_kg) << fresh.parts[i].name;
    EXPECT_LT((a.p_BoBcm_B - b.p_BoBcm_B).norm(), 1e-9) << fresh.parts[i].name;
  }
  // And every instance where the generator places it (issue 22: the placements were wrong).
  const auto fresh_instances = geometry::read_step_instances((dir / "stewie.step").string());
  const auto committed_instances = geometry::read_step_instances(std::string(STEWIE_SOURCE_DIR) + "/studies/robots/cad/stewie.step");
  ASSERT_EQ(fresh_instances.size(), committed_instances.size());
  for (std::size_t i = 0; i < fresh_instances.size(); ++i) {
    EXPECT_EQ(fresh_instances[i].product, committed_instances[i].product);
    EXPECT_LT((fresh_instances[i].X_WP.matrix() - committed_instances[i].X_WP.matrix()).norm(), 1e-9) << i;
  }
  for (const char* f : {"top_plate.stl", "link1.obj", "link2.ply"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  fs::remove_all(dir);
}

// Issue 22: the STEP that write_robot_step() makes of `written` at each pose, read back with
// OpenCASCADE's XDE reader (each instance's location applied), against the parts `shown` places
// at the same pose. Each instance's product (named product_of(part)) has its mesh placed by the
// STEP and by the model: their vertex centroids and their bounding boxes agree to 1e-6 m (the
// meshes are the same file's, so the two agree to round-off, ~1e-15 m; a product placed from
// its shape's centre instead, the bug, is off by 2 to 32 mm). With `centred`, the product's
// exact B-rep centroid (OpenCASCADE's volume properties) placed by the STEP is also the
// model's part centre, where a centred shape has it (1e-6 m: only round-off remains).
void expect_step_where_the_model_places_the_parts(const dynamics::Robot& written, const dynamics::Robot& shown,
                                                  const std::vector<std::array<double, 3>>& poses_deg_deg_mm,
                                                  const std::function<std::string(const std::string&)>& product_of,
                                                  bool centred, const fs::path& dir) {
  const dynamics::Kinematics kin_written(written), kin_shown(shown);
  auto centroid_and_box = [](const geometry::TriangleMesh& m, const Eigen::Isometry3d& X) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
    for (const auto& v : m.vertices) {
      const Eigen::Vector3d w = X * v;
      c += w;
      lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
    }
    return std::array<Eigen::Vector3d, 3>{c / static_cast<double>(m.vertices.size()), lo, hi};
  };
  for (const auto& [roll_deg, pitch_deg, heave_mm] : poses_deg_deg_mm) {
    SCOPED_TRACE(fmt::format("roll {} deg, pitch {} deg, heave {} mm", roll_deg, pitch_deg, heave_mm));
    const double roll = units::deg_to_rad(roll_deg), pitch = units::deg_to_rad(pitch_deg), heave = units::mm_to_m(heave_mm);
    const auto pose_written = kin_written.inverse(roll, pitch, heave), pose_shown = kin_shown.inverse(roll, pitch, heave);
    ASSERT_TRUE(pose_written.ok && pose_shown.ok) << pose_written.error << pose_shown.error;
    const std::string step = (dir / "robot.step").string();
    write_robot_step(written, pose_written.config, step);
    const auto instances = geometry::read_step_instances(step);
    const auto products = geometry::read_step(step);
    const auto model = dynamics::place_parts(shown, kin_shown.body_poses(pose_shown.config));
    ASSERT_EQ(instances.size(), model.size());
    for (std::size_t i = 0; i < model.size(); ++i) {
      ASSERT_EQ(instances[i].product, product_of(model[i].part->name)) << i;
      const geometry::CadPart* product = nullptr;
      for (const auto& p : products.parts)
        if (p.name == instances[i].product) product = &p;
      ASSERT_TRUE(product && product->exact_unit_properties) << instances[i].product;
      const auto in_step = centroid_and_box(product->mesh, instances[i].X_WP);
      const auto in_model = centroid_and_box(product->mesh, model[i].X_BS);
      EXPECT_LT((in_step[0] - in_model[0]).norm(), 1e-6) << model[i].name << ": vertex centroid";
      EXPECT_LT((in_step[1] - in_model[1]).norm() + (in_step[2] - in_model[2]).norm(), 1e-6) << model[i].name << ": box";
      if (centred) {
        const Eigen::Vector3d centroid_W = instances[i].X_WP * product->exact_unit_properties->p_BoBcm_B;
        EXPECT_LT((centroid_W - model[i].X_BS.translation()).norm(), 1e-6) << model[i].name << ": exact centroid";
      }
    }
  }
}

// STEWIE: the STEP is written from the solids robot (stewie-solids.yaml), whose centred shapes
// the writer maps to the reference products' own frames; the model is the CAD robot
// (stewie.yaml), whose parts are these products placed by the robot file.
TEST(ReferenceCad, StepInstancesSitWhereTheModelPlacesTheParts) {
  const fs::path dir = temp_dir("placement");
  expect_step_where_the_model_places_the_parts(
      load_robot(reference_solids_robot_path()), load_robot(reference_robot_path()), {{0, 0, 0}, {6, -4, 2}, {-5, 7, -3}},
      [](const std::string& part) { return part.rfind("servo", 0) == 0 ? std::string("servo") : part; }, false, dir);
  fs::remove_all(dir);
}

// A robot of the user's own (`stewie init robot`): its parts are written as their own shapes,
// one product per part name, centred on their frames.
TEST(ReferenceCad, AStarterRobotsStepInstancesSitWhereTheModelPlacesTheParts) {
  const fs::path dir = temp_dir("starter-step");
  ASSERT_EQ(write_starter_file("robot", (dir / "robot.yaml").string()), 0);
  const dynamics::Robot robot = load_robot((dir / "robot.yaml").string());
  expect_step_where_the_model_places_the_parts(robot, robot, {{0, 0, 0}, {5, -3, 2}, {-4, 6, -2}},
                                               [](const std::string& part) { return part; }, true, dir);
  fs::remove_all(dir);
}

TEST(ReferenceCad, StudyOnCadBodiesAgreesInKindWithSimpleSolids) {
  const fs::path dir = temp_dir("kind");
  std::string study = slurp(fs::path(STEWIE_SOURCE_DIR) / "studies/examples/altair-loads.yaml");
  study = study.substr(0, study.find("  # Forward dynamics"));  // the quasi-static cases only
  std::ofstream(dir / "cad.yaml") << std::regex_replace(study, std::regex("robot: stewie\n"), "robot: " + reference_robot_path() + "\n");
  std::ofstream(dir / "solids.yaml") << std::regex_replace(study, std::regex("robot: stewie\n"), "robot: " + reference_solids_robot_path() + "\n");
  const StudyReport cad = run_study((dir / "cad.yaml").string(), nullptr);
  const StudyReport solids = run_study((dir / "solids.yaml").string(), nullptr);
  ASSERT_EQ(cad.cases.size(), solids.cases.size());
  EXPECT_NEAR(cad.moving_mass_kg, solids.moving_mass_kg, 1e-15);  // masses are the paper's in both
  for (std::size_t i = 0; i < cad.cases.size(); ++i) {
    const auto& a = dynamic_cast<const loads::QuasiStaticOutcome&>(*cad.cases[i]);
    const auto& b = dynamic_cast<const loads::QuasiStaticOutcome&>(*solids.cases[i]);
    ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
    EXPECT_EQ(a.pass(), b.pass()) << a.input.name;
    double largest = 0.0;
    for (int s = 0; s < 3; ++s) largest = std::max(largest, std::abs(b.servos[s].torque_Nm));
    for (int s = 0; s < 3; ++s) {
      // Statics sees only masses and centres of mass; the CAD crank's hub moves its centre of
      // mass 0.6 mm toward the servo axis (and 0.4 mm along it). At n g that changes a torque
      // by about m_crank n g 0.6 mm, under 1 % of the case's largest torque; 5 % bounds it.
      EXPECT_NEAR(a.servos[s].torque_Nm, b.servos[s].torque_Nm, 0.05 * largest + 1e-9) << a.input.name << " servo " << s;
    }
    // The legs' resultant on the plate is the plate's and payload's load: masses only. (Its split
    // along and across the plate normal follows the pose, which a compliant case deflects.)
    const double ra = std::hypot(a.capacity.applied_N, a.capacity.lateral_N), rb = std::hypot(b.capacity.applied_N, b.capacity.lateral_N);
    EXPECT_NEAR(ra, rb, 1e-9 * rb + 1e-12);
  }
  fs::remove_all(dir);
}

TEST(ReferenceCad, HomeClearanceMatchesTheHandCalculation) {
  // At home each rod is vertical under its 6 mm socket hole; the rod end (r 2.5 mm) sits 4 mm
  // below the plate's underside, so its rim is sqrt(0.5^2 + 4^2) = 4.031 mm from the hole's edge.
  const fs::path dir = temp_dir("clear");
  std::ofstream(dir / "s.yaml") << "robot: " << reference_robot_path()
                                << "\ncases:\n  - {name: home, type: clearance_sweep, roll_deg: [0, 0, 1], pitch_deg: [0, 0, 1], heave_mm: [0, 0, 1]}\n";
  const StudyReport r = run_study((dir / "s.yaml").string(), nullptr);
  const auto& c = dynamic_cast<const loads::ClearanceOutcome&>(*r.cases[0]);
  ASSERT_TRUE(c.ok()) << c.error;
  const double hand = units::mm_to_m(std::sqrt(0.5 * 0.5 + 4.0 * 4.0));
  // Facets of the 1 um tessellation are inside the true surfaces by at most 1 um each; the
  // sampled distance is at most spacing / 2 = 0.25 mm above the true one.
  EXPECT_GE(c.min_clearance_m, hand - 2e-6);
  EXPECT_LE(c.min_clearance_m, hand + loads::ClearanceChecker::kSampleSpacing_m / 2);
  EXPECT_NE(c.part_a.find("top_plate"), std::string::npos);
  EXPECT_NE(c.part_b.find("rod.link2"), std::string::npos);
  EXPECT_TRUE(c.pass());
  fs::remove_all(dir);
}

TEST(ReferenceCad, InterferenceFailsTheCase) {
  // The solids robot, built again in C++ with its balls raised into the plate (2 mm below its
  // top instead of 8) and the rod-plate pair checked.
  const dynamics::Robot solids = load_robot(reference_solids_robot_path());
  dynamics::RadialLayout raised = solids.layout;
  raised.ball_below_plate_m = 0.002;
  const dynamics::Robot robot = dynamics::RobotBuilder(solids)
                                    .layout(raised)
                                    .clearance_ignore({"base/crank", "crank/rod", "rod.ball_joint/plate"})
                                    .build();
  const dynamics::Plant plant(robot);
  loads::ClearanceSweepCase sweep;
  sweep.name = "sweep";
  sweep.roll_rad = {units::deg_to_rad(-5.0), units::deg_to_rad(5.0), 3};
  const loads::RunContext context(plant, nullptr);
  const auto outcome = loads::ClearanceSweepAnalysis(sweep).run(context);
  const auto& c = dynamic_cast<const loads::ClearanceOutcome&>(*outcome);
  ASSERT_TRUE(c.ok()) << c.error;
  EXPECT_TRUE(c.interference);
  EXPECT_EQ(c.min_clearance_m, 0.0);
  EXPECT_FALSE(c.pass());
}

// A robot file whose plate is a user's mesh file.
std::string robot_with_plate_mesh(const fs::path& dir, const std::string& mesh_spec) {
  std::string robot = slurp(reference_solids_robot_path());
  robot = std::regex_replace(robot, std::regex(R"(shape: \{cylinder: \{radius_mm: 42.5, length_mm: 4, axis: z\}\}   # ASSUMPTION: 85 mm disc)"),
                             "shape: {mesh: " + mesh_spec + "}");
  const fs::path p = dir / "robot.yaml";
  std::ofstream(p) << robot;
  return p.string();
}

TEST(UserCad, MeshPartsGiveTheirVolumeOrAClearError) {
  const fs::path dir = temp_dir("usercad");
  geometry::TriangleMesh disc = geometry::tessellate(geometry::Cylinder{0.0425, 0.004, 2}, 96);
  geometry::write_stl(disc, (dir / "plate.stl").string(), geometry::LengthUnit::kMillimetre);
  // Good: the mesh is read in mm and the declared 53 g keeps the mass.
  const dynamics::Robot good = load_robot(robot_with_plate_mesh(dir, "{file: plate.stl, units: mm}"));
  EXPECT_NEAR(geometry::body_mass_properties(good.plate).mass_kg, 0.053, 1e-15);
  // Wrong units: the same file said to be in metres is 85 m across.
  std::string e = error_of([&] { load_robot(robot_with_plate_mesh(dir, "{file: plate.stl, units: m}")); });
  EXPECT_NE(e.find("wrong units?"), std::string::npos) << e;
  EXPECT_NE(e.find("bodies.plate.parts[0].shape.mesh.file"), std::string::npos) << e;
  // Open: one triangle removed.
  disc.triangles.pop_back();
  geometry::write_stl(disc, (dir / "open.stl").string(), geometry::LengthUnit::kMillimetre);
  e = error_of([&] { load_robot(robot_with_plate_mesh(dir, "{file: open.stl}")); });
  EXPECT_NE(e.find("cannot give a volume or inertia"), std::string::npos) << e;
  EXPECT_NE(e.find("boundary edges: the mesh is open"), std::string::npos) << e;
  EXPECT_NE(e.find("robot.yaml:"), std::string::npos) << e;
  // Missing file, and a STEP product that is not there.
  e = error_of([&] { load_robot(robot_with_plate_mesh(dir, "{file: nope.stl}")); });
  EXPECT_NE(e.find("nope.stl: cannot open the mesh file: No such file or directory"), std::string::npos) << e;
  std::string robot = slurp(reference_robot_path());
  robot = std::regex_replace(robot, std::regex("product: top_plate"), "product: lid");
  robot = std::regex_replace(robot, std::regex("file: cad/"), "file: " + std::string(STEWIE_SOURCE_DIR) + "/studies/robots/cad/");
  std::ofstream(dir / "r2.yaml") << robot;
  e = error_of([&] { load_robot((dir / "r2.yaml").string()); });
  EXPECT_NE(e.find("shape.step.product: expected a part in"), std::string::npos) << e;
  EXPECT_NE(e.find("top_plate"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(UserCad, InspectJsonAndExitCodes) {
  const fs::path dir = temp_dir("inspect");
  geometry::TriangleMesh box = geometry::tessellate(geometry::Box{Eigen::Vector3d(0.01, 0.02, 0.03)});
  geometry::write_obj(box, (dir / "box.obj").string(), geometry::LengthUnit::kMillimetre);
  box.triangles.pop_back();
  geometry::write_ply(box, (dir / "open.ply").string(), geometry::LengthUnit::kMillimetre);
  std::ofstream(dir / "junk.step") << "ISO-10303-21;\nHEADER;\n";
  auto run = [&](const std::string& args, std::string* out) {
    const fs::path log = dir / "log.txt";
    const int st = std::system((std::string(STEWIE_BINARY) + " geometry inspect " + args + " > " + log.string() + " 2>&1").c_str());
    *out = slurp(log);
    return WEXITSTATUS(st);
  };
  std::string out;
  ASSERT_EQ(run((dir / "box.obj").string() + " --json", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("units"), "mm");
  const auto& p = j.at("parts").at(0);
  EXPECT_EQ(p.at("triangles"), 12);
  EXPECT_TRUE(p.at("closed").get<bool>());
  EXPECT_TRUE(p.at("outward").get<bool>());
  EXPECT_EQ(p.at("self_intersections"), 0);
  EXPECT_NEAR(p.at("volume_m3").get<double>(), 6e-6, 1e-18);
  EXPECT_EQ(p.at("inertia_per_density_m5").size(), 3u);
  EXPECT_EQ(run((dir / "box.obj").string() + " --units m --json", &out), 0);
  EXPECT_EQ(nlohmann::json::parse(out).at("units_source"), "--units");
  EXPECT_EQ(run((dir / "open.ply").string() + " --json", &out), 1);
  EXPECT_TRUE(nlohmann::json::parse(out).at("parts").at(0).at("volume_m3").is_null());
  EXPECT_EQ(run((dir / "junk.step").string(), &out), 2);
  EXPECT_NE(out.find("junk.step"), std::string::npos) << out;
  ASSERT_FALSE(nlohmann::json::parse((run((dir / "open.ply").string() + " --json", &out), out))
                   .at("parts").at(0).at("fault_examples").empty());
  // Repair: an inward-facing box is turned outward and written; an open one stays broken.
  geometry::TriangleMesh inward = geometry::tessellate(geometry::Box{Eigen::Vector3d(0.01, 0.02, 0.03)});
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  geometry::write_obj(inward, (dir / "inward.obj").string(), geometry::LengthUnit::kMillimetre);
  auto repair = [&](const std::string& args, std::string* o) {
    const fs::path log = dir / "log.txt";
    const int st = std::system((std::string(STEWIE_BINARY) + " geometry repair " + args + " > " + log.string() + " 2>&1").c_str());
    *o = slurp(log);
    return WEXITSTATUS(st);
  };
  EXPECT_EQ(repair((dir / "inward.obj").string() + " " + (dir / "fixed.stl").string(), &out), 0) << out;
  EXPECT_NE(out.find("repaired: reversed every triangle so the surface faces outward"), std::string::npos) << out;
  EXPECT_EQ(run((dir / "fixed.stl").string() + " --json", &out), 0);
  EXPECT_TRUE(nlohmann::json::parse(out).at("parts").at(0).at("outward").get<bool>());
  EXPECT_EQ(repair((dir / "open.ply").string() + " " + (dir / "still.stl").string(), &out), 1) << out;
  EXPECT_NE(out.find("still wrong: 3 boundary edges"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stewie::studies
