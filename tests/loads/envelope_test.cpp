// The envelope against independent answers: a brute-force loop of Simbody quasi-static cases
// over the same grid gives the same worst values and the same cases; skipped poses are
// counted; the self-check holds; the answer does not depend on the thread count; every
// evaluated case is a row of the gzip CSV; bad input names the key.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "loads/statics/envelope.h"
#include "loads/statics/link_loads.h"
#include "loads/statics/quasi_static.h"
#include "studies/input/config.h"
#include "studies/report/report.h"
#include "studies/run/run.h"
#include "studies/input/study_file.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using testing::reference_plant;
using testing::reference_robot;

std::filesystem::path scratch_dir() {
  const auto d = std::filesystem::temp_directory_path() / fmt::format("stewie-envelope-test-{}", ::getpid());
  std::filesystem::create_directories(d);
  return d;
}
// Removes the scratch files when the binary is done.
struct ScratchCleanup : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::temp_directory_path() / fmt::format("stewie-envelope-test-{}", ::getpid()), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kScratchCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

// The small grid of the brief: 3 x 3 x 2 poses x 6 directions x 2 magnitudes x 2 payloads.
EnvelopeCase small_grid() {
  EnvelopeCase c;
  c.name = "small";
  c.roll_rad = {units::deg_to_rad(-8.0), units::deg_to_rad(8.0), 3};
  c.pitch_rad = {units::deg_to_rad(-6.0), units::deg_to_rad(10.0), 3};
  c.heave_m = {-0.004, 0.005, 2};
  c.directions = fibonacci_sphere(6);  // no two of them opposite: no exact ties
  c.magnitude_g = {1.0, 16.0, 2};
  c.payloads_kg = {0.0, 0.612};
  c.factor_of_safety = 1.5;
  c.write_csv = false;
  return c;
}

double utilisation(const LinkStressSummary& s) {
  return std::isfinite(s.worst_margin_yield) ? 1.0 / (1.0 + s.worst_margin_yield) : 0.0;
}

// Every case of the grid through the Simbody quasi-static path, in index order.
struct BruteForce {
  double torque = -1.0, torque_margin = 0.0;
  long long torque_index = -1;
  int torque_leg = -1;
  std::array<double, dynamics::kNumJoints> joint{};
  std::array<long long, dynamics::kNumJoints> joint_index{};
  double link = -1.0;
  long long link_index = -1;
  double link_margin = 0.0;
  long long evaluated = 0;
};
BruteForce brute_force(const EnvelopeCase& c) {
  BruteForce b;
  b.joint.fill(-1.0);
  for (long long idx = 0; idx < c.case_count(); ++idx) {
    const EnvelopePoint p = envelope_point(c, idx);
    QuasiStaticCase q;
    q.name = "brute";
    q.gravity_B_mps2 = p.gravity_B_mps2();
    // The payload body at this mass, built here: the centre of mass kept, the inertia scaled.
    q.payload = c.payload_body;
    q.payload.mass_kg = p.payload_kg;
    q.payload.I_Q_P = c.payload_body.mass_kg > 0.0 ? Eigen::Matrix3d(c.payload_body.I_Q_P * (p.payload_kg / c.payload_body.mass_kg))
                                                   : Eigen::Matrix3d::Zero();
    q.pose.roll_rad = p.roll_rad, q.pose.pitch_rad = p.pitch_rad, q.pose.heave_m = p.heave_m;
    q.factor_of_safety = c.factor_of_safety;
    const QuasiStaticOutcome o = evaluate(reference_plant(), q);
    if (!o.ok()) continue;
    ++b.evaluated;
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      if (std::abs(o.servos[i].torque_Nm) > b.torque) {
        b.torque = std::abs(o.servos[i].torque_Nm), b.torque_index = idx, b.torque_leg = i;
        b.torque_margin = o.servos[i].margin;
      }
    }
    for (const auto& j : o.joints) {
      if (j.force_B_N.norm() > b.joint[j.id]) b.joint[j.id] = j.force_B_N.norm(), b.joint_index[j.id] = idx;
    }
    const LinkStressSummary s = link_stress_summary(reference_robot(), o.config, o.joints, q.gravity_B_mps2, StrengthFactors{});
    if (utilisation(s) > b.link) b.link = utilisation(s), b.link_index = idx, b.link_margin = s.worst_margin_yield;
  }
  return b;
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

