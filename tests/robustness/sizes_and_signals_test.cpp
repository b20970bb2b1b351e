// Issue 17, items 3 and 5: a grid too large to run is refused with its estimate before it
// starts; temporary files live under --out; a signal stops a run cleanly, and a killed run's
// leftovers are removed by the next one.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <regex>

#include "dynamics/plant.h"
#include "loads/statics/envelope.h"
#include "studies/run/run.h"
#include "studies/input/study_file.h"
#include "tests/robustness/run_support.h"
#include "tests/test_support.h"

namespace stewie::robustness {
namespace {
namespace fs = std::filesystem;

// An envelope study: `grid` is spliced into the case.
std::string envelope_study(const std::string& grid, bool rows) {
  return "study: env\nrobot: stewie\ncases:\n  - name: sweep\n    type: envelope\n" + grid +
         std::string("    results_csv: ") + (rows ? "true" : "false") + "\n";
}
// Every key at its limit: 200^3 poses x 100 payloads x 10000 directions x 200 magnitudes.
std::string largest_grid() {
  std::string payloads = "[";
  for (int i = 0; i < 100; ++i) payloads += (i ? ", " : "") + std::to_string(0.01 * i);
  return "    roll_deg: [-10, 10, 200]\n    pitch_deg: [-10, 10, 200]\n    heave_mm: [-7, 7, 200]\n"
         "    load_factor_g: {magnitude: [1, 16, 200], directions: 10000}\n    payload_kg: " +
         payloads + "]\n";
}

TEST(Size, LargestEnvelopeIsRefusedWithItsEstimate) {
  const std::string work = fresh_dir("size_largest");
  write_text(work + "/study.yaml", envelope_study(largest_grid(), true));
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("refused before running, too large"), std::string::npos) << r.output;
  // The count is the grid's product, 8e6 x 100 x 10000 x 200 = 1.6e15.
  EXPECT_NE(r.output.find("1.6e+15 evaluations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("8000000 poses x 100 payloads x 10000 directions x 200 magnitudes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work + "/out/env"));
  EXPECT_FALSE(fs::exists(work + "/out/.stewie-tmp"));
}

// A lowered limit refuses a small grid; --force runs it anyway.
TEST(Size, LoweredLimitAndForce) {
  const std::string work = fresh_dir("size_force");
  write_text(work + "/study.yaml",
             envelope_study("    roll_deg: [-5, 5, 3]\n    pitch_deg: [-5, 5, 3]\n    heave_mm: [0, 0, 1]\n"
                            "    load_factor_g: {magnitude: [1, 4, 4], directions: 10}\n",
                            false));
  Result r = run_stewie({"run", "study.yaml", "--out", "out", "--max-cases", "100"}, work);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // 9 poses x 1 payload x 10 directions x 4 magnitudes = 360 > 100.
  EXPECT_NE(r.output.find("360 evaluations"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("more than 100 evaluations"), std::string::npos) << r.output;
  r = run_stewie({"run", "study.yaml", "--out", "out", "--max-cases", "100", "--force"}, work);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--force: running it anyway"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(work + "/out/env/report.json"));
}

// Memory: the estimate against a limit, and the estimate against what the sweep really holds.
TEST(Size, MemoryEstimateAndLimit) {
  const dynamics::Plant& plant = testing::reference_plant();
  loads::EnvelopeCase c;
  c.name = "m";
  c.roll_rad = {-0.1, 0.1, 200};
  c.pitch_rad = {-0.1, 0.1, 200};
  c.heave_m = {0, 0, 100};
  c.directions = loads::fibonacci_sphere(100);
  c.magnitude_g = {1, 16, 16};
  c.payloads_kg = std::vector<double>(100, 0.0);
  const loads::SizeEstimate e = loads::estimate_envelope(plant, c, 2);
  EXPECT_DOUBLE_EQ(e.cases, 200.0 * 200 * 100 * 100 * 100 * 16);
  // 4e6 poses x 100 payloads of link seeds (at least 4 doubles each) dominate: over 12 GB.
  EXPECT_GE(e.memory_bytes, 4e6 * 100 * 32);
  // A study of it is refused on a machine "of 1 GB".
  const std::string work = fresh_dir("size_memory");
  write_text(work + "/study.yaml",
             envelope_study("    roll_deg: [-5, 5, 200]\n    pitch_deg: [-5, 5, 200]\n    heave_mm: [0, 0, 100]\n"
                            "    load_factor_g: {magnitude: [1, 16, 16], directions: 100}\n"
                            "    payload_kg: [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n",
                            false));
  const studies::Study study = studies::load_study(work + "/study.yaml");
  studies::RunOptions o;
  o.max_memory_bytes = 1e9;
  o.max_cases = 1e15;
  try {
    studies::check_sizes(study, plant, o);
    FAIL() << "not refused";
  } catch (const studies::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("more memory than the 1.0 GB"), std::string::npos) << err.what();
  }
  o.force = true;
  EXPECT_NO_THROW(studies::check_sizes(study, plant, o));
}

// A study that runs a few seconds: an envelope with its rows streamed to a temporary file.
std::string slow_envelope() {
  return envelope_study("    roll_deg: [-10, 10, 41]\n    pitch_deg: [-10, 10, 41]\n    heave_mm: [-7, 7, 15]\n"
                        "    load_factor_g: {magnitude: [1, 16, 16], directions: 200}\n",
                        true);
}

// Nothing of a run is left in the system's temporary folder: stewie points TMPDIR at its own.
// The run is given a system temporary folder of its own (TMPDIR, inherited by the child), so
// that what other tests running at the same time write to /tmp cannot be mistaken for its.
class PrivateSystemTmp {
 public:
  explicit PrivateSystemTmp(const std::string& work) : dir_(work + "/system-tmp") {
    fs::create_directories(dir_);
    if (const char* t = std::getenv("TMPDIR")) had_ = true, previous_ = t;
    setenv("TMPDIR", dir_.c_str(), 1);
  }
  ~PrivateSystemTmp() {
    if (had_) setenv("TMPDIR", previous_.c_str(), 1);
    else unsetenv("TMPDIR");
  }

