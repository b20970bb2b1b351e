// Issue 17, items 1 and 2: a study's name is a name, never a path, and no run writes outside
// --out or replaces anything that stewie did not write.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/robustness/run_support.h"

namespace stewie::robustness {
namespace {
namespace fs = std::filesystem;

// A folder of the user's, next to --out, that a hostile study name aims at. Its contents must
// survive every try.
struct Victim {
  std::string work, victim;
  std::vector<std::string> before;
  explicit Victim(const std::string& test) : work(fresh_dir(test)), victim(work + "/victim") {
    write_text(victim + "/thesis.tex", "four years of work\n");
    write_text(victim + "/data/run1.csv", "t,x\n0,1\n");
    fs::create_directories(work + "/out");
    before = tree(victim);
  }
  void expect_untouched() const {
    EXPECT_EQ(tree(victim), before);
    EXPECT_FALSE(fs::exists(work + "/out/report.json"));
  }
};

struct BadName {
  const char* label;
  std::string yaml_value;  // as written after `study: `
  const char* message;     // a part of the expected error
};

class StudyNameTest : public ::testing::TestWithParam<BadName> {};

TEST_P(StudyNameTest, RefusedBeforeAnyCaseRunsAndNothingIsTouched) {
  const BadName& p = GetParam();
  const Victim v(std::string("study_name_") + p.label);
  write_text(v.work + "/study.yaml", small_study("study: " + p.yaml_value + "\n"));
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("study.yaml:1:"), std::string::npos) << r.output;  // file:line of the key
  EXPECT_NE(r.output.find("cannot name the output folder"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(p.message), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[1/1]"), std::string::npos) << "a case ran: " << r.output;
  v.expect_untouched();
  EXPECT_TRUE(tree(v.work + "/out").empty()) << "something was written under --out";
  // No control byte reaches the terminal.
  for (const char ch : r.output) EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20 && ch != '\n') << r.output;
}

const std::string k300(300, 'a');
INSTANTIATE_TEST_SUITE_P(
    EveryVariant, StudyNameTest,
    ::testing::Values(BadName{"absolute", "/etc", "path separator"},
                      BadName{"dotdot_slash", "../victim", "path separator"},
                      BadName{"dotdot_out", "../../victim", "path separator"},
                      BadName{"a_slash_b", "a/b", "path separator"},
                      BadName{"backslash", "'a\\b'", "path separator"},
                      BadName{"dot", "'.'", "names a folder"},
                      BadName{"dotdot", "'..'", "names a folder"},
                      BadName{"empty", "''", "is empty"},
                      BadName{"long300", k300, "300 characters"},
                      BadName{"html", "'<script>alert(1)</script>'", "only letters, digits"},
                      BadName{"control_bytes", "\"a\\x1b[31mb\\x07\"", "control character"},
                      BadName{"newline", "\"a\\nb\"", "control character"},
                      BadName{"leading_dash", "-rf", "start with a letter or a digit"}),
    [](const ::testing::TestParamInfo<BadName>& i) { return std::string(i.param.label); });

// The absolute variant names the victim by its real path.
TEST(StudyName, AbsolutePathOfAnExistingFolder) {
  const Victim v("study_name_absolute_real");
  write_text(v.work + "/study.yaml", small_study("study: " + v.victim + "\n"));
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("path separator"), std::string::npos) << r.output;
  v.expect_untouched();
}

// A study file whose own name cannot name a folder gets a message that says to add `study:`.
TEST(StudyName, FileStemThatCannotNameAFolder) {
  const std::string work = fresh_dir("study_name_stem");
  write_text(work + "/my study.yaml", small_study(""));
  const Result r = run_stewie({"run", "my study.yaml", "--out", "out"}, work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("`study: NAME`"), std::string::npos) << r.output;
}

// A good name at the boundary runs, and its report carries the marker.
TEST(StudyName, LongestNameRunsAndIsMarked) {
  const std::string work = fresh_dir("study_name_longest");
  const std::string name(100, 'b');
  write_text(work + "/study.yaml", small_study("study: " + name + "\n"));
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(work + "/out/" + name + "/.stewie-report"));
  EXPECT_TRUE(fs::exists(work + "/out/" + name + "/report.json"));
  // Nothing but the report folder is left under --out (no lock, no temporary folder).
  EXPECT_EQ(tree(work + "/out").front(), name);
}

