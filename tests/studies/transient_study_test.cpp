// Transient cases from a study file: the report's fields and samples, the base-motion CSV's
// sign convention against a load factor, and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "studies/input/config.h"
#include "studies/report/report.h"
#include "studies/run/run.h"

namespace stewie::studies {
namespace {
namespace fs = std::filesystem;

class TransientStudy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stewie-transient-" + std::to_string(::getpid()));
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
  fs::path dir_;
};

TEST_F(TransientStudy, ABaseMotionFileOfConstantSpecificForceIsThatLoadFactor) {
  // An accelerometer on the base reads +6 g along z under a 6 g load factor [0, 0, -6]: the CSV
  // gives the specific force, so the two runs are the same run.
  write("boost.csv", "t_s,ax,ay,az,wx,wy,wz\n0,0,0,58.8399,0,0,0\n1,0,0,58.8399,0,0,0\n");
  const std::string study = write("s.yaml",
                                  "robot: stewie\ncases:\n"
                                  "  - {name: by-factor, type: transient, duration_s: 0.3, load_factor_g: [0, 0, -6], "
                                  "payload_kg: 0.612, plant: fast, output_hz: 500}\n"
                                  "  - {name: by-file, type: transient, duration_s: 0.3, base_motion: boost.csv, "
                                  "payload_kg: 0.612, plant: fast, output_hz: 500}\n");
  const StudyReport r = run_study(study, nullptr);
  const nlohmann::json j = report_json(r);
  const auto& a = j.at("cases")[0];
  const auto& b = j.at("cases")[1];
  ASSERT_TRUE(a.at("ok").get<bool>() && b.at("ok").get<bool>()) << a.dump() << b.dump();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.at("final").at("servos")[i].at("torque_Nm").get<double>(),
                b.at("final").at("servos")[i].at("torque_Nm").get<double>(), 1e-12);
    EXPECT_NEAR(a.at("peak").at("servos")[i].at("torque_Nm").get<double>(),
                b.at("peak").at("servos")[i].at("torque_Nm").get<double>(), 1e-12);
  }
  // The plate sags (z falls) under the load either way: not a sign-flipped field.
  EXPECT_LT(a.at("final").at("pose").at("plate_origin_m")[2].get<double>(), 0.072 - 1e-3);
  // The report's fields, and its samples file: one row per output time.
  for (const char* k : {"final", "peak", "samples_csv", "self_check", "timing"}) EXPECT_TRUE(a.contains(k)) << k;
  EXPECT_EQ(a.at("samples_csv"), "cases/by-factor/samples.csv");
  EXPECT_EQ(a.at("peak").at("joints").size(), 9u);
  EXPECT_EQ(a.at("peak").at("servos")[0].count("saturated_s"), 1u);
  const std::string dir = write_report(r, (dir_ / "out").string());
  std::ifstream csv(fs::path(dir) / "cases/by-factor/samples.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,plate_x_m,plate_y_m,plate_z_m,roll_rad,pitch_rad,yaw_rad,servo1_angle_rad", 0), 0u);
  EXPECT_NE(header.find("leg3.ball_fz_N"), std::string::npos);
  int rows = 0;
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_EQ(rows, 151);  // 0.3 s at 500 Hz, both ends
}

TEST_F(TransientStudy, ABadBaseMotionFileNamesTheLineAndColumn) {
  const std::string study_text = "robot: stewie\ncases:\n  - {name: t, type: transient, duration_s: 0.1, base_motion: m.csv}\n";
  const std::string study = write("s.yaml", study_text);
  write("m.csv", "t_s,ax,ay,az,wx,wy,wz\n0,0,0,9.8,0,0,0\n0.1,0,0,oops,0,0,0\n");
  std::string e = error_of([&] { load_study(study); });
  EXPECT_NE(e.find("m.csv:3: column 4 (az): expected a finite number, found 'oops'"), std::string::npos) << e;
  write("m.csv", "0,0,0,9.8,0,0,0\n0.2,0,0,9.8,0,0,0\n0.1,0,0,9.8,0,0,0\n");
  e = error_of([&] { load_study(study); });
  EXPECT_NE(e.find("m.csv:3: column 1 (t_s): time 0.1 s goes back from 0.2 s"), std::string::npos) << e;
  write("m.csv", "0,0,0,9.8,0,0\n");
  e = error_of([&] { load_study(study); });
  EXPECT_NE(e.find("m.csv:1: expected 7 columns (t_s, ax, ay, az, wx, wy, wz), found 6"), std::string::npos) << e;
  const std::string both = write("b.yaml", "robot: stewie\ncases:\n  - {name: t, type: transient, duration_s: 0.1, "
                                           "base_motion: m.csv, load_factor_g: [0, 0, -1]}\n");
  e = error_of([&] { load_study(both); });
  EXPECT_NE(e.find("give one of load_factor_g"), std::string::npos) << e;
}

}  // namespace
}  // namespace stewie::studies
