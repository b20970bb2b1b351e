// Issue 17, item 7: the models say when they leave their range. A flight whose plate is thrown
// past the mechanism's limits flags those ticks and reports no loads from them; the csv:
// profile checks that it starts at rest, and its values' ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/robustness/run_support.h"

namespace stewie::robustness {
namespace {
namespace fs = std::filesystem;

// A base CSV: 1 s at rest (1 g up), then `lateral_g` sideways with 1 g up for `hold_s`.
std::string base_csv(double lateral_g, double hold_s) {
  const double g = 9.80665;  // written out: the file as its user would type it
  std::string s = "t_s,ax,ay,az,wx,wy,wz\n";
  s += "0,0,0," + std::to_string(g) + ",0,0,0\n1,0,0," + std::to_string(g) + ",0,0,0\n";
  s += "1.05," + std::to_string(lateral_g * g) + ",0," + std::to_string(g) + ",0,0,0\n";
  s += std::to_string(1.05 + hold_s) + "," + std::to_string(lateral_g * g) + ",0," + std::to_string(g) + ",0,0,0\n";
  return s;
}
std::string flight_study(const std::string& faults) {
  return "study: fl\nrobot: stewie\ncases:\n  - name: f\n    type: flight\n    profile: {csv: base.csv, pad_s: 0}\n"
         "    payload_kg: 0.612\n" + faults;
}
nlohmann::json run_flight(const std::string& test, const std::string& csv, const std::string& faults, Result* r) {
  const std::string work = fresh_dir(test);
  write_text(work + "/base.csv", csv);
  write_text(work + "/study.yaml", flight_study(faults));
  *r = run_stewie({"run", "study.yaml", "--out", "out"}, work, 120.0);
  std::ifstream in(work + "/out/fl/report.json");
  if (!in) return {};
  return nlohmann::json::parse(in);
}

// A brownout from 5 s to the end of the reference flight: the limp servos let the plate fall
// through its stops under the parachutes and at the ground hit. Those ticks are flagged, the
// flight fails on them, and no load from them is reported (before: 4,298 g and 47 N m at a
// roll of 180 deg).
TEST(ModelRange, ABrownoutToTheEndIsFlaggedAndItsLoadsLeftOut) {
  const std::string work = fresh_dir("range_brownout");
  write_text(work + "/study.yaml",
             "study: fl\nrobot: stewie\ncases:\n  - name: f\n    type: flight\n    profile: {altair: {}, pad_s: 20}\n"
             "    payload_kg: 0.612\n    faults: [{kind: brownout, at_s: 5}]\n");
  const Result r = run_stewie({"run", "study.yaml", "--out", "out"}, work, 300.0);
  std::ifstream in(work + "/out/fl/report.json");
  ASSERT_TRUE(in) << r.output;
  const nlohmann::json c = nlohmann::json::parse(in).at("cases")[0];
  ASSERT_TRUE(c.at("ok").get<bool>()) << c.dump();
  const double from = c.at("model_range").at("outside_from_s").get<double>();
  EXPECT_GT(c.at("model_range").at("outside_s").get<double>(), 1.0) << r.output;
  EXPECT_GT(from, 5.0);  // not before the servos went limp
  EXPECT_EQ(c.at("verdict"), "fail");
  bool listed = false;
  for (const auto& f : c.at("failures")) listed = listed || f.at("check") == "model_range";
  EXPECT_TRUE(listed) << c.at("failures").dump();
  EXPECT_NE(r.output.find("OUTSIDE the model's range"), std::string::npos) << r.output;
  // The samples say where; the reported peaks fall where the model is in range.
  std::ifstream csv(work + "/out/fl/" + c.at("samples_csv").get<std::string>());
  std::string header, line;
  std::getline(csv, header);
  ASSERT_EQ(header.substr(header.rfind(',') + 1), "in_model_range");
  const double plate_at = c.at("flight").at("plate_max_load_at_s").get<double>();
  int flagged = 0, at_peak = -1;
  double nearest = 1e9;
  while (std::getline(csv, line)) {
    const double t = std::stod(line);
    const int in_range = line.back() - '0';
    flagged += in_range == 0;
    if (std::abs(t - plate_at) < nearest) nearest = std::abs(t - plate_at), at_peak = in_range;
  }
  EXPECT_GT(flagged, 100);
  EXPECT_EQ(at_peak, 1) << "the plate's peak load comes from a tick outside the model's range";
}

// Limp servos under 8 g sideways: the cranks rest on their end stops, which hold. The model
// stays in range, and the stops' torque is reported as the servos' load (far past stall).
TEST(ModelRange, LimpServosOnTheirStopsStayInRangeWithTheirLoads) {
  Result r;
  const nlohmann::json j = run_flight("range_on_stops", base_csv(8.0, 2.0), "    faults: [{kind: brownout, at_s: 0.5}]\n", &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  const auto& c = j.at("cases")[0];
  EXPECT_EQ(c.at("model_range").at("outside_s").get<double>(), 0.0) << r.output;
  EXPECT_TRUE(c.at("model_range").at("outside_from_s").is_null());
  double worst = 0.0;
  for (const auto& s : c.at("servos")) worst = std::max(worst, std::abs(s.at("peak_torque_Nm").get<double>()));
  EXPECT_GT(worst, 1.0) << c.at("servos").dump();  // SG-90 stall is 0.245 N m
}

// The same flight with the servos powered stays in range: nothing flagged.
TEST(ModelRange, APoweredFlightStaysInRange) {
  Result r;
  const nlohmann::json j = run_flight("range_powered", base_csv(3.0, 1.0), "", &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  const auto& c = j.at("cases")[0];
  EXPECT_EQ(c.at("model_range").at("outside_s").get<double>(), 0.0) << r.output;
  EXPECT_TRUE(c.at("model_range").at("outside_from_s").is_null());
}

// The flight says what went wrong (issue 16, item 6): a plate IMU that drops out is stale
// steps and a failing check named with the count; a brownout is a reset in flight; the
// power-up is not a reset.
TEST(FlightFindings, StaleImuAndResetsAreNamedAndThePowerUpIsNoReset) {
  Result r;
  nlohmann::json j = run_flight("findings_clean", base_csv(2.0, 1.0), "", &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  const auto clean = j.at("cases")[0];
  EXPECT_EQ(clean.at("findings").at("resets_in_flight"), 0u) << clean.at("findings").dump();
  EXPECT_EQ(clean.at("faults").at("resets"), 0u);
  EXPECT_EQ(clean.at("findings").at("imu_stale")[0], 0u);
  EXPECT_NE(r.output.find("crank excursion"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plate drop"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("WENT WRONG"), std::string::npos) << r.output;

  j = run_flight("findings_faults", base_csv(2.0, 1.0),
                 "    faults: [{kind: imu_plate_dropout, at_s: 0.5, duration_s: 0.5}, {kind: brownout, at_s: 1.5, duration_s: 0.1}]\n",
                 &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  const auto c = j.at("cases")[0];
  const auto& fd = c.at("findings");
  EXPECT_GT(fd.at("imu_stale")[0].get<int>(), 0) << fd.dump();
  EXPECT_EQ(fd.at("imu_stale")[1], 0u) << fd.dump();
  EXPECT_GE(fd.at("resets_in_flight").get<int>(), 1) << fd.dump();
  std::set<std::string> checks;
  for (const auto& f : c.at("failures")) checks.insert(f.at("check").get<std::string>());
  EXPECT_TRUE(checks.count("imu_stale")) << c.at("failures").dump();
  EXPECT_EQ(c.at("verdict"), "fail");
  EXPECT_NE(r.output.find("WENT WRONG: plate IMU stale"), std::string::npos) << r.output;
  // The study lists every failing check of every case.
  EXPECT_EQ(j.at("summary").at("failures").size(), c.at("failures").size());
}

// csv: the first row must be at rest; values past any rocket's are a unit slip.
TEST(ModelRange, CsvProfileStartsAtRestAndHasSaneValues) {
  Result r;
  // Moving at the first row: 3 g up.
  run_flight("csv_not_at_rest", "t_s,ax,ay,az,wx,wy,wz\n0,0,0,29.4,0,0,0\n1,0,0,9.81,0,0,0\n", "", &r);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("its first row (t = 0 s) must be the rocket at rest on the pad"), std::string::npos) << r.output;
  // Rates in deg/s: 200 "rad/s".
  run_flight("csv_deg_rates", "t_s,ax,ay,az,wx,wy,wz\n0,0,0,9.81,0,0,0\n1,0,0,9.81,200,0,0\n", "", &r);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("base.csv:3: columns 5-7 (wx, wy, wz): |w| = 200 rad/s is past 100 rad/s"), std::string::npos)
      << r.output;
  // A spreadsheet's export with decimal commas.
  run_flight("csv_semicolons", "t_s;ax;ay;az;wx;wy;wz\n0;0;0;9,81;0;0;0\n1;0;0;9,81;0;0;0\n", "", &r);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("base.csv:1: the values are separated by ';'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace stewie::robustness