void expect_matches_brute_force(const EnvelopeCase& c) {
  const EnvelopeOutcome e = run_envelope(reference_plant(), c);
  ASSERT_TRUE(e.ok()) << e.error;
  const BruteForce b = brute_force(c);
  ASSERT_GT(b.evaluated, 0);
  EXPECT_EQ(e.cases_evaluated, b.evaluated);

  // The worst servo torque: the same value to 1e-9, the same case and the same servo.
  EXPECT_LT(relative(std::abs(e.worst_servo.torque_Nm), b.torque), 1e-9) << e.worst_servo.torque_Nm << " vs " << b.torque;
  EXPECT_EQ(e.worst_servo.at.index, b.torque_index);
  EXPECT_EQ(e.worst_servo.name, reference_robot().legs[b.torque_leg].name);
  EXPECT_LT(relative(e.worst_servo.margin, b.torque_margin), 1e-9);  // the quasi-static case's margin
  // Every joint's worst force.
  for (int j = 0; j < dynamics::kNumJoints; ++j) {
    EXPECT_LT(relative(e.joints[j].force_N, b.joint[j]), 1e-9) << e.joints[j].name;
    EXPECT_EQ(e.joints[j].at.index, b.joint_index[j]) << e.joints[j].name;
  }
  // The branch and bound's link stress is the exhaustive one.
  ASSERT_TRUE(e.link.has_value());
  EXPECT_LT(relative(e.link->margin_yield, b.link_margin), 1e-9) << e.link->margin_yield << " vs " << b.link_margin;
  EXPECT_EQ(e.link->at.index, b.link_index);
  EXPECT_LE(e.link->evaluations, 4 * e.link->candidates);
}

TEST(Envelope, WorstValuesAndCasesMatchABruteForceSimbodyLoop) { expect_matches_brute_force(small_grid()); }

// A payload body: a tall one, off centre, with an inertia. The kernel (the Eigen reactions with
// the body's weight at its centre of mass) against Simbody's quasi-static path with the body
// welded to the plate, case by case; and it is not the point answer: under lateral load the
// body's height adds a moment, m g h, that the point at the plate does not have.
EnvelopeCase body_grid() {
  EnvelopeCase c = small_grid();
  c.payloads_kg = {0.3, 1.2};
  c.payload_body.mass_kg = 1.2;
  c.payload_body.p_PQ_P = Eigen::Vector3d(0.004, -0.003, 0.040);
  c.payload_body.I_Q_P = Eigen::Vector3d(1.1e-3, 1.3e-3, 0.9e-3).asDiagonal();
  return c;
}

TEST(Envelope, APayloadBodyMatchesABruteForceSimbodyLoopAndIsNotAPoint) {
  const EnvelopeCase body = body_grid();
  expect_matches_brute_force(body);
  EXPECT_EQ(body.payload(0).mass_kg, 0.3);
  EXPECT_EQ(body.payload(0).p_PQ_P, body.payload_body.p_PQ_P);
  EXPECT_NEAR(body.payload(0).I_Q_P(1, 1), 1.3e-3 * 0.25, 1e-18);  // scaled with the mass
  EnvelopeCase point = body;
  point.payload_body = dynamics::Payload::point(0.0);
  const EnvelopeOutcome eb = run_envelope(reference_plant(), body), ep = run_envelope(reference_plant(), point);
  ASSERT_TRUE(eb.ok() && ep.ok());
  // The grid includes 16 g across the plate with 1.2 kg 40 mm up: a much larger servo torque.
  EXPECT_GT(std::abs(eb.worst_servo.torque_Nm), 1.2 * std::abs(ep.worst_servo.torque_Nm))
      << eb.worst_servo.torque_Nm << " vs " << ep.worst_servo.torque_Nm;
  EXPECT_LT(eb.self_check.worst_relative_difference, 1e-9);
  EXPECT_TRUE(eb.self_check.error.empty()) << eb.self_check.error;
}

