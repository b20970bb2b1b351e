// The file schema and what a new user meets: the generated reference, misspelt, duplicate and
// missing keys, lengths in the wrong unit, exit codes, the starter files, and a team's own
// robot from `stewie init` checked against a hand calculation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "geometry/mass_properties.h"
#include "geometry/units.h"
#include "studies/input/config.h"
#include "studies/report/report.h"
#include "studies/input/robot_file.h"
#include "studies/run/run.h"
#include "studies/input/schema.h"
#include "studies/cli/reference_doc.h"
#include "studies/cli/starter_files.h"
#include "studies/input/study_file.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

class Schema : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stewie-schema-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  // The starter robot with one line replaced.
  std::string robot_with(const std::string& from, const std::string& to, const std::string& name = "r.yaml") {
    std::string text = starter_text("robot");
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write(name, text);
  }
  int cli(const std::string& args, std::string* output = nullptr) {
    const fs::path log = dir_ / "cli.log";
    const int st = std::system(("cd " + dir_.string() + " && " + STEWIE_BINARY + " " + args + " > " + log.string() + " 2>&1").c_str());
    if (output) {
      std::ifstream in(log);
      std::stringstream ss;
      ss << in.rdbuf();
      *output = ss.str();
    }
    return WEXITSTATUS(st);
  }
  fs::path dir_;
};

TEST_F(Schema, TheCommittedReferenceIsTheOneTheSchemaGives) {
  std::ifstream in(std::string(STEWIE_SOURCE_DIR) + "/docs/reference.md");
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_TRUE(ss.str() == reference_markdown()) << "docs/reference.md is stale: regenerate it with "
                                                   "`stewie reference --out docs/reference.md`";
  // Every case type and every robot mapping is in it.
  const std::string md = reference_markdown();
  for (const char* k : {"quasi_static", "clearance_sweep", "transient", "modal", "sine_sweep", "random_vibration", "flight", "tuning"}) {
    EXPECT_NE(md.find(std::string("## Cases of `type: ") + k + "`"), std::string::npos) << k;
  }
  for (const MapSpec* m : robot_file_schema()) EXPECT_NE(md.find("### `" + m->name + "`"), std::string::npos) << m->name;
  EXPECT_NE(md.find("`crank_length_mm` | **required** | number | mm | 1 to 2000"), std::string::npos);
}

TEST_F(Schema, AReaderThatDriftsFromItsSchemaIsCaught) {
  // The schema is checked against the reader each time a key is read: a key the schema does
  // not declare, and a number whose range or default differs, are programming errors.
  const std::string f = write("x.yaml", "a_mm: 3\n");
  const MapSpec spec{"x", "", {number("a_mm", "mm", 0.0, 10.0, 1.0, ""), number("b_mm", "mm", 0.0, 10.0, 1.0, "")}};
  {
    const ConfigNode n = ConfigNode::load_file(f);
    n.expect(spec);
    EXPECT_EQ(n.number_in("a_mm", 0.0, 10.0, 1.0), 3.0);
    EXPECT_EQ(n.number_in("b_mm", 0.0, 10.0, 1.0), 1.0);
    EXPECT_THROW(n.number("c_mm", 0.0), std::logic_error);            // not declared
    EXPECT_THROW(n.number_in("b_mm", 0.0, 10.0, 2.0), std::logic_error);  // another default
    EXPECT_THROW(n.number_in("a_mm", 0.0, 20.0), std::logic_error);       // another range
  }
}

TEST_F(Schema, TheNearestKeyIsTheMisspeltOne) {
  const std::vector<std::string> layout = {"leg_azimuth_deg", "servo_axis_radius_mm", "ball_radius_mm", "crank_length_mm", "rod_length_mm"};
  EXPECT_EQ(nearest_key("crank_length_m", layout), "crank_length_mm");  // another unit suffix
  EXPECT_EQ(nearest_key("rod_lenght_mm", layout), "rod_length_mm");     // letters swapped
  EXPECT_EQ(nearest_key("load_factr_g", {"load_factor_g", "payload_kg", "pose"}), "load_factor_g");
  EXPECT_EQ(nearest_key("payload_g", {"load_factor_g", "payload_kg", "pose"}), "payload_kg");
  EXPECT_EQ(nearest_key("colour", layout), "");  // nothing near: no suggestion
}