// DIR/<study> that stewie did not write is never replaced: a user's folder, a file, a symbolic
// link to a folder elsewhere. Each is refused before any case runs, and left as it was.
TEST(ReportDestination, NeverReplacesWhatStewieDidNotWrite) {
  const Victim v("destination_foreign");
  // 1. A user's folder named like the study, inside --out.
  write_text(v.work + "/out/mine/notes.txt", "keep me\n");
  write_text(v.work + "/study.yaml", small_study("study: mine\n"));
  Result r = run_stewie({"run", "study.yaml", "--out", "out"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stewie did not write"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[1/1]"), std::string::npos) << "a case ran: " << r.output;
  EXPECT_EQ(tree(v.work + "/out/mine"), std::vector<std::string>{"notes.txt"});
  // 2. A symbolic link to the victim.
  fs::create_directory_symlink(v.victim, v.work + "/out/linked");
  write_text(v.work + "/study.yaml", small_study("study: linked\n"));
  r = run_stewie({"run", "study.yaml", "--out", "out"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("symbolic link"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_symlink(v.work + "/out/linked"));
  // 3. A plain file.
  write_text(v.work + "/out/afile", "x\n");
  write_text(v.work + "/study.yaml", small_study("study: afile\n"));
  r = run_stewie({"run", "study.yaml", "--out", "out"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is not a folder"), std::string::npos) << r.output;
  // 4. --out that is a file.
  r = run_stewie({"run", "study.yaml", "--out", "out/afile"}, v.work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("exists and is not a folder"), std::string::npos) << r.output;
  v.expect_untouched();
}

// A report that stewie wrote is replaced, whole, by the next run.
TEST(ReportDestination, ReplacesItsOwnReport) {
  const std::string work = fresh_dir("destination_own");
  write_text(work + "/study.yaml", small_study("study: again\n"));
  ASSERT_EQ(run_stewie({"run", "study.yaml", "--out", "out"}, work).exit_code, 0);
  write_text(work + "/out/again/stale.txt", "from the first run\n");
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(work + "/out/again/stale.txt"));
  EXPECT_TRUE(fs::exists(work + "/out/again/report.json"));
}

// Two studies of one run with one name would overwrite each other: refused before either runs.
TEST(ReportDestination, TwoStudiesOfOneName) {
  const std::string work = fresh_dir("destination_twins");
  write_text(work + "/a.yaml", small_study("study: same\n"));
  write_text(work + "/b.yaml", small_study("study: same\n"));
  const Result r = run_stewie({"run", "a.yaml", "b.yaml", "--out", "out"}, work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("has the name of"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work + "/out/same"));
}

// Case names obey the same rule (they name files).
TEST(CaseName, SameRuleAsTheStudy) {
  const std::string work = fresh_dir("case_name_rule");
  for (const std::string& bad : std::vector<std::string>{"../x", "a/b", "'..'", k300}) {
    write_text(work + "/study.yaml", small_study("study: ok\n", bad));
    const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("cases[0].name"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(work + "/out/ok"));
}

// Case names that collided with each other's files or the study's: a transient named `joints`
// (joints.csv is the study's), modal cases `m` and `m-modes` (m's modes file was m-modes.csv).
// Each case's files live in cases/<case>/, so every file is whole and its own.
TEST(CaseName, NamesThatCollidedKeepEveryFile) {
  const std::string work = fresh_dir("case_name_collide");
  write_text(work + "/study.yaml",
             "study: collide\nrobot: stewie\ncases:\n"
             "  - {name: q, type: quasi_static, load_factor_g: [0, 0, -1]}\n"
             "  - {name: joints, type: transient, duration_s: 0.05, load_factor_g: [0, 0, -2]}\n"
             "  - {name: m, type: modal, load_factor_g: [0, 0, -1], count: 3}\n"
             "  - {name: m-modes, type: modal, load_factor_g: [0, 0, -2], count: 4}\n");
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string d = work + "/out/collide/";
  for (const char* f : {"joints.csv", "servos.csv", "cases/joints/samples.csv", "cases/m/modes.csv", "cases/m/modes.gltf",
                        "cases/m-modes/modes.csv", "cases/m-modes/modes.gltf"}) {
    EXPECT_TRUE(fs::exists(d + f)) << f;
  }
  // The study's joints.csv is the quasi-static table, not the transient's samples.
  std::ifstream joints(d + "joints.csv");
  std::string header;
  std::getline(joints, header);
  EXPECT_EQ(header.rfind("case,", 0), 0u) << header;
  // Each modal case's own modes: 3 and 4 rows.
  auto rows = [](const std::string& p) {
    std::ifstream in(p);
    int n = 0;
    for (std::string l; std::getline(in, l);) n += !l.empty();
    return n - 1;
  };
  EXPECT_EQ(rows(d + "cases/m/modes.csv"), 3);
  EXPECT_EQ(rows(d + "cases/m-modes/modes.csv"), 4);
}

}  // namespace
}  // namespace stewie::robustness