TEST(Envelope, PosesBeyondTheTravelAreCountedAndSkipped) {
  EnvelopeCase c = small_grid();
  c.heave_m = {-0.030, 0.030, 5};  // +-30 mm is far beyond +-30 deg of a 15 mm crank
  c.self_check_samples = 0;
  const EnvelopeOutcome e = run_envelope(reference_plant(), c);
  ASSERT_TRUE(e.ok()) << e.error;
  int reachable = 0, beyond = 0;
  const dynamics::Kinematics& kin = reference_plant().kinematics();
  for (int pose = 0; pose < c.pose_count(); ++pose) {
    const EnvelopePoint p = envelope_point(c, static_cast<long long>(pose) * c.cases_per_pose());
    const dynamics::KinematicsResult r = kin.inverse(p.roll_rad, p.pitch_rad, p.heave_m);
    if (r.ok) ++reachable;
    else if (r.error.find("beyond its travel") != std::string::npos) ++beyond;
  }
  ASSERT_GT(beyond, 0);
  EXPECT_EQ(e.poses_evaluated, reachable);
  EXPECT_EQ(e.poses_skipped, c.pose_count() - reachable);
  EXPECT_EQ(e.skipped_beyond_travel, beyond);
  EXPECT_EQ(e.poses_skipped, e.skipped_beyond_travel + e.skipped_unreachable + e.skipped_singular);
  EXPECT_EQ(e.cases_evaluated, reachable * c.cases_per_pose());
  for (int pose = 0; pose < c.pose_count(); ++pose) {
    const EnvelopePoint p = envelope_point(c, static_cast<long long>(pose) * c.cases_per_pose());
    EXPECT_EQ(std::isnan(e.pose_margin[pose]), !kin.inverse(p.roll_rad, p.pitch_rad, p.heave_m).ok) << pose;
  }
}

TEST(Envelope, SelfCheckAgainstSimbodyIsBelow1e9) {
  EnvelopeCase c = small_grid();
  c.directions = fibonacci_sphere(40);
  c.magnitude_g = {0.5, 16.0, 8};
  c.self_check_samples = 20;
  c.seed = 7;
  const EnvelopeOutcome e = run_envelope(reference_plant(), c);
  ASSERT_TRUE(e.ok()) << e.error;
  EXPECT_EQ(e.self_check.sampled, 20);
  EXPECT_TRUE(e.self_check.error.empty()) << e.self_check.error;
  EXPECT_LT(e.self_check.worst_relative_difference, 1e-9);
  EXPECT_LT(e.self_check.link_stress_relative_difference, 1e-9);
  EXPECT_EQ(e.self_check.link_bound_violations, 0);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Envelope, TheResultIsTheSameOnOneAndTwoThreads) {
  EnvelopeCase c = small_grid();
  c.roll_rad.steps = 7, c.pitch_rad.steps = 5, c.heave_m.steps = 3;
  c.directions = fibonacci_sphere(30);
  c.magnitude_g.steps = 4;
  c.write_csv = true;
  const auto dir = scratch_dir();
  EnvelopeCase c1 = c, c2 = c;
  c1.threads = 1, c1.csv_path = (dir / "one.csv.gz").string();
  c2.threads = 2, c2.csv_path = (dir / "two.csv.gz").string();
  const EnvelopeOutcome a = run_envelope(reference_plant(), c1);
  const EnvelopeOutcome b = run_envelope(reference_plant(), c2);
  ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
  EXPECT_EQ(a.threads, 1);
  EXPECT_EQ(b.threads, 2);
  EXPECT_EQ(a.cases_evaluated, b.cases_evaluated);
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    EXPECT_EQ(a.servos[i].torque_Nm, b.servos[i].torque_Nm);  // bit for bit
    EXPECT_EQ(a.servos[i].at.index, b.servos[i].at.index);
  }
  for (int j = 0; j < dynamics::kNumJoints; ++j) {
    EXPECT_EQ(a.joints[j].force_N, b.joints[j].force_N);
    EXPECT_EQ(a.joints[j].at.index, b.joints[j].at.index);
  }
  EXPECT_EQ(a.worst_servo.name, b.worst_servo.name);
  EXPECT_EQ(a.worst_joint.name, b.worst_joint.name);
  ASSERT_TRUE(a.link && b.link);
  EXPECT_EQ(a.link->margin_yield, b.link->margin_yield);
  EXPECT_EQ(a.link->at.index, b.link->at.index);
  EXPECT_EQ(a.link->evaluations, b.link->evaluations);
  EXPECT_EQ(a.self_check.worst_relative_difference, b.self_check.worst_relative_difference);
  for (std::size_t p = 0; p < a.pose_margin.size(); ++p) {
    EXPECT_TRUE(a.pose_margin[p] == b.pose_margin[p] || (std::isnan(a.pose_margin[p]) && std::isnan(b.pose_margin[p])));
  }
  EXPECT_TRUE(read_bytes(c1.csv_path) == read_bytes(c2.csv_path)) << "the CSV differs between 1 and 2 threads";
}