TEST_F(Schema, MisspeltMissingAndDuplicateKeysAreAllNamed) {
  // crank_length_m for crank_length_mm: both the unknown key (with the suggestion) and the
  // missing one, in one message.
  std::string f = robot_with("crank_length_mm: 25 ", "crank_length_m: 25  ");
  std::string e = error_of([&] { load_robot(f); });
  EXPECT_NE(e.find("layout: unknown key 'crank_length_m' (did you mean 'crank_length_mm'?)"), std::string::npos) << e;
  EXPECT_NE(e.find("layout: missing required key 'crank_length_mm' ('crank_length_m' is given: a misspelling?)"), std::string::npos) << e;
  // Three required keys missing: all three at once.
  std::string text = starter_text("robot");
  for (const char* k : {"  crank_length_mm: 25", "  rod_length_mm: 90", "  ball_radius_mm: 75"}) {
    const auto at = text.find(k);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string(k).size(), "  # removed");
  }
  f = write("missing.yaml", text);
  e = error_of([&] { load_robot(f); });
  EXPECT_NE(e.find("layout: 3 problems:"), std::string::npos) << e;
  for (const char* k : {"ball_radius_mm", "crank_length_mm", "rod_length_mm"}) {
    EXPECT_NE(e.find(std::string("missing required key '") + k + "'"), std::string::npos) << k << "\n" << e;
  }
  // A key given twice names both lines.
  f = write("dup.yaml", "robot: stewie\ncases:\n  - name: a\n    type: quasi_static\n    payload_kg: 1\n    load_factor_g: [0, 0, -1]\n"
                        "    payload_kg: 2\n");
  e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":7:5: cases[0]: the key 'payload_kg' is given twice (first on line 5, again on line 7)"), std::string::npos) << e;
  // In a study: the misspelt case key.
  f = write("typo.yaml", "robot: stewie\ncases:\n  - {name: a, type: quasi_static, load_factr_g: [0, 0, -1]}\n");
  e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find("unknown key 'load_factr_g' (did you mean 'load_factor_g'?)"), std::string::npos) << e;
}

TEST_F(Schema, RocketAccelerationIsTheLoadFactorLessOneG) {
  // "12 g of boost" is ambiguous; rocket_accel_g: 11 is the rocket accelerating at 11 g, an
  // apparent load of 12 g: the same case as load_factor_g: [0, 0, -12].
  const std::string f = write("accel.yaml", "robot: stewie\ncases:\n"
                                            "  - {name: a, type: quasi_static, rocket_accel_g: 11, payload_kg: 0.612}\n"
                                            "  - {name: b, type: quasi_static, load_factor_g: [0, 0, -12], payload_kg: 0.612}\n");
  const nlohmann::json j = report_json(run_study(f, nullptr));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(j.at("cases")[0].at("servos")[i].at("torque_Nm").get<double>(), j.at("cases")[1].at("servos")[i].at("torque_Nm").get<double>());
  }
  EXPECT_NEAR(j.at("cases")[0].at("inputs").at("load_factor_g")[2].get<double>(), -12.0, 1e-12);
  const std::string both = write("both.yaml", "robot: stewie\ncases:\n  - {name: a, type: quasi_static, rocket_accel_g: 11, load_factor_g: [0, 0, -12]}\n");
  std::string e = error_of([&] { load_study(both); });
  EXPECT_NE(e.find("cases[0].rocket_accel_g: give either load_factor_g or rocket_accel_g, not both"), std::string::npos) << e;
  const std::string none = write("none.yaml", "robot: stewie\ncases:\n  - {name: a, type: quasi_static, payload_kg: 1}\n");
  e = error_of([&] { load_study(none); });
  EXPECT_NE(e.find("cases[0]: missing the load: give load_factor_g"), std::string::npos) << e;
}

