// Bad study and robot files: each error names the file, the key path (with its line) and what
// was expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "studies/input/config.h"
#include "studies/input/robot_file.h"
#include "studies/run/run.h"
#include "studies/input/study_file.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

class ConfigErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stewie-config-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // A valid study with one case; `extra` lines are appended to the case.
  std::string study(const std::string& case_body) {
    return write("s.yaml", "study: s\nrobot: stewie\ncases:\n  - name: c1\n    type: quasi_static\n" + case_body);
  }
  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(ConfigErrors, MissingKey) {
  const std::string f = study("    payload_kg: 1\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":4:5: cases[0]: missing the load: give load_factor_g: [x, y, z] (in g) or rocket_accel_g: a"), std::string::npos) << e;
  // A required key proper: every case needs a type.
  const std::string f2 = write("t.yaml", "robot: stewie\ncases:\n  - name: c1\n    payload_kg: 1\n");
  const std::string e2 = error_of([&] { load_study(f2); });
  EXPECT_NE(e2.find("cases[0]: missing required key 'type'"), std::string::npos) << e2;
}

TEST_F(ConfigErrors, WrongType) {
  const std::string f = study("    load_factor_g: [0, 0, heavy]\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":6:27: cases[0].load_factor_g[2]: expected a number, found 'heavy'"), std::string::npos) << e;
  const std::string f2 = study("    load_factor_g: -1\n");
  const std::string e2 = error_of([&] { load_study(f2); });
  EXPECT_NE(e2.find("cases[0].load_factor_g: expected a list of 3 numbers, found '-1'"), std::string::npos) << e2;
}

TEST_F(ConfigErrors, UnknownKeyListsTheKnownOnes) {
  const std::string f = study("    load_factor_g: [0, 0, -1]\n    payload_g: 5\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":7:5: cases[0]: unknown key 'payload_g' (did you mean 'payload_kg'?)"), std::string::npos) << e;
  // Nothing near: the known keys are listed instead.
  const std::string f2 = study("    load_factor_g: [0, 0, -1]\n    colour: red\n");
  const std::string e2 = error_of([&] { load_study(f2); });
  EXPECT_NE(e2.find(":7:5: cases[0]: unknown key 'colour' (expected one of: name, type, load_factor_g, rocket_accel_g, payload_kg"), std::string::npos) << e2;
}

TEST_F(ConfigErrors, OutOfRange) {
  const std::string f = study("    load_factor_g: [0, 0, -1]\n    payload_kg: -2\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":7:17: cases[0].payload_kg: expected a number from 0 to 100, found '-2'"), std::string::npos) << e;
  // 9810 g: m/s^2 typed as g, refused; 150 g runs, with a warning at its line.
  const std::string f2 = study("    load_factor_g: [0, 0, -9810]\n");
  const std::string e2 = error_of([&] { load_study(f2); });
  EXPECT_NE(e2.find("cases[0].load_factor_g: expected load factors within +-1000 g (in g, not m/s^2)"), std::string::npos) << e2;
  const Study s3 = load_study(study("    load_factor_g: [0, 0, -150]\n"));
  ASSERT_EQ(s3.warnings.size(), 1u);
  EXPECT_NE(s3.warnings[0].find(":6:20: cases[0].load_factor_g: a load factor of 150 g: past 100 g"), std::string::npos)
      << s3.warnings[0];
  EXPECT_TRUE(load_study(study("    load_factor_g: [0, 0, -99]\n")).warnings.empty());
}

TEST_F(ConfigErrors, WrongChoiceAndDuplicateName) {
  const std::string f = write("t.yaml", "robot: stewie\ncases:\n  - {name: a, type: quasi_statik, load_factor_g: [0,0,-1]}\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find("cases[0].type: expected one of: quasi_static, clearance_sweep, transient"), std::string::npos) << e;
  EXPECT_NE(e.find("found 'quasi_statik'"), std::string::npos) << e;
  const std::string f2 = write("d.yaml",
                               "robot: stewie\ncases:\n  - {name: a, type: quasi_static, load_factor_g: [0,0,-1]}\n"
                               "  - {name: a, type: quasi_static, load_factor_g: [0,0,-1]}\n");
  const std::string e2 = error_of([&] { load_study(f2); });
  EXPECT_NE(e2.find("cases[1].name: expected a case name not used before"), std::string::npos) << e2;
}

TEST_F(ConfigErrors, PoseGivenTwoWays) {
  const std::string f = study("    load_factor_g: [0, 0, -1]\n    pose: {servo_deg: [0, 0, 0], roll_deg: 3}\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find("cases[0].pose: give either servo_deg or {roll_deg, pitch_deg, heave_mm}, not both"),
            std::string::npos) << e;
}

TEST_F(ConfigErrors, NotYamlAndMissingFile) {
  const std::string f = write("bad.yaml", "cases: [\n  - {name: a\n");
  const std::string e = error_of([&] { load_study(f); });
  EXPECT_NE(e.find(f + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  const std::string e2 = error_of([&] { load_study((dir_ / "nope.yaml").string()); });
  EXPECT_NE(e2.find("nope.yaml: cannot open the YAML file: No such file or directory"), std::string::npos) << e2;
}

TEST_F(ConfigErrors, RobotPathIsRelativeToTheStudyAndItsErrorsNameTheRobotFile) {
  // A copy of the simple-solid reference robot with a bad material and an out-of-range crank.
  std::ifstream in(reference_solids_robot_path());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string bad_material = std::regex_replace(text, std::regex("material: ABS\n"), "material: balsa\n",
                                                      std::regex_constants::format_first_only);
  fs::create_directories(dir_ / "robots");
  const std::string robot = write("robots/r.yaml", bad_material);
  const std::string f = write("s2.yaml", "robot: robots/r.yaml\ncases:\n  - {name: a, type: quasi_static, load_factor_g: [0,0,-1]}\n");
  const std::string e = error_of([&] { run_study(f, nullptr); });
  EXPECT_NE(e.find(robot + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("bodies.plate.parts[0].material: expected a material from the table"), std::string::npos) << e;
  EXPECT_NE(e.find("found 'balsa'"), std::string::npos) << e;

  const std::string bad_crank = std::regex_replace(text, std::regex("crank_length_mm: 15"), "crank_length_mm: -15");
  write("robots/r.yaml", bad_crank);
  const std::string e2 = error_of([&] { load_robot(robot); });
  EXPECT_NE(e2.find("layout.crank_length_mm: expected a number from 1 to 2000, found '-15'"), std::string::npos) << e2;

  const std::string no_servo = std::regex_replace(text, std::regex("stall_torque_kgcm: 2.5"), "stall_torque: 2.5");
  write("robots/r.yaml", no_servo);
  const std::string e3 = error_of([&] { load_robot(robot); });
  EXPECT_NE(e3.find("servo: missing required key 'stall_torque_kgcm'"), std::string::npos) << e3;
}

TEST_F(ConfigErrors, UnreachablePoseIsReportedPerCaseAndTheRestStillRun) {
  const std::string f = write("u.yaml",
                              "robot: stewie\ncases:\n"
                              "  - {name: fine, type: quasi_static, load_factor_g: [0,0,-1]}\n"
                              "  - {name: sky, type: quasi_static, load_factor_g: [0,0,-1], pose: {heave_mm: 40}}\n");
  const StudyReport r = run_study(f, nullptr);
  ASSERT_EQ(r.cases.size(), 2u);
  const loads::Outcome& fine = *r.cases[0];
  const loads::Outcome& sky = *r.cases[1];
  EXPECT_TRUE(fine.ok());
  EXPECT_FALSE(sky.ok());
  EXPECT_NE(sky.error.find("case 'sky': leg1 cannot reach"), std::string::npos) << sky.error;
}

}  // namespace
}  // namespace stewie::studies