TEST(Envelope, TheGzipCsvHasOneRowPerEvaluatedCase) {
  EnvelopeCase c = small_grid();
  c.heave_m = {-0.030, 0.005, 3};  // some poses skipped: they have no rows
  c.write_csv = true;
  c.csv_path = (scratch_dir() / "rows.csv.gz").string();
  const EnvelopeOutcome e = run_envelope(reference_plant(), c);
  ASSERT_TRUE(e.ok()) << e.error;
  ASSERT_GT(e.poses_skipped, 0);
  gzFile f = gzopen(c.csv_path.c_str(), "rb");
  ASSERT_TRUE(f != nullptr);
  char line[4096];
  ASSERT_TRUE(gzgets(f, line, sizeof line) != nullptr);
  EXPECT_EQ(std::string(line).rfind("case,roll_rad,pitch_rad,heave_m,load_factor_x_g", 0), 0u) << line;
  long long rows = 0, previous = -1;
  bool worst_row_seen = false;
  while (gzgets(f, line, sizeof line) != nullptr) {
    ++rows;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 13u) << line;
    const long long idx = std::stoll(cells[0]);
    EXPECT_GT(idx, previous);  // case order
    previous = idx;
    if (idx == e.worst_servo.at.index) {
      worst_row_seen = true;
      const int leg = e.worst_servo.name == "leg1" ? 0 : e.worst_servo.name == "leg2" ? 1 : 2;
      EXPECT_NEAR(std::stod(cells[8 + leg]), e.worst_servo.torque_Nm, 1e-6 * std::abs(e.worst_servo.torque_Nm));
    }
  }
  gzclose(f);
  EXPECT_EQ(rows, e.cases_evaluated);
  EXPECT_TRUE(worst_row_seen);
}

// ---- Through the study file and the report ------------------------------------------------

std::string write_study(const std::string& name, const std::string& cases) {
  const auto path = scratch_dir() / (name + ".yaml");
  std::ofstream(path) << "study: " << name << "\nrobot: stewie\ncases:\n" << cases;
  return path.string();
}

void expect_input_error(const std::string& cases, const std::vector<std::string>& words) {
  const std::string path = write_study("bad", cases);
  try {
    studies::load_study(path);
    ADD_FAILURE() << "no error for:\n" << cases;
  } catch (const stewie::studies::InputError& e) {
    for (const auto& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(Envelope, BadInputIsAnErrorNamingTheKey) {
  const std::string head = "  - name: e\n    type: envelope\n";
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 16], directions: 0}\n",
                     {"cases[0].load_factor_g.directions", "1 to 10000"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 0], directions: 20}\n",
                     {"cases[0].load_factor_g.magnitude", "steps"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directons: 20}\n",
                     {"unknown key 'directons'", "directions"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: 20}\n    roll_degs: [-5, 5, 3]\n",
                     {"unknown key 'roll_degs'", "roll_deg"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: [[0, 0, 0]]}\n",
                     {"cases[0].load_factor_g.directions", "not zero"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: 20}\n    payload_kg: [0, -1]\n",
                     {"cases[0].payload_kg"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: 20}\n    payload_kg: 1\n"
                            "    payload: {mass_kg: [1]}\n",
                     {"payload_kg or payload, not both"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: 20}\n    payload: {mass_kg: [0, 101]}\n",
                     {"cases[0].payload.mass_kg"});
  expect_input_error(head + "    load_factor_g: {magnitude: [1, 16, 4], directions: 20}\n"
                            "    payload: {mass_kg: 1, inertia_kgm2: [1, 1, 3, 0, 0, 0]}\n",
                     {"cases[0].payload.inertia_kgm2", "physical"});
}

