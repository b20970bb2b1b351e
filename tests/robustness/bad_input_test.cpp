// Issue 17, items 4 and 8: bounded inputs and messages that say what to do. Every file a user
// names (study, robot, CAD, CSV) is refused by name when it is not a regular file, too large
// or binary; YAML aliases cannot expand without bound; whole numbers are whole.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "tests/robustness/run_support.h"

namespace stewie::robustness {
namespace {
namespace fs = std::filesystem;

struct Tried {
  std::string work;
  Result r;
};
Tried run_study_text(const std::string& test, const std::string& study_text) {
  Tried t{fresh_dir(test), {}};
  write_text(t.work + "/study.yaml", study_text);
  t.r = run_stewie({"run", "study.yaml", "--out", "out"}, t.work, 30.0);
  return t;
}
#define EXPECT_REFUSED(tried, text)                                                   \
  do {                                                                                \
    EXPECT_FALSE((tried).r.timed_out) << "hung: " << (tried).r.output;                \
    EXPECT_EQ((tried).r.exit_code, 2) << (tried).r.output;                            \
    EXPECT_NE((tried).r.output.find(text), std::string::npos) << (tried).r.output;     \
    EXPECT_EQ((tried).r.output.find("[1/"), std::string::npos) << (tried).r.output;    \
  } while (0)

// A 572-byte alias bomb: 9 levels of 9 aliases, 9^9 = 387 million leaves when expanded.
TEST(BoundedInput, YamlAliasBomb) {
  std::string y = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    y += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) y += (k ? ", *a" : "*a") + std::to_string(i - 1);
    y += "]\n";
  }
  const Tried t = run_study_text("alias_bomb", y + small_study(""));
  EXPECT_REFUSED(t, "aliases (*name) expand to more than 1000000 values");
}

// Ordinary aliases still work (a real study may share a pose between cases).
TEST(BoundedInput, OrdinaryAliasesStillRead) {
  const Tried t = run_study_text("alias_ok",
                                 "study: aliases\nrobot: stewie\ncases:\n  - name: a\n    type: quasi_static\n"
                                 "    load_factor_g: &g [0, 0, -1]\n  - name: b\n    type: quasi_static\n    load_factor_g: *g\n");
  EXPECT_EQ(t.r.exit_code, 0) << t.r.output;
}

TEST(BoundedInput, OversizedStudyFile) {
  const std::string work = fresh_dir("oversized");
  {
    std::ofstream f(work + "/study.yaml");
    f << small_study("study: big\n");
    const std::string pad(1023, ' ');
    for (int i = 0; i < 17 * 1024; ++i) f << "#" << pad.substr(1) << "\n";  // 17 MiB of comments
  }
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  const Tried t{work, r};
  EXPECT_REFUSED(t, "study.yaml: the YAML file has 17.0 MiB; stewie reads at most 16.0 MiB");
}

TEST(BoundedInput, NonRegularStudyFiles) {
  const std::string work = fresh_dir("non_regular_study");
  fs::create_directories(work + "/folder.yaml");
  ASSERT_EQ(::mkfifo((work + "/fifo.yaml").c_str(), 0644), 0);
  const std::vector<std::pair<std::string, std::string>> tries = {{"folder.yaml", "is actually a directory"},
                                                                  {"fifo.yaml", "is a FIFO"},
                                                                  {"/dev/zero", "is a character device"},
                                                                  {"/dev/urandom", "is a character device"}};
  for (const auto& [file, message] : tries) {
    const Result r = run_stewie({"run", file, "--out", "out"}, work, 20.0);
    const Tried t{work, r};
    EXPECT_REFUSED(t, message);
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
  }
}