 private:
  std::string dir_, previous_;
  bool had_ = false;
};
std::vector<std::string> stewie_files_in_tmp() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    const std::string n = e.path().filename().string();
    if (n.rfind("stewie-envelope-", 0) == 0 || n.rfind("stewie-pil-", 0) == 0) out.push_back(n);
  }
  return out;
}

// Progress on a long case (issue 16, item 10): away from a terminal, one line per 10 % once the
// case has run --progress-after seconds (2 s by default), each with the time left; a short case
// stays one line. The threshold is set to 0.2 s here so that the check does not hang on the
// machine's speed: the 3 s transient takes about 1 s on CI, 2-5 s on a loaded machine, and the
// 2-ms quasi-static case stays under it everywhere.
TEST(Progress, ALongCaseLogsEveryTenPercentWithItsTimeLeft) {
  const std::string work = fresh_dir("progress_lines");
  write_text(work + "/study.yaml",
             "study: prog\nrobot: stewie\ncases:\n  - {name: quick, type: quasi_static, load_factor_g: [0, 0, -1]}\n"
             "  - {name: settle, type: transient, duration_s: 3, load_factor_g: [0, 0, -12], plant: simbody}\n");
  const Result r = run_stewie({"run", "study.yaml", "--out", "out", "--progress-after", "0.2"}, work, 300.0);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::regex line(R"(\[2/2\] settle +([0-9]+)%  ETA [0-9]+ (s|min))");
  int lines = 0, last = 0;
  for (std::sregex_iterator it(r.output.begin(), r.output.end(), line), end; it != end; ++it) {
    const int percent = std::stoi((*it)[1]);
    EXPECT_EQ(percent % 10, 0) << it->str();
    EXPECT_GT(percent, last) << it->str();  // each step once, in order
    last = percent;
    ++lines;
  }
  EXPECT_GE(lines, 1) << r.output;
  EXPECT_EQ(r.output.find("[1/2] quick                          0%"), std::string::npos) << r.output;
}

class StopSignal : public ::testing::TestWithParam<int> {};

TEST_P(StopSignal, StopsCleanlyAndSaysWhatWasKept) {
  const int sig = GetParam();
  const std::string work = fresh_dir(std::string("signal_") + (sig == SIGINT ? "int" : "term"));
  write_text(work + "/study.yaml", slow_envelope());
  const PrivateSystemTmp system_tmp(work);
  const auto tmp_before = stewie_files_in_tmp();
  EXPECT_TRUE(tmp_before.empty());
  const Result r = run_stewie_and_signal({"run", "study.yaml", "--out", "out"}, work, sig, "size of case 'sweep'", 1.0);
  ASSERT_FALSE(r.timed_out) << r.output;
  EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
  EXPECT_NE(r.output.find(sig == SIGINT ? "stopped by SIGINT" : "stopped by SIGTERM"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(case 'sweep'): no report was written for it"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("No other report was written."), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work + "/out/env")) << "a partial report";
  EXPECT_FALSE(fs::exists(work + "/out/.stewie-tmp")) << "temporary files left";
  EXPECT_EQ(stewie_files_in_tmp(), tmp_before);
}
INSTANTIATE_TEST_SUITE_P(IntAndTerm, StopSignal, ::testing::Values(SIGINT, SIGTERM));

// SIGKILL cannot be caught: the temporary folder stays, and the next run into the same --out
// removes it (its lock died with the process), and says so.
TEST(StopSignal, KilledRunsLeftoversAreRemovedByTheNext) {
  const std::string work = fresh_dir("signal_kill");
  write_text(work + "/study.yaml", slow_envelope());
  const PrivateSystemTmp system_tmp(work);
  const auto tmp_before = stewie_files_in_tmp();
  EXPECT_TRUE(tmp_before.empty());
  const Result killed = run_stewie_and_signal({"run", "study.yaml", "--out", "out"}, work, SIGKILL, "size of case 'sweep'", 2.0);
  ASSERT_EQ(killed.exit_code, 128 + SIGKILL) << killed.output;
  ASSERT_TRUE(fs::exists(work + "/out/.stewie-tmp"));
  // The rows it was streaming are there, under --out, not in /tmp.
  int rows_files = 0;
  for (const auto& e : fs::recursive_directory_iterator(work + "/out/.stewie-tmp"))
    if (e.path().filename().string().rfind("stewie-envelope-", 0) == 0) ++rows_files;
  EXPECT_EQ(rows_files, 1);
  EXPECT_EQ(stewie_files_in_tmp(), tmp_before);
  // A quick study into the same --out cleans up.
  write_text(work + "/quick.yaml", small_study("study: quick\n"));
  const Result next = run_stewie({"run", "quick.yaml", "--out", "out"}, work);
  ASSERT_EQ(next.exit_code, 0) << next.output;
  EXPECT_NE(next.output.find("removed 1 temporary folder(s) that killed runs left"), std::string::npos) << next.output;
  EXPECT_FALSE(fs::exists(work + "/out/.stewie-tmp"));
}

}  // namespace
}  // namespace stewie::robustness
