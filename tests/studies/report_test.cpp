// The report contract: field names other tools read, atomic writing, and the CLI's exit codes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "studies/run/run.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

// The reference study's statics, clearance and a transient (the whole reference report is the
// golden test's): a few seconds in each test's process, where the reference study takes 20.
const std::string kStudy = std::string(STEWIE_SOURCE_DIR) + "/tests/studies/report/contract.yaml";

TEST(Report, JsonHasTheContractFields) {
  const StudyReport report = run_study(kStudy, nullptr);
  const nlohmann::json j = report_json(report);
  EXPECT_EQ(j.at("schema"), "stewie-report/1");
  EXPECT_EQ(j.at("study"), "report-contract");
  EXPECT_EQ(j.at("robot").at("dof"), 3);
  EXPECT_NEAR(j.at("robot").at("moving_mass_kg").get<double>(), 0.113, 1e-12);
  ASSERT_GE(j.at("cases").size(), 5u);
  int quasi_static = 0, clearance = 0, transient = 0;
  for (const auto& c : j.at("cases")) {
    ASSERT_TRUE(c.at("ok").get<bool>()) << c.dump();
    for (const char* k : {"name", "type", "verdict", "governing", "pass"}) EXPECT_TRUE(c.contains(k)) << k;
    if (c.at("type") == "clearance_sweep") {
      ++clearance;
      for (const char* k : {"min_clearance_m", "pair", "interference", "poses_checked"}) EXPECT_TRUE(c.at("clearance").contains(k)) << k;
      EXPECT_TRUE(c.at("pass").is_boolean());
      continue;
    }
    if (c.at("type") == "modal" || c.at("type") == "sine_sweep" || c.at("type") == "random_vibration") continue;  // vibration_study_test
    if (c.at("type") == "flight" || c.at("type") == "tuning") continue;  // flight_study_test
    if (c.at("type") == "envelope") continue;                                // loads/envelope_test
    if (c.at("type") == "transient") {
      ++transient;
      for (const char* k : {"pose", "servos"}) EXPECT_TRUE(c.at("final").contains(k)) << k;
      for (const char* k : {"name", "angle_rad", "torque_Nm", "gear_torque_Nm"})
        EXPECT_TRUE(c.at("final").at("servos")[0].contains(k)) << k;
      for (const char* k : {"name", "torque_Nm", "gear_torque_Nm", "gear_margin"})
        EXPECT_TRUE(c.at("peak").at("servos")[0].contains(k)) << k;
      for (const char* k : {"name", "force_N"}) EXPECT_TRUE(c.at("peak").at("joints")[0].contains(k)) << k;
      EXPECT_TRUE(c.at("samples_csv").is_string());
      continue;
    }
    ++quasi_static;
    EXPECT_EQ(c.at("type"), "quasi_static");
    for (const char* k : {"load_factor_g", "payload_kg", "plate_force_N"}) EXPECT_TRUE(c.at("inputs").contains(k));
    for (const char* k : {"servo_angles_rad", "plate_origin_m", "plate_rpy_rad"}) EXPECT_EQ(c.at("pose").at(k).size(), 3u);
    ASSERT_EQ(c.at("joints").size(), 9u);
    for (const auto& jt : c.at("joints")) {
      for (const char* k : {"name", "kind", "parent", "child", "point_m", "force_N", "moment_Nm"}) EXPECT_TRUE(jt.contains(k)) << k;
      EXPECT_EQ(jt.contains("axis"), jt.at("kind") == "revolute");
    }
    EXPECT_EQ(c.at("joints")[0].at("name"), "leg1.servo");
    EXPECT_EQ(c.at("joints")[1].at("name"), "leg1.elbow");
    EXPECT_EQ(c.at("joints")[2].at("name"), "leg1.ball");
    EXPECT_EQ(c.at("joints")[2].at("child"), "plate");
    ASSERT_EQ(c.at("servos").size(), 3u);
    for (const char* k : {"name", "torque_Nm", "stall_torque_Nm", "margin", "gear_torque_Nm", "gear_strength_Nm", "gear_margin"})
      EXPECT_TRUE(c.at("servos")[0].contains(k)) << k;
    // At rest the gears carry exactly the motor's torque.
    for (const auto& s : c.at("servos")) EXPECT_EQ(s.at("gear_torque_Nm"), s.at("torque_Nm"));
    for (const char* k : {"allowable_N", "applied_N", "margin"}) EXPECT_TRUE(c.at("capacity").contains(k));
    EXPECT_TRUE(c.at("pass").is_boolean());
  }
  EXPECT_GE(quasi_static, 5);
  EXPECT_GE(clearance, 1);
  EXPECT_GE(transient, 1);
}