TEST(Envelope, APayloadBodyIsReadFromTheStudyInSI) {
  const std::string path = write_study("env-body",
                                       "  - name: env\n    type: envelope\n"
                                       "    load_factor_g: {magnitude: [8, 8, 1], directions: [[1, 0, 0]]}\n"
                                       "    payload: {mass_kg: [0, 1.2], com_mm: [0, 0, 40], inertia_kgm2: [2e-3, 2e-3, 1e-3, 0, 0, 0]}\n");
  const studies::Study s = studies::load_study(path);
  ASSERT_EQ(s.cases.size(), 1u);
  const auto* a = dynamic_cast<const EnvelopeAnalysis*>(s.cases[0].get());
  ASSERT_NE(a, nullptr);
  const EnvelopeCase& c = a->spec();
  EXPECT_EQ(c.payloads_kg, (std::vector<double>{0.0, 1.2}));
  EXPECT_EQ(c.payload_body.p_PQ_P, Eigen::Vector3d(0, 0, 0.040));
  EXPECT_EQ(c.payload_body.mass_kg, 1.2);  // the inertia is the largest mass's
  EXPECT_EQ(c.payload_body.I_Q_P(0, 0), 2e-3);
  EXPECT_EQ(c.payload(0).mass_kg, 0.0);
  EXPECT_EQ(c.payload(1).I_Q_P(2, 2), 1e-3);
}

TEST(Envelope, AStudyCaseReportsEveryFieldAndWritesItsCsv) {
  const std::string path = write_study("env-ok",
                                       "  - name: env\n    type: envelope\n"
                                       "    roll_deg: [-10, 10, 5]\n    pitch_deg: [-10, 10, 5]\n    heave_mm: [-7, 7, 3]\n"
                                       "    load_factor_g: {magnitude: [1, 16, 4], directions: 12}\n"
                                       "    payload_kg: [0, 0.612]\n    results_csv: true\n");
  const studies::StudyReport report = studies::run_study(path, nullptr);
  ASSERT_EQ(report.cases.size(), 1u);
  ASSERT_TRUE(report.cases[0]->ok()) << report.cases[0]->error;
  const nlohmann::json j = studies::report_json(report)["cases"][0];
  for (const char* k : {"cases_evaluated", "poses_skipped", "worst", "self_check", "timing", "pass", "results_csv"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["results_csv"], "cases/env/results.csv.gz");
  const auto& s = j["worst"]["servo_torque"];
  for (const char* k : {"value_Nm", "margin", "name", "case"}) EXPECT_TRUE(s.contains(k)) << k;
  for (const char* k : {"roll_deg", "pitch_deg", "heave_mm"}) EXPECT_TRUE(s["case"]["pose"].contains(k)) << k;
  EXPECT_EQ(s["case"]["load_factor_g"].size(), 3u);
  EXPECT_TRUE(s["case"].contains("payload_kg"));
  for (const char* k : {"value_N", "name", "case"}) EXPECT_TRUE(j["worst"]["joint_force"].contains(k)) << k;
  for (const char* k : {"value_Pa", "margin_yield", "name", "case"}) EXPECT_TRUE(j["worst"]["link_stress"].contains(k)) << k;
  EXPECT_LT(j["self_check"]["worst_relative_difference"].get<double>(), 1e-9);
  EXPECT_EQ(j["self_check"]["sampled"], 20);
  EXPECT_GT(j["timing"]["cases_per_s"].get<double>(), 0.0);
  // SG-90s at 16 g fail.
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_LT(s["margin"].get<double>(), 0.0);

  const auto out = scratch_dir() / "out";
  const std::string dir = studies::write_report(report, out.string());
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / "cases/env/results.csv.gz"));
  const std::string html = read_bytes((std::filesystem::path(dir) / "report.html").string());
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("heave -7.00 mm: every load"), std::string::npos);
  EXPECT_NE(html.find("the worst direction"), std::string::npos);
  const std::string md = read_bytes((std::filesystem::path(dir) / "report.md").string());
  EXPECT_NE(md.find("## Envelopes"), std::string::npos);
}

}  // namespace
}  // namespace stewie::loads
