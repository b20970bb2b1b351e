// Issue 16, item 4: units and plausibility on every key. A length, position or mass typed in
// the wrong unit is an error naming the likely unit; a value that merely looks unusual is a
// warning, in the report and the run's log.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "studies/input/config.h"
#include "studies/input/robot_file.h"
#include "studies/input/study_file.h"
#include "tests/robustness/run_support.h"

namespace stewie::robustness {
namespace {
namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

std::string reference_robot_text() {
  std::ifstream in(std::string(STEWIE_SOURCE_DIR) + "/studies/robots/stewie.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  // CAD paths made absolute, so the copy reads from anywhere.
  return std::regex_replace(ss.str(), std::regex("file: cad/"), std::string("file: ") + STEWIE_SOURCE_DIR + "/studies/robots/cad/");
}

std::string payload_study(const std::string& payload) {
  return "study: s\nrobot: stewie\ncases:\n  - name: tall\n    type: quasi_static\n    load_factor_g: [8, 0, -1]\n"
         "    payload: " + payload + "\n";
}

// The reproduction: a payload's centre of mass 40 mm up, typed in metres, ran and
// flipped a margin from -0.62 to +0.47. Now it is refused, naming metres.
TEST(Units, PayloadCentreOfMassInMetres) {
  const std::string work = fresh_dir("units_com");
  write_text(work + "/s.yaml", payload_study("{mass_kg: 1.2, com_mm: [0, 0, 0.04]}"));
  const std::string e = error_of([&] { studies::load_study(work + "/s.yaml"); });
  EXPECT_NE(e.find("s.yaml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("payload.com_mm: [0, 0, 0.04] mm is within 1 mm of the plate point: is it in metres?"), std::string::npos) << e;
  EXPECT_NE(e.find("written [0, 0, 40]"), std::string::npos) << e;
  // The same in mm reads, and so does a payload at the plate point.
  write_text(work + "/s.yaml", payload_study("{mass_kg: 1.2, com_mm: [0, 0, 40]}"));
  EXPECT_EQ(error_of([&] { studies::load_study(work + "/s.yaml"); }), "(no error)");
  write_text(work + "/s.yaml", payload_study("{mass_kg: 1.2, com_mm: [0, 0, 0]}"));
  EXPECT_EQ(error_of([&] { studies::load_study(work + "/s.yaml"); }), "(no error)");
}

// Robot file: a part placed in metres, an IMU mounted in metres, a part mass in kg.
TEST(Units, RobotFilePositionsAndMasses) {
  const std::string work = fresh_dir("units_robot");
  const std::string ref = reference_robot_text();
  auto load_with = [&](const std::string& from, const std::string& to) {
    const std::size_t at = ref.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    std::string text = ref;
    text.replace(at, from.size(), to);
    write_text(work + "/robot.yaml", text);
    return error_of([&] { studies::load_robot(work + "/robot.yaml"); });
  };
  // The ball joint 64 mm along the rod, typed as 0.064.
  std::string e = load_with("position_mm: [64, 0, 0]", "position_mm: [0.064, 0, 0]");
  EXPECT_NE(e.find("bodies.rod.parts[1].position_mm: [0.064, 0, 0] mm is less than 1 mm from the origin"), std::string::npos) << e;
  EXPECT_NE(e.find("is it in metres?"), std::string::npos) << e;
  // The plate IMU 20 mm off centre, typed in metres.
  e = load_with("plate: {position_mm: [20, 10, 3]}", "plate: {position_mm: [0.02, 0.01, 0.003]}");
  EXPECT_NE(e.find("imus.plate.position_mm: [0.02, 0.01, 0.003] mm"), std::string::npos) << e;
  // The plate's 53 g typed as 0.053 (kg in a g key): a thousand times off its shape.
  e = load_with("mass_g: 53", "mass_g: 0.053");
  EXPECT_NE(e.find("bodies.plate.parts[0].mass_g: 0.053 g, but the shape in ABS weighs"), std::string::npos) << e;
  EXPECT_NE(e.find("(the mass in kg in a g key?)"), std::string::npos) << e;
  // The reference itself reads (with its own warnings, none of them errors).
  write_text(work + "/robot.yaml", ref);
  EXPECT_EQ(error_of([&] { studies::load_robot(work + "/robot.yaml"); }), "(no error)");
}

// Issue 22: `stewie describe` flags a part whose shape weighs more than 10 % off its declared
// mass (CHECK), unless the robot file's mass_note says why; a noted part is shown with its note
// and not warned about on loading. The base plate's shape weighs 87.86 g: declared 80 g it is
// 9.8 % off (not flagged), declared 79 g 11.2 % (flagged).
TEST(Units, MassReconciliationFlagsAPartMoreThanTenPercentOffUnlessNoted) {
  const std::string work = fresh_dir("units_mass_flag");
  const std::string ref = reference_robot_text();
  auto describe = [&](const std::string& text) {
    write_text(work + "/robot.yaml", text);
    const Result r = run_stewie({"describe", "--robot", "robot.yaml"}, work, 120.0);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.output;
  };
  auto row = [](const std::string& out, const std::string& part) {
    const std::size_t at = out.find("  " + part + " ");
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  // The reference: every part past 10 % has its note, so nothing is marked.
  std::string out = describe(ref);
  EXPECT_NE(row(out, "plate.top_plate").find("note 1"), std::string::npos) << out;
  EXPECT_NE(out.find("note 1: plate.top_plate: PAPER: 53 g is the paper's top plate"), std::string::npos) << out;
  EXPECT_EQ(out.find("CHECK "), std::string::npos) << out;
  EXPECT_EQ(out.find("marked CHECK"), std::string::npos) << out;
  // The plate's note removed: it is marked, and the count says so.
  std::string text = std::regex_replace(ref, std::regex("\n *mass_note: \"PAPER: 53 g[^\n]*"), "");
  out = describe(text);
  EXPECT_NE(row(out, "plate.top_plate").find("CHECK"), std::string::npos) << out;
  EXPECT_NE(out.find("1 part(s) marked CHECK"), std::string::npos) << out;
  // The crank's note removed: its 3.1x warns again.
  auto warnings = [&](const std::string& t) {
    write_text(work + "/robot.yaml", t);
    std::string all;
    for (const auto& w : studies::load_robot(work + "/robot.yaml").warnings) all += w + "\n";
    return all;
  };
  EXPECT_EQ(warnings(ref).find("times what the shape weighs"), std::string::npos) << warnings(ref);
  text = std::regex_replace(ref, std::regex("\n *mass_note: \"PAPER: 13 g[^\n]*"), "");
  EXPECT_NE(warnings(text).find("bodies.crank.parts[0].mass_g: 13 g is 3.1 times what the shape weighs"), std::string::npos)
      << warnings(text);
  // Either side of 10 %, on a part without a note.
  out = describe(std::regex_replace(ref, std::regex("mass_g: 85\\b"), "mass_g: 80"));
  EXPECT_NE(row(out, "base.base_plate").find("+9.8 %"), std::string::npos) << out;
  EXPECT_EQ(row(out, "base.base_plate").find("CHECK"), std::string::npos) << out;
  out = describe(std::regex_replace(ref, std::regex("mass_g: 85\\b"), "mass_g: 79"));
  EXPECT_NE(row(out, "base.base_plate").find("+11.2 %"), std::string::npos) << out;
  EXPECT_NE(row(out, "base.base_plate").find("CHECK"), std::string::npos) << out;
}

// Warnings: they run, and say so in the log and the report.
TEST(Units, UnusualValuesWarnInTheLogAndTheReport) {
  const std::string work = fresh_dir("units_warnings");
  write_text(work + "/s.yaml",
             "study: w\nrobot: stewie\ncases:\n  - {name: hard, type: quasi_static, load_factor_g: [0, 0, -150]}\n"
             "  - name: loud\n    type: random_vibration\n    direction: [0, 0, 1]\n    psd: [[20, 5], [2000, 5]]\n");
  const Result r = run_stewie({"run", "s.yaml", "--out", "out"}, work, 120.0);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: s.yaml:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a load factor of 150 g: past 100 g"), std::string::npos) << r.output;
  // sqrt(5 g^2/Hz x 1980 Hz) = 99.5 Grms.
  EXPECT_NE(r.output.find("99.5 Grms of input: past 50 Grms"), std::string::npos) << r.output;
  std::ifstream in(work + "/out/w/report.json");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("past 50 Grms"), std::string::npos);
  std::ifstream md(work + "/out/w/report.md");
  std::stringstream sm;
  sm << md.rdbuf();
  EXPECT_NE(sm.str().find("**Warnings**"), std::string::npos);
}

}  // namespace
}  // namespace stewie::robustness