// report.md has every table report.html has (issue 16, item 6): links, servo shafts, joint
// checks and joints, for every quasi-static case that has them.
TEST(Report, MarkdownHasEveryTableOfTheHtml) {
  const StudyReport report = run_study(kStudy, nullptr);
  const std::string md = report_markdown(report), html = report_html(report);
  for (const auto& [h, m] : std::vector<std::pair<std::string, std::string>>{
           {"<th>link</th>", "| link |"}, {"<th>servo shaft</th>", "| servo shaft |"}, {"<th>joint</th><th>check</th>", "| joint | check |"},
           {"<th>joint</th><th>force [x, y, z] (N)</th>", "| joint | force [x, y, z] (N) |"}}) {
    std::size_t nh = 0, nm = 0;
    for (std::size_t at = html.find(h); at != std::string::npos; at = html.find(h, at + 1)) ++nh;
    for (std::size_t at = md.find(m); at != std::string::npos; at = md.find(m, at + 1)) ++nm;
    EXPECT_GT(nh, 0u) << h;
    EXPECT_EQ(nm, nh) << m << " appears " << nm << " times in report.md, " << h << " " << nh << " times in report.html";
  }
}

TEST(Report, WritesEveryFileAtOnceAndLeavesNoTemporaries) {
  const StudyReport report = run_study(kStudy, nullptr);
  const fs::path out = fs::temp_directory_path() / ("stewie-report-test-" + std::to_string(::getpid()));
  // An earlier report of stewie's (it has the marker), with a file this one does not write.
  fs::create_directories(out / "report-contract");
  std::ofstream(out / "report-contract" / kReportMarker) << "stewie-report/1\n";
  std::ofstream(out / "report-contract" / "stale.txt") << "from an earlier run";
  const std::string dir = write_report(report, out.string());
  for (const char* f : {"report.json", "report.md", "report.html", "joints.csv", "servos.csv"}) EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(dir) / "stale.txt"));  // the old directory was replaced whole
  int entries = 0;
  for (const auto& e : fs::directory_iterator(out)) entries += e.path().filename().string()[0] == '.' ? 100 : 1;
  EXPECT_EQ(entries, 1);  // no temporary directory left behind
  std::ifstream csv(fs::path(dir) / "joints.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  int qs = 0;
  for (const auto& c : report.cases) qs += c->type == "quasi_static" ? 1 : 0;
  EXPECT_EQ(lines, 1 + 9 * qs);
  fs::remove_all(out);
}