TEST_F(Schema, LengthsInTheWrongUnitAreAnErrorThatNamesTheUnit) {
  // Metres in the _mm keys: a 0.025 mm crank is no design.
  std::string f = robot_with("crank_length_mm: 25 ", "crank_length_mm: 0.025");
  std::string e = error_of([&] { load_robot(f); });
  EXPECT_NE(e.find("layout.crank_length_mm: 0.025 mm is not a real design: is it in metres?"), std::string::npos) << e;
  // A plausible number that cannot belong to its parts: a 90 mm rod typed as 0.09 m would be
  // caught above; 3.5 (inches) against 90 mm of rod parts is caught against the parts.
  f = robot_with("rod_length_mm: 90 ", "rod_length_mm: 3.54");
  e = error_of([&] { load_robot(f); });
  EXPECT_NE(e.find("layout.rod_length_mm: 3.54 mm, but bodies.rod's parts are"), std::string::npos) << e;
  EXPECT_NE(e.find("the layout in inches?"), std::string::npos) << e;
  // Parts in metres (a mesh exported in m read as mm) against a layout in mm.
  f = robot_with("shape: {cylinder: {radius_mm: 75, length_mm: 5, axis: z}}", "shape: {cylinder: {radius_mm: 0.075, length_mm: 0.005, axis: z}}");
  e = error_of([&] { load_robot(f); });
  EXPECT_NE(e.find("layout.ball_radius_mm: 75 mm, but bodies.plate's parts are 0.15 mm wide"), std::string::npos) << e;
  EXPECT_NE(e.find("the parts in metres read as mm"), std::string::npos) << e;
  // The shipped robots pass (their parts fit their layouts).
  EXPECT_NO_THROW(load_robot(reference_robot_path()));
  EXPECT_NO_THROW(load_robot(reference_solids_robot_path()));
}

TEST_F(Schema, EveryBadCommandLineExitsTwoAndHelpListsEveryCommand) {
  std::string out;
  EXPECT_EQ(cli("run no-such-study.yaml", &out), 2) << out;
  EXPECT_NE(out.find("no-such-study.yaml"), std::string::npos) << out;
  EXPECT_EQ(cli("geometry export-gltf --pose 10 0", &out), 2) << out;
  EXPECT_EQ(cli("no-such-command", &out), 2) << out;
  EXPECT_EQ(cli("run --no-such-option", &out), 2) << out;
  EXPECT_EQ(cli("geometry inspect", &out), 2) << out;                // a missing argument
  EXPECT_EQ(cli("geometry inspect x.stl --units furlong", &out), 2) << out;
  EXPECT_EQ(cli("init robot", &out), 2) << out;
  EXPECT_EQ(cli("test", &out), 2) << out;                            // the wrapper's
  EXPECT_NE(out.find("./stewie test"), std::string::npos) << out;
  EXPECT_EQ(cli("--help", &out), 0);
  for (const char* c : {"run", "describe", "geometry", "export-firmware-params", "reference", "init", "test", "bench", "firmware"}) {
    EXPECT_NE(out.find(std::string("\n  ") + c + " "), std::string::npos) << c << "\n" << out;
  }
  EXPECT_EQ(cli("run --help", &out), 0);
  EXPECT_EQ(out.find("REQUIRED"), std::string::npos) << out;  // the study file is optional (the reference)
  EXPECT_EQ(cli("--version", &out), 0);
}

TEST_F(Schema, StarterFilesRunAsTheyAreAndAreNeverOverwritten) {
  std::string out;
  ASSERT_EQ(cli("init robot my-robot.yaml", &out), 0) << out;
  ASSERT_EQ(cli("init study my-study.yaml --robot my-robot.yaml", &out), 0) << out;
  EXPECT_EQ(cli("init robot my-robot.yaml", &out), 2) << out;
  EXPECT_NE(out.find("the file exists; it is not overwritten"), std::string::npos) << out;
  ASSERT_EQ(cli("run my-study.yaml --out out", &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "my-study" / "report.json"));
  // The study template on the reference robot runs too.
  ASSERT_EQ(cli("init study ref-study.yaml", &out), 0) << out;
  EXPECT_NO_THROW(load_study((dir_ / "ref-study.yaml").string()));
}