TEST(BoundedInput, NonRegularRobotCsvAndCad) {
  const std::string work = fresh_dir("non_regular_others");
  ASSERT_EQ(::mkfifo((work + "/fifo").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((work + "/fifo.step").c_str(), 0644), 0);
  // The robot file.
  write_text(work + "/study.yaml", "study: s\nrobot: /dev/zero\ncases:\n  - name: a\n    type: quasi_static\n    load_factor_g: [0, 0, -1]\n");
  Tried t{work, run_stewie({"run", "study.yaml", "--out", "out"}, work, 20.0)};
  EXPECT_REFUSED(t, "/dev/zero: the YAML file is a character device");
  // A base-motion CSV.
  write_text(work + "/study.yaml", "study: s\nrobot: stewie\ncases:\n  - name: a\n    type: transient\n    base_motion: fifo\n"
                                   "    duration_s: 0.1\n");
  t.r = run_stewie({"run", "study.yaml", "--out", "out"}, work, 20.0);
  EXPECT_REFUSED(t, "fifo: the base-motion CSV is a FIFO");
  // A CAD file the robot names.
  std::ifstream in(std::string(STEWIE_SOURCE_DIR) + "/studies/robots/stewie.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  write_text(work + "/robot.yaml", std::regex_replace(ss.str(), std::regex("cad/stewie\\.step"), work + "/fifo.step"));
  write_text(work + "/study.yaml", small_study("study: s\n"));
  std::string study = small_study("study: s\n");
  study.replace(study.find("robot: stewie"), 13, "robot: robot.yaml");
  write_text(work + "/study.yaml", study);
  t.r = run_stewie({"run", "study.yaml", "--out", "out"}, work, 20.0);
  EXPECT_REFUSED(t, "fifo.step: the STEP file is a FIFO");
}

TEST(Messages, BinaryStudyIsRefusedAsBinaryWithoutEchoingIt) {
  const std::string work = fresh_dir("binary_study");
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 37) & 0xff));
  write_text(work + "/study.yaml", junk);
  const Tried t{work, run_stewie({"run", "study.yaml", "--out", "out"}, work)};
  EXPECT_REFUSED(t, "study.yaml: is a binary file, not a YAML file");
  for (const char ch : t.r.output) EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20 && ch != '\n');
}

TEST(Messages, WholeNumbersAreWhole) {
  const std::string modal = "study: s\nrobot: stewie\ncases:\n  - name: m\n    type: modal\n    count: 2.5\n";
  EXPECT_REFUSED(run_study_text("int_count", modal), "cases[0].count: expected a whole number from 1 to 500, found '2.5'");
  const std::string env = "study: s\nrobot: stewie\ncases:\n  - name: e\n    type: envelope\n    roll_deg: [0, 0, 1]\n"
                          "    pitch_deg: [0, 0, 1]\n    heave_mm: [0, 0, 1]\n    load_factor_g: {magnitude: [1, 1, 1], directions: 6}\n"
                          "    seed: 1.5\n";
  EXPECT_REFUSED(run_study_text("int_seed", env), "cases[0].seed: expected a whole number from 0 to 4294967295, found '1.5'");
  const std::string tuning = "study: s\nrobot: stewie\ncases:\n  - name: t\n    type: tuning\n"
                             "    methods: [ziegler_nichols, cohen_coon, ziegler_nichols]\n";
  EXPECT_REFUSED(run_study_text("twice_method", tuning), "each method once ('ziegler_nichols' is listed twice)");
}

// A full disk says so, with the path, and leaves no partial report. --out is a 256 kB tmpfs
// (CI runs as root, which may mount one); the envelope's rows need about 590 kB.
TEST(Messages, DiskFullSaysNoSpaceWithThePath) {
  const std::string work = fresh_dir("disk_full");
  fs::create_directories(work + "/out");
  if (std::system(("mount -t tmpfs -o size=256k tmpfs " + work + "/out 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  }
  write_text(work + "/study.yaml",
             "study: full\nrobot: stewie\ncases:\n  - name: env\n    type: envelope\n    roll_deg: [-10, 10, 5]\n"
             "    pitch_deg: [-10, 10, 5]\n    heave_mm: [-7, 7, 3]\n    load_factor_g: {magnitude: [1, 16, 4], directions: 24}\n"
             "    payload_kg: [0, 0.612]\n    results_csv: true\n");
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  const bool whole = fs::exists(work + "/out/full/report.json") && fs::exists(work + "/out/full/.stewie-report");
  const bool none = !fs::exists(work + "/out/full");
  std::system(("umount " + work + "/out").c_str());
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(work + "/out") == std::string::npos ? r.output.find("out/") : 0, std::string::npos) << r.output;
  EXPECT_TRUE(whole || none) << "a partial report";
}

}  // namespace
}  // namespace stewie::robustness
