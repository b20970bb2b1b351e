// Vibration cases from a study file: the report fields other tools read, and the files beside
// the report (the animated glTF of the mode shapes, the curves).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "studies/input/config.h"
#include "studies/report/report.h"
#include "studies/run/run.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

TEST(VibrationStudy, ReportFieldsAndFiles) {
  const fs::path dir = fs::temp_directory_path() / ("stewie-vibration-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "v.yaml") << R"(robot: stewie
cases:
  - {name: modes, type: modal, load_factor_g: [0, 0, -1], payload_kg: 0.612, count: 6, avoid_band_Hz: [70, 100]}
  - {name: sine, type: sine_sweep, direction: [0, 0, 1], amplitude_g: [[5, 0.5], [20, 2], [2000, 2]], range_Hz: [5, 2000], payload_kg: 0.612}
  - {name: random, type: random_vibration, direction: [1, 0, 0], psd: gevs_acceptance, payload_kg: 0.612}
  - {name: table, type: random_vibration, direction: [0, 1, 0], psd: [[20, 0.01], [2000, 0.01]]}
)";
  const StudyReport r = run_study((dir / "v.yaml").string(), nullptr);
  const nlohmann::json j = report_json(r);
  const auto& modal = j.at("cases")[0];
  ASSERT_TRUE(modal.at("ok").get<bool>()) << modal.dump();
  ASSERT_EQ(modal.at("modes").size(), 6u);
  for (const char* k : {"frequency_Hz", "damping_ratio", "effective_mass_kg", "shape"}) EXPECT_TRUE(modal.at("modes")[0].contains(k)) << k;
  EXPECT_EQ(modal.at("modes")[0].at("effective_mass_kg").size(), 6u);
  EXPECT_EQ(modal.at("modes")[0].at("shape").size(), 7u);  // plate, and per leg crank and rod
  EXPECT_EQ(modal.at("modes")[0].at("shape")[0].at("body"), "plate");
  const auto& sine = j.at("cases")[1];
  ASSERT_TRUE(sine.at("ok").get<bool>()) << sine.dump();
  EXPECT_TRUE(sine.at("response").at("plate_rel_accel_g").contains("at_Hz"));
  for (const char* k : {"peak_torque_Nm", "at_Hz", "peak_load_Nm", "margin", "gear_peak_torque_Nm", "gear_peak_load_Nm",
                        "gear_strength_Nm", "gear_margin"})
    EXPECT_TRUE(sine.at("response").at("servos")[0].contains(k)) << k;
  const auto& random = j.at("cases")[2];
  ASSERT_TRUE(random.at("ok").get<bool>()) << random.dump();
  EXPECT_NEAR(random.at("input_grms").get<double>(), 10.0, 0.05);
  EXPECT_EQ(random.at("response").at("plate_accel_grms").size(), 3u);
  for (const char* k : {"name", "torque_rms_Nm", "torque_3sigma_Nm", "margin", "gear_torque_rms_Nm", "gear_torque_3sigma_Nm",
                        "gear_strength_Nm", "gear_margin"})
    EXPECT_TRUE(random.at("response").at("servos")[0].contains(k)) << k;
  // Along x with the SG-90's rotor the gears carry more than the motor (the rotor's inertia
  // torque goes through them), and the static load is the same for both.
  for (const auto& s : random.at("response").at("servos"))
    EXPECT_GT(s.at("gear_torque_rms_Nm").get<double>(), s.at("torque_rms_Nm").get<double>()) << s.dump();
  for (const char* k : {"name", "force_rms_N", "force_3sigma_N"}) EXPECT_TRUE(random.at("response").at("joints")[0].contains(k)) << k;
  EXPECT_EQ(random.at("response").at("joints")[0].at("force_rms_N").size(), 3u);
  // A flat 0.01 g^2/Hz from 20 to 2000 Hz: sqrt(0.01 x 1980) = 4.45 Grms.
  EXPECT_NEAR(j.at("cases")[3].at("input_grms").get<double>(), std::sqrt(0.01 * 1980.0), 1e-9);

  const std::string out = write_report(r, (dir / "out").string());
  for (const char* f : {"cases/modes/modes.gltf", "cases/modes/modes.csv", "cases/sine/curves.csv", "cases/random/spectra.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  // The glTF: one looping animation per reported mode, under the y-up root.
  std::ifstream in(fs::path(out) / "cases/modes/modes.gltf");
  std::stringstream ss;
  ss << in.rdbuf();
  const nlohmann::json g = nlohmann::json::parse(ss.str());
  EXPECT_EQ(g.at("animations").size(), 6u);
  EXPECT_EQ(g.at("scenes")[0].at("nodes").size(), 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stewie::studies