TEST_F(Schema, TheStarterRobotHasNoRatingSoNoCapacityCheckAndTheReportSaysSo) {
  // `stewie init robot` writes no placeholder rating: a made-up number would govern a team's
  // verdict. Its cases report the plate load, null for the rating's fields and a note.
  const std::string robot_path = write("robot.yaml", starter_text("robot"));
  EXPECT_FALSE(load_robot(robot_path).capacity_N.has_value());
  const std::string study = write("s.yaml", "robot: robot.yaml\ncases:\n  - {name: pad, type: quasi_static, load_factor_g: [0, 0, -1], payload_kg: 0.5}\n");
  const StudyReport report = run_study(study, nullptr);
  const nlohmann::json c = report_json(report).at("cases")[0];
  ASSERT_TRUE(c.at("ok").get<bool>()) << c.dump();
  const nlohmann::json& cap = c.at("capacity");
  EXPECT_FALSE(cap.at("rated").get<bool>());
  for (const char* k : {"allowable_N", "margin", "basis", "includes_factor_of_safety"}) EXPECT_TRUE(cap.at(k).is_null()) << k;
  EXPECT_NE(cap.at("note").get<std::string>().find("no rated capacity"), std::string::npos) << cap.dump();
  EXPECT_GT(cap.at("applied_N").get<double>(), 0.0);  // the plate load is still reported
  EXPECT_TRUE(cap.at("model_limited_N").is_number());
  EXPECT_NE(c.at("governing").at("check"), "capacity");
  EXPECT_NE(report_markdown(report).find("No rated capacity"), std::string::npos);
  // With a rating, the check is back.
  const std::string rated = robot_with("# No rated capacity here:", "capacity_kgf: 5.0\n# No rated capacity here:");
  EXPECT_EQ(load_robot(rated).capacity_N, units::kgf_to_N(5.0));
  // Both ways at once is an error naming the key.
  const std::string both = robot_with("# No rated capacity here:",
                                      "capacity_kgf: 5.0\ncapacity: {rated_kgf: 5, basis: whole_robot}\n# No rated capacity here:",
                                      "both.yaml");
  const std::string e = error_of([&] { load_robot(both); });
  EXPECT_NE(e.find("capacity"), std::string::npos) << e;
  EXPECT_NE(e.find("not both"), std::string::npos) << e;
}

TEST_F(Schema, ATeamsOwnRobotMatchesAHandCalculation) {
  // The starter robot is a team's own 3-RRS from simple solids: MG996R servos, 25 mm cranks,
  // 90 mm rods, a 150 mm aluminium plate, a 2 kg payload. At home each crank is horizontal and
  // each rod vertical (ball radius = servo radius + crank), so under a symmetric load factor n
  // along -z each rod carries a third of the plate and payload plus its own weight straight
  // down onto the elbow, and each servo holds
  //   tau = L_c n g (m_plate+payload / 3 + m_rod) + n g m_crank x_crank_cm.
  // The model solves the closed-loop statics with Simbody; the two agree to round-off.
  const std::string robot_path = write("robot.yaml", starter_text("robot"));
  const std::string study = write("s.yaml", "robot: robot.yaml\ncases:\n  - {name: boost, type: quasi_static, load_factor_g: [0, 0, -12], payload_kg: 2.0}\n");
  const dynamics::Robot robot = load_robot(robot_path);
  const auto plate = geometry::body_mass_properties(robot.plate);
  const auto rod = geometry::body_mass_properties(robot.rod);
  const auto crank = geometry::body_mass_properties(robot.crank);
  const double n_g = 12.0 * units::kStandardGravity_mps2, L = 0.025;
  const double hand_Nm = L * n_g * ((plate.mass_kg + 2.0) / 3.0 + rod.mass_kg) + n_g * crank.mass_kg * crank.p_BoBcm_B.x();
  const nlohmann::json j = report_json(run_study(study, nullptr));
  const nlohmann::json& c = j.at("cases")[0];
  ASSERT_TRUE(c.at("ok").get<bool>()) << c.dump();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.at("servos")[i].at("torque_Nm").get<double>(), hand_Nm, 1e-9 * hand_Nm) << i;
  EXPECT_NEAR(hand_Nm, 2.2450, 5e-4);  // the README's worked example quotes it
  // The MG996R's 9.4 kg-cm against it with the factor of safety 1.5.
  const double stall_Nm = units::kgcm_to_Nm(9.4);
  EXPECT_NEAR(c.at("servos")[0].at("margin").get<double>(), stall_Nm / (1.5 * hand_Nm) - 1.0, 1e-9);
}

}  // namespace
}  // namespace stewie::studies