int run_cli(const std::string& args, std::string* output) {
  const fs::path log = fs::temp_directory_path() / ("stewie-cli-" + std::to_string(::getpid()) + ".log");
  const int status = std::system((std::string(STEWIE_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  output->assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(log);
  return WEXITSTATUS(status);
}

TEST(Cli, BadInputExitsTwoWithTheReasonAndWritesNoReport) {
  const fs::path dir = fs::temp_directory_path() / ("stewie-cli-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << "robot: stewie\ncases:\n  - {name: a, type: quasi_static}\n";
  std::string out;
  EXPECT_EQ(run_cli("run " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string(), &out), 2);
  EXPECT_NE(out.find("cases[0]: missing the load: give load_factor_g"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "bad"));
  fs::remove_all(dir);
}

TEST(Cli, StrictExitsOneWhenACaseFails) {
  const fs::path dir = fs::temp_directory_path() / ("stewie-cli-strict-" + std::to_string(::getpid()));
  std::string out;
  EXPECT_EQ(run_cli("run " + kStudy + " --out " + dir.string(), &out), 0) << out;
  EXPECT_EQ(run_cli("run " + kStudy + " --strict --out " + dir.string(), &out), 1) << out;
  EXPECT_NE(out.find("report-contract: FAIL"), std::string::npos) << out;
  EXPECT_EQ(run_cli("describe", &out), 0);
  EXPECT_NE(out.find("mobility: 3 DoF"), std::string::npos) << out;
  EXPECT_NE(out.find("gruebler_kutzbach: 3 DoF"), std::string::npos) << out;
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Two runs writing the same folder at once leave one whole report: never a mix, never a
// missing file, never a temporary or a lock file behind.

std::map<std::string, std::string> directory_contents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    files[e.path().filename().string()].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return files;
}

TEST(Report, ConcurrentWritersOfOneFolderLeaveOneWholeReport) {
  const fs::path dir = fs::temp_directory_path() / ("stewie-report-race-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Two runs of one study (same name, so the same folder), told apart in every file they write:
  // a marker in the description (report.md, report.html), the study file (report.json) and the
  // payload (report.json, joints.csv, servos.csv).
  for (const char* run : {"A", "B"}) {
    std::ofstream(dir / (std::string("race-") + run + ".yaml"))
        << "study: race\ndescription: written by run " << run << "\nrobot: stewie\ncases:\n"
        << "  - {name: pad, type: quasi_static, load_factor_g: [0, 0, -1], payload_kg: " << (run[0] == 'A' ? "0.1" : "0.7")
        << "}\n  - {name: boost, type: quasi_static, load_factor_g: [0, 0, -6], payload_kg: " << (run[0] == 'A' ? "0.2" : "0.5")
        << "}\n";
  }
  const StudyReport a = run_study((dir / "race-A.yaml").string(), nullptr);
  const StudyReport b = run_study((dir / "race-B.yaml").string(), nullptr);
  // Each run's files, written alone.
  const auto expected_a = directory_contents(write_report(a, (dir / "alone-A").string()));
  const auto expected_b = directory_contents(write_report(b, (dir / "alone-B").string()));
  ASSERT_EQ(expected_a.size(), expected_b.size());
  for (const char* f : {"report.json", "report.md", "report.html", "joints.csv", "servos.csv"}) {
    ASSERT_TRUE(expected_a.count(f)) << f;
    EXPECT_NE(expected_a.at(f), expected_b.at(f)) << f << " does not tell the runs apart";
  }
  const fs::path out = dir / "out";
  const int rounds = 60;
  for (int round = 0; round < rounds; ++round) {
    std::string errors[2];
    std::atomic<int> ready{0};
    auto writer = [&](const StudyReport& r, std::string* error) {
      ++ready;
      while (ready.load() < 2) {
      }
      try {
        write_report(r, out.string());
      } catch (const std::exception& e) {
        *error = e.what();
      }
    };
    std::thread ta(writer, std::cref(a), &errors[0]), tb(writer, std::cref(b), &errors[1]);
    ta.join();
    tb.join();
    ASSERT_EQ(errors[0], "") << "round " << round;
    ASSERT_EQ(errors[1], "") << "round " << round;
    // Exactly one directory (no temporary, no old copy, no lock file left), holding every file
    // of one run and nothing else.
    std::set<std::string> entries;
    for (const auto& e : fs::directory_iterator(out)) entries.insert(e.path().filename().string());
    ASSERT_EQ(entries, std::set<std::string>{"race"}) << "round " << round;
    const auto got = directory_contents(out / "race");
    const bool is_a = got == expected_a, is_b = got == expected_b;
    if (!is_a && !is_b) {
      std::string which;
      for (const auto& [name, text] : got) {
        which += " " + name + (expected_a.count(name) && text == expected_a.at(name) ? ":A"
                               : expected_b.count(name) && text == expected_b.at(name) ? ":B" : ":?");
      }
      FAIL() << "round " << round << ": a mixed or partial report:" << which;
    }
    const nlohmann::json j = nlohmann::json::parse(got.at("report.json"));  // parses, and names its own run
    EXPECT_EQ(j.at("study_file").get<std::string>().find(is_a ? "race-A.yaml" : "race-B.yaml") != std::string::npos, true);
    EXPECT_NE(got.at("report.md").find(is_a ? "written by run A" : "written by run B"), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stewie::studies
