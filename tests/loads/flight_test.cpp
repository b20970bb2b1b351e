// Flights with the firmware in the loop: the profiles against closed forms and their own
// kinematics, the OpenRocket reader against a file of known motion, the MPU6050 model
// against its filter's and noise's closed forms, the loop against the controller off, a wrong
// servo sign, tighter tolerances, the other plant, and every fault the controller must survive.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "control/estimator.h"
#include "dynamics/imu_model.h"
#include "loads/controller_config.h"
#include "loads/flight.h"
#include "loads/tuning.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Quaterniond;
using Eigen::Vector3d;
constexpr double kG = units::kStandardGravity_mps2;

// A base on the pad, tilted by `tilt_deg` about x, for `seconds`.
std::shared_ptr<const FlightProfile> tilted_pad(double tilt_deg, double seconds) {
  std::vector<double> t;
  std::vector<Quaterniond> q;
  std::vector<Vector3d> f;
  for (double s = 0.0; s <= seconds + 1e-9; s += 0.01) {
    t.push_back(s);
    q.emplace_back(Eigen::AngleAxisd(units::deg_to_rad(tilt_deg), Vector3d::UnitX()));
    f.emplace_back(0, 0, kG);
  }
  return std::make_shared<const FlightProfile>(FlightProfile::from_attitude("pad", "test", t, q, f));
}

FlightCase pad_case(double tilt_deg, double seconds) {
  FlightCase c;
  c.name = "pad";
  c.profile = tilted_pad(tilt_deg, seconds);
  c.payload = dynamics::Payload::point(0.612);
  c.startup_s = 0.0;
  return c;
}

// ---- Profiles ---------------------------------------------------------------------------

TEST(FlightProfile, RatesAndSpecificForceFollowTheAttitude) {
  // A spin about z at 2 rad/s while the axis nods about y as 0.1 sin(2 pi t): the body rate is
  // (0, theta', 0) rotated into the spinning frame, plus 2 about z. Central differences of the
  // attitude are exact for the constant spin and second order for the nod (theta''' h^2 / 6 =
  // 1.6e-5 rad/s at 1 ms): 1e-4 rad/s.
  std::vector<double> t;
  std::vector<Quaterniond> q;
  std::vector<Vector3d> f;
  for (int k = 0; k <= 1000; ++k) {
    const double s = 1e-3 * k;
    t.push_back(s);
    q.push_back(Quaterniond(Eigen::AngleAxisd(0.1 * std::sin(2 * units::kPi * s), Vector3d::UnitY())) *
                Quaterniond(Eigen::AngleAxisd(2.0 * s, Vector3d::UnitZ())));
    f.emplace_back(1.0, 0.0, kG);
  }
  const FlightProfile p = FlightProfile::from_attitude("t", "test", t, q, f);
  for (int k : {100, 400, 777}) {
    const RocketState& s = p.states()[k];
    const double theta_dot = 0.1 * 2 * units::kPi * std::cos(2 * units::kPi * s.t_s);
    const Vector3d expected = Quaterniond(Eigen::AngleAxisd(-2.0 * s.t_s, Vector3d::UnitZ())) * Vector3d(0, theta_dot, 0) +
                              Vector3d(0, 0, 2.0);
    EXPECT_LT((s.w_B_radps - expected).norm(), 1e-4) << "t = " << s.t_s;
    // The specific force is the same vector seen from the body: f_B = R^T f_W.
    EXPECT_LT((s.q_WB * s.f_B_mps2 - Vector3d(1.0, 0.0, kG)).norm(), 1e-12);
  }
}

TEST(FlightProfile, PhasesFollowTheEvents) {
  FlightProfile p = *tilted_pad(0.0, 100.0);
  for (const auto& [n, t] : std::vector<std::pair<const char*, double>>{
           {"liftoff", 10}, {"burnout", 13}, {"apogee", 30}, {"drogue", 30}, {"main", 70}, {"ground_hit", 95}}) {
    p.add_event({n, t, "test"});
  }
  const std::vector<std::string> names = {"pad", "boost", "coast", "drogue", "main", "landed"};
  ASSERT_EQ(p.phases().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(p.phases()[i].name, names[i]);
  EXPECT_EQ(p.phases()[3].start_s, 30.0);  // descent from apogee has no length: the drogue opens there
  EXPECT_NEAR(p.phases().back().end_s, 100.0, 1e-9);
}

TEST(FlightProfile, AltairPeaksAtTheTwelveGOfThePaperAndItsAccelerationsAreItsOwnTrajectory) {
  const FlightProfile p = altair_profile();
  // PAPER: a maximum axial load of 12 g, in powered flight.
  double peak = 0.0, t_burnout = 0.0, t_apogee = 0.0, t_main = 0.0;
  for (const FlightEvent& e : p.events()) {
    if (e.name == "burnout") t_burnout = e.t_s;
    if (e.name == "apogee") t_apogee = e.t_s;
    if (e.name == "main") t_main = e.t_s;
  }
  for (const RocketState& s : p.states()) {
    if (s.t_s <= t_burnout + 0.5) peak = std::max(peak, s.f_B_mps2.norm());
  }
  EXPECT_NEAR(peak / kG, 12.0, 1e-3);
  // On the pad: 1 g, the rail leaning 6 deg.
  const RocketState& s0 = p.states().front();
  EXPECT_NEAR(s0.f_B_mps2.norm(), kG, 1e-9);
  EXPECT_NEAR(std::acos((s0.q_WB * Vector3d::UnitZ()).z()), units::deg_to_rad(6.0), 1e-9);
  // Integrating the vertical acceleration (specific force less gravity) from rest must give no
  // vertical speed at the apogee event (the model's own), and the drogue's descent rate before
  // the main opens: an independent check that f_W is a trajectory's (trapezoid over 2 ms: 0.5 m/s).
  double vz = 0.0, v_at_apogee = NAN, v_before_main = NAN;
  for (std::size_t k = 1; k < p.states().size(); ++k) {
    const RocketState& a = p.states()[k - 1];
    const RocketState& b = p.states()[k];
    const double az_a = (a.q_WB * a.f_B_mps2).z() - kG, az_b = (b.q_WB * b.f_B_mps2).z() - kG;
    vz += 0.5 * (az_a + az_b) * (b.t_s - a.t_s);
    if (std::isnan(v_at_apogee) && b.t_s >= t_apogee) v_at_apogee = vz;
    if (std::isnan(v_before_main) && b.t_s >= t_main - 0.01) v_before_main = vz;
  }
  EXPECT_NEAR(v_at_apogee, 0.0, 0.5);
  EXPECT_NEAR(v_before_main, -19.6, 0.6);  // the note: 19.6 m/s under the drogue
}

TEST(FlightProfile, APlainCsvIntegratesItsRatesFromLevel) {
  // 1 s on the pad, then a 0.5 rad/s roll for 1 s: the attitude is a 0.5 rad roll.
  std::vector<dynamics::BaseSample> b;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    b.push_back({t, Vector3d(0, 0, kG), Vector3d(t > 1.0 && t <= 2.0 ? 0.5 : 0.0, 0, 0)});
  }
  const FlightProfile p = FlightProfile::from_base_samples("csv", "test", b);
  const Eigen::AngleAxisd aa(p.q_WB(3.0));
  // The rate ramps for one 10 ms sample at each end (linear interpolation): 0.5 x (1 + 0.01) - ...
  EXPECT_NEAR(aa.angle(), 0.5, 0.5 * 0.01 + 1e-9);
  EXPECT_NEAR(std::abs(aa.axis().x()), 1.0, 1e-9);
}

// ---- OpenRocket -------------------------------------------------------------------------

// A file in OpenRocket's export format, of a known motion: the rocket on its 80 deg elevation,
// 30 deg azimuth axis accelerates upward at 40 m/s^2 and sideways at 1.5 m/s^2 along 30 deg for
// 2 s, rolls at 90 deg/s, then falls (vertical -g) with its orientation undefined (NaN).
std::string write_openrocket_file(const std::string& name, const std::string& extra_row = "") {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream f(path);
  f << "\xEF\xBB\xBF# Test rocket (OpenRocket export)\n# 42 data points written for 10 variables.\n#\n";
  f << "# Time (s),Altitude (m),Vertical acceleration (m/s\xC2\xB2),Lateral acceleration (m/s\xC2\xB2),"
       "Roll rate (\xC2\xB0/s),Vertical orientation (zenith) (\xC2\xB0),Lateral orientation (azimuth) (\xC2\xB0),"
       "Drag coefficient (\xE2\x80\x8B),Position East of launch (ft),Position North of launch (ft)\n";
  f << "# Event LAUNCH occurred at t=0 seconds\n# Event LIFTOFF occurred at t=0.05 seconds\n";
  const double c30 = std::cos(units::deg_to_rad(30.0)), s30 = std::sin(units::deg_to_rad(30.0));
  double t = 0.0;
  int row = 0;
  while (t < 3.0 + 1e-9) {
    const bool powered = t < 2.0;
    const double ah = powered ? 1.5 : 0.0, az = powered ? 40.0 : -kG;
    const double th = std::min(t, 2.0);
    const double x_h = 0.5 * 1.5 * th * th + (t > 2.0 ? 3.0 * (t - 2.0) : 0.0);  // 1.5 * 2 = 3 m/s after
    const double east_ft = x_h * c30 / 0.3048, north_ft = x_h * s30 / 0.3048;
    if (t >= 2.0 - 1e-9 && t < 2.0 + 1e-9) f << "# Event BURNOUT occurred at t=2 seconds\n";
    if (powered) {
      f << t << ",0," << az << "," << ah << ",90,80,30,0.5," << east_ft << "," << north_ft << "\n";
    } else {
      f << t << ",0," << az << "," << ah << ",NaN,NaN,NaN,NaN," << east_ft << "," << north_ft << "\n";
    }
    if (row == 10) f << t << ",0," << az << "," << ah << ",90,80,30,0.5," << east_ft << "," << north_ft << "\n";  // repeated time
    // Irregular steps: 10, 15 and 25 ms in turn.
    t += (row % 3 == 0 ? 0.01 : row % 3 == 1 ? 0.015 : 0.025);
    ++row;
    if (row == 20 && !extra_row.empty()) f << extra_row << "\n";
  }
  f << "# Event APOGEE occurred at t=2.9 seconds\n# Event GROUND_HIT occurred at t=3 seconds\n";
  return path;
}

TEST(OpenRocket, AKnownMotionComesBackAsSpecificForceAttitudeAndRates) {
  const FlightProfile p = read_openrocket_csv(write_openrocket_file("stewie_or_ok.csv"));
  const double c30 = std::cos(units::deg_to_rad(30.0)), s30 = std::sin(units::deg_to_rad(30.0));
  const double e80 = units::deg_to_rad(80.0);
  const Vector3d axis(std::cos(e80) * c30, std::cos(e80) * s30, std::sin(e80));
  for (const RocketState& s : p.states()) {
    if (s.t_s > 0.3 && s.t_s < 1.7) {
      // Specific force in W: (1.5 along 30 deg, 40 + g); the horizontal direction came from
      // the positions (in feet, six digits as OpenRocket prints them) by the quadratic fit:
      // their rounding leaves the direction within 2e-5 rad, 3e-5 m/s^2 of 1.5.
      const Vector3d f_W = s.q_WB * s.f_B_mps2;
      EXPECT_LT((f_W - Vector3d(1.5 * c30, 1.5 * s30, 40.0 + kG)).norm(), 1e-4) << s.t_s;
      EXPECT_LT(((s.q_WB * Vector3d::UnitZ()) - axis).norm(), 1e-6);
      EXPECT_NEAR(s.w_B_radps.z(), units::deg_to_rad(90.0), 1e-6);  // the roll rate, about the axis
      EXPECT_NEAR(s.w_B_radps.head<2>().norm(), 0.0, 1e-6);
    }
    if (s.t_s > 2.2) {
      // Free fall: zero specific force; the orientation held (NaN), so no rate.
      EXPECT_LT((s.q_WB * s.f_B_mps2).norm(), 1e-6);
      EXPECT_LT(((s.q_WB * Vector3d::UnitZ()) - axis).norm(), 1e-6);
      EXPECT_LT(s.w_B_radps.norm(), 1e-9);
    }
  }
  std::vector<std::string> phases;
  for (const auto& ph : p.phases()) phases.push_back(ph.name);
  EXPECT_EQ(phases, (std::vector<std::string>{"pad", "boost", "coast", "descent"}));
  std::string notes;
  for (const auto& n : p.notes()) notes += n + "\n";
  EXPECT_NE(notes.find("held at the last defined orientation"), std::string::npos) << notes;
  EXPECT_NE(notes.find("1 repeated times"), std::string::npos) << notes;
  EXPECT_NE(notes.find("BURNOUT at 2 s as burnout"), std::string::npos) << notes;
}

TEST(OpenRocket, BadFilesNameTheLineAndTheColumn) {
  auto error_of = [](const std::string& path) {
    try {
      read_openrocket_csv(path);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A time that goes back (the 21st data row is at 0.1 s).
  std::string e = error_of(write_openrocket_file("stewie_or_back.csv", "0.1,0,40,1.5,90,80,30,0.5,0,0"));
  EXPECT_NE(e.find("stewie_or_back.csv:"), std::string::npos) << e;
  EXPECT_NE(e.find("column 1 'Time (s)'"), std::string::npos) << e;
  EXPECT_NE(e.find("comes before"), std::string::npos) << e;
  // Not a number, with the line of the row.
  e = error_of(write_openrocket_file("stewie_or_nan.csv", "0.61,0,4o,1.5,90,80,30,0.5,0,0"));
  EXPECT_NE(e.find("column 3 'Vertical acceleration (m/s\xC2\xB2)': '4o' is not a number"), std::string::npos) << e;
  const std::string line = e.substr(e.find(".csv:") + 5);
  EXPECT_EQ(std::stoi(line), 28) << e;  // 4 header and 2 event lines, 20 rows and 1 repeat before it
  // A missing column, and a unit OpenRocket never writes.
  const std::string dir = std::filesystem::temp_directory_path().string();
  std::ofstream(dir + "/stewie_or_cols.csv") << "# Time (s),Altitude (m)\n0,0\n1,0\n";
  EXPECT_NE(error_of(dir + "/stewie_or_cols.csv").find("no column 'Vertical acceleration (m/s²)'"), std::string::npos);
  std::ofstream(dir + "/stewie_or_unit.csv")
      << "# Time (s),Vertical acceleration (furlong/s²),Vertical orientation (zenith) (°),Lateral orientation (azimuth) (°)\n0,0,90,0\n";
  e = error_of(dir + "/stewie_or_unit.csv");
  EXPECT_NE(e.find("unit 'furlong/s²'"), std::string::npos) << e;
  EXPECT_NE(e.find(":1:"), std::string::npos) << e;
}

// ---- The MPU6050 model ------------------------------------------------------------------

TEST(ImuModel, TheFilterHasUnitGainMinusThreeDecibelsAtItsCutoffAndTheDatasheetDelay) {
  dynamics::LowPass2 lp(44.0, 1000.0);
  lp.reset(Vector3d::Zero());
  auto amplitude = [&](double f) {
    lp.reset(Vector3d::Zero());
    double peak = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const double y = lp.step(Vector3d::Constant(std::sin(2 * units::kPi * f * k * 1e-3))).x();
      if (k > 2000) peak = std::max(peak, std::abs(y));
    }
    return peak;
  };
  EXPECT_NEAR(amplitude(1.0), 1.0, 1e-3);
  EXPECT_NEAR(amplitude(44.0), std::sqrt(0.5), 0.01);  // Butterworth: -3 dB at the cutoff
  // Group delay at 2 Hz: the phase lag / omega; sqrt(2) / (2 pi 44) = 5.1 ms (datasheet 4.9 ms).
  lp.reset(Vector3d::Zero());
  double t_in = 0, t_out = 0, prev_in = 0, prev_out = 0;
  for (int k = 1; k < 1000; ++k) {
    const double x = std::sin(2 * units::kPi * 2.0 * k * 1e-3), y = lp.step(Vector3d::Constant(x)).x();
    if (k > 300 && prev_in < 0 && x >= 0 && t_in == 0) t_in = k * 1e-3;
    if (k > 300 && prev_out < 0 && y >= 0 && t_out == 0) t_out = k * 1e-3;
    prev_in = x, prev_out = y;
  }
  EXPECT_NEAR(t_out - t_in, std::sqrt(2.0) / (2 * units::kPi * 44.0), 1.5e-3);  // 1 ms sampling
}

TEST(ImuModel, NoiseHasTheDatasheetDensityAndBiasesStayInTheirBounds) {
  dynamics::ImuSpec spec = dynamics::mpu6050_spec();
  spec.dlpf_hz = 0.0;  // white at the sample rate: sigma = density sqrt(fs / 2)
  dynamics::ImuModel imu(spec, 7);
  double sg = 0, sa = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const auto r = imu.sample(Vector3d::Zero(), Vector3d::Zero());
    sg += (r.gyro_radps - imu.gyro_bias_radps()).squaredNorm();
    sa += (r.accel_mps2 - imu.accel_bias_mps2()).squaredNorm();
  }
  // 3 axes x 200000 samples: the sample variance is within 0.5 % (3 sigma: 3 sqrt(2 / 6e5)).
  EXPECT_NEAR(std::sqrt(sg / (3.0 * n)), spec.gyro_noise_radps_per_rthz * std::sqrt(500.0), 0.005 * spec.gyro_noise_radps_per_rthz * std::sqrt(500.0));
  EXPECT_NEAR(std::sqrt(sa / (3.0 * n)), spec.accel_noise_mps2_per_rthz * std::sqrt(500.0), 0.005 * spec.accel_noise_mps2_per_rthz * std::sqrt(500.0));
  EXPECT_LE(imu.gyro_bias_radps().cwiseAbs().maxCoeff(), spec.gyro_bias_radps);
  EXPECT_LE(imu.accel_bias_mps2().cwiseAbs().maxCoeff(), spec.accel_bias_mps2);
  // A seed is a run: the same seed, the same biases; another, others.
  EXPECT_EQ(dynamics::ImuModel(spec, 7).gyro_bias_radps(), imu.gyro_bias_radps());
  EXPECT_NE(dynamics::ImuModel(spec, 8).gyro_bias_radps(), imu.gyro_bias_radps());
}

// ---- The loop ---------------------------------------------------------------------------

TEST(Sitl, TheControllerLevelsATiltedPadAndHoldingHomeDoesNot) {
  // The base leans 6 deg (the rail). Off, the plate leans with it; on, the firmware levels it
  // to within its sensors: the accelerometer bias (up to 10 mg per axis: 0.8 deg) and the
  // dead band of the servos.
  FlightCase c = pad_case(6.0, 20.0);
  c.controller = false;
  const FlightOutcome off = fly(testing::reference_plant(), c);
  c.controller = true;
  const FlightOutcome on = fly(testing::reference_plant(), c);
  ASSERT_TRUE(off.ok() && on.ok()) << off.error << on.error;
  EXPECT_NEAR(units::rad_to_deg(off.samples.back().tilt_rad), 6.0, 0.05);  // only the sag's tilt besides
  EXPECT_LT(units::rad_to_deg(on.samples.back().tilt_rad), 1.0);
  EXPECT_EQ(on.safety.pulses_out_of_range, 0);
  EXPECT_EQ(on.safety.non_finite_commands, 0);
  EXPECT_GT(on.safety.pulses_written, 900);  // 50 Hz for 20 s
}

TEST(Sitl, AWrongServoSignInTheFirmwareFailsThroughThePlant) {
  // The firmware's leg2 direction inverted against the robot's (the plant keeps the robot's):
  // the loop runs away on that leg and the plate never levels. The same inversion on both
  // sides would be a consistent robot and would level: the check is of the two agreeing.
  const dynamics::Plant& plant = testing::reference_plant();
  const auto profile = tilted_pad(6.0, 10.0);
  for (const bool flipped : {false, true}) {
    SitlConfig sc;
    sc.controller = controller_config_for(plant.robot());
    if (flipped) sc.controller.servo[1].direction = -sc.controller.servo[1].direction;
    sc.payload = dynamics::Payload::point(0.612);
    Sitl sitl(plant, profile->base_motion(), sc);
    while (sitl.time_s() < 10.0) ASSERT_TRUE(sitl.tick()) << sitl.error();
    const double tilt = plate_tilt_rad(profile->q_WB(10.0), sitl.motion().config.plate.R_BP, control::LevelReference::kGravity);
    if (flipped) {
      EXPECT_GT(units::rad_to_deg(tilt), 5.0);
      EXPECT_GT(sitl.fault_counters().output_saturated, 500u);
    } else {
      EXPECT_LT(units::rad_to_deg(tilt), 1.0);
    }
  }
}

TEST(Sitl, TheMotionOnlySampleMatchesTheFullSolve) {
  // The sensors' sample expands the plate about the integrator's last evaluation and takes the
  // accelerations from its interpolant; a full sample solves the plant. Across a boost they agree
  // to 1e-6 rad in attitude and to 2e-2 m/s^2 (2 mg) in the plate IMU's specific force. The
  // residual is the interpolant's, largest where a 50 Hz frame steps the servo torque (1.4e-2
  // measured); it stays under the accelerometer's own noise (400 ug/sqrt(Hz) over the 44 Hz
  // DLPF: 3.3 mg rms) and its least count at 16 g (4.8 mg), so the firmware cannot tell.
  const dynamics::Plant& plant = testing::reference_plant();
  const FlightProfile p = altair_profile(2.0);
  SitlConfig sc;
  sc.controller = controller_config_for(plant.robot());
  sc.payload = dynamics::Payload::point(0.612);
  Sitl sitl(plant, p.base_motion(), sc);
  const Vector3d imu = plant.robot().imu_plate.p_mount_m;
  double worst_angle = 0.0, worst_f = 0.0;
  int compared = 0;
  while (sitl.time_s() < 6.0) {
    ASSERT_TRUE(sitl.tick());
    if (sitl.tick_count() % 37 != 0) continue;
    const dynamics::SimSample full = sitl.full_sample();
    const dynamics::SimSample& light = sitl.motion();
    worst_angle = std::max(worst_angle, Eigen::AngleAxisd(full.config.plate.R_BP.transpose() * light.config.plate.R_BP).angle());
    worst_f = std::max(worst_f, (full.specific_force_P(imu) - light.specific_force_P(imu)).norm());
    ++compared;
  }
  EXPECT_GT(compared, 100);
  EXPECT_LT(worst_angle, 1e-6);
  EXPECT_LT(worst_f, 2e-2);
}

TEST(Flight, TighterTolerancesAndTheSimbodyPlantGiveTheSameFlight) {
  // Pad, boost and the start of coast. The flight's tolerances (1e-4, 1e-6 rad) against 100
  // times tighter, and the fast plant against Simbody's: the tilts within 0.05 deg and the peak
  // servo torque within 1 % (the loop is chaotic in its last bits through the dead band and the
  // pulse quantisation, so not 1e-9).
  FlightCase c;
  c.name = "boost";
  c.profile = std::make_shared<const FlightProfile>(altair_profile(3.0));
  c.payload = dynamics::Payload::point(0.612);
  c.duration_s = 6.0;
  const FlightOutcome base = fly(testing::reference_plant(), c);
  ASSERT_TRUE(base.ok()) << base.error;
  FlightCase tight = c;
  tight.relative_tolerance *= 0.01;
  tight.angle_tolerance_rad *= 0.01;
  const FlightOutcome tighter = fly(testing::reference_plant(), tight);
  ASSERT_TRUE(tighter.ok()) << tighter.error;
  c.plant = dynamics::PlantKind::kSimbody;
  const FlightOutcome simbody = fly(testing::reference_plant(), c);
  ASSERT_TRUE(simbody.ok()) << simbody.error;
  for (const FlightOutcome* o : {&tighter, &simbody}) {
    EXPECT_NEAR(units::rad_to_deg(o->tilt_max_rad), units::rad_to_deg(base.tilt_max_rad), 0.05);
    EXPECT_NEAR(units::rad_to_deg(o->tilt_rms_rad), units::rad_to_deg(base.tilt_rms_rad), 0.05);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(o->servos[i].peak_torque_Nm, base.servos[i].peak_torque_Nm, 0.01 * std::abs(base.servos[i].peak_torque_Nm));
  }
}

// ---- Faults -----------------------------------------------------------------------------

struct FaultRun {
  FlightOutcome outcome;
  double tilt_end_deg = 0.0;
};

FaultRun fly_with(FaultSpec fault, double seconds = 8.0) {
  FlightCase c = pad_case(6.0, seconds);
  c.faults = {fault};
  FaultRun r{fly(testing::reference_plant(), c)};
  if (!r.outcome.samples.empty()) r.tilt_end_deg = units::rad_to_deg(r.outcome.samples.back().tilt_rad);
  return r;
}

void expect_safe(const FlightOutcome& o) {
  ASSERT_TRUE(o.ok()) << o.error;
  EXPECT_EQ(o.safety.pulses_out_of_range, 0);
  EXPECT_EQ(o.safety.non_finite_commands, 0);
}

TEST(Faults, ANanFromEitherImuIsCountedAndNeverReachesAServo) {
  for (int imu : {0, 1}) {
    const FaultRun r = fly_with({FaultKind::kImuNan, imu, 3.0, 0.2});
    expect_safe(r.outcome);
    EXPECT_GE(r.outcome.counters.imu_nan[imu], 39u);  // 200 ms at 200 Hz (one lost to the edge)
    EXPECT_LT(r.tilt_end_deg, 1.0);                   // and it recovers
  }
}

TEST(Faults, AStuckImuIsDetectedAndHeldThenRecovered) {
  const FaultRun r = fly_with({FaultKind::kImuStuck, 0, 3.0, 0.5});
  expect_safe(r.outcome);
  EXPECT_GT(r.outcome.counters.imu_stuck[0], 50u);
  EXPECT_GT(r.outcome.counters.imu_stale[0], 0u);
  EXPECT_LT(r.tilt_end_deg, 1.0);
}

TEST(Faults, ADropoutHoldsThenGoesSafeAndABusErrorStormIsRidden) {
  const FaultRun drop = fly_with({FaultKind::kImuDropout, 0, 3.0, 0.5});
  expect_safe(drop.outcome);
  EXPECT_GT(drop.outcome.counters.imu_stale[0], 50u);
  EXPECT_GT(drop.outcome.counters.safe_steps, 0u);  // 0.5 s > the 250 ms to safe mode
  EXPECT_GT(drop.outcome.bus_errors[0], 50u);
  EXPECT_LT(drop.tilt_end_deg, 1.0);
  const FaultRun noisy = fly_with({FaultKind::kImuBusErrors, 0, 3.0, 2.0});
  expect_safe(noisy.outcome);
  EXPECT_GT(noisy.outcome.bus_errors[0], 100u);       // a third of 2 s of reads
  EXPECT_EQ(noisy.outcome.counters.safe_steps, 0u);   // two reads in three are enough
  EXPECT_LT(noisy.tilt_end_deg, 1.0);
}

TEST(Faults, AStalledOrJammedServoSaturatesTheOthersAndIsRecordedAsSuch) {
  for (FaultKind k : {FaultKind::kServoStall, FaultKind::kServoJam}) {
    const FaultRun r = fly_with({k, 1, 3.0, INFINITY});
    expect_safe(r.outcome);
    // The firmware cannot see the servo; what it records is that it ran out of authority.
    if (k == FaultKind::kServoStall) {
      EXPECT_GT(r.outcome.counters.output_saturated, 100u);
      EXPECT_GT(r.tilt_end_deg, 3.0);  // leg2 gives way under the payload
    } else {
      // Jammed where it stood (level): the other two legs still level the plate about it.
      EXPECT_LT(r.tilt_end_deg, 2.0);
    }
  }
}

TEST(Faults, ABrownoutRestartsTheFirmwareWhichRealignsBeforeItActs) {
  const FaultRun r = fly_with({FaultKind::kBrownout, -1, 3.0, 0.3});
  expect_safe(r.outcome);
  EXPECT_EQ(r.outcome.counters.resets, 2u);  // power-on and after the brownout
  EXPECT_GE(r.outcome.counters.unaligned_steps, 2u * 40u - 2u);  // 200 ms to align, twice
  EXPECT_LT(r.tilt_end_deg, 1.0);
}

// ---- Tuning -----------------------------------------------------------------------------

TEST(Tuning, ZieglerNicholsAndCohenCoonIdentifyTheSameSymmetricLegs) {
  // The three legs are the same leg turned by 120 deg: their ultimate gains agree to 20 %
  // (the bisection's bracket is 1 %; the IMU mount and the sensor noise break the symmetry),
  // and the open-loop gain K, measured through the IMUs and the firmware's estimator while the
  // plate moves, is the kinematics' own within 5 % (the sensors' biases and noise).
  TuningCase c;
  c.name = "t";
  c.methods = {"ziegler_nichols", "cohen_coon"};
  c.payload = dynamics::Payload::point(0.612);
  const TuningOutcome o = tune(testing::reference_plant(), c);
  ASSERT_TRUE(o.ok()) << o.error;
  const auto& zn = o.methods[0].legs;
  const auto& cc = o.methods[1].legs;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(zn[i].ok && cc[i].ok) << zn[i].why << cc[i].why;
    EXPECT_NEAR(zn[i].ku / zn[0].ku, 1.0, 0.2);
    EXPECT_GT(zn[i].tu_s, 0.02);
    // The open-loop gain by kinematics alone: the plate pose for the stepped leg, its roll and
    // pitch through the firmware's estimator, the ball height's change over the step.
    const dynamics::Kinematics& kin = testing::reference_plant().kinematics();
    const control::ControllerConfig cfg = controller_config_for(testing::reference_robot());
    auto z_p = [&](double step) {
      Eigen::Vector3d q = Eigen::Vector3d::Zero();
      q[i] = step;
      const Eigen::Matrix3d R = kin.forward(q).config.plate.R_BP;
      control::Euler e;
      e.roll = static_cast<float>(std::atan2(R(2, 1), R(2, 2)));
      e.pitch = static_cast<float>(std::asin(-R(2, 0)));
      float z[3];
      control::ball_heights_B(e, cfg.geometry, z);
      return static_cast<double>(z[i]);
    };
    const double k_kinematic = (z_p(c.open_loop_step_rad) - z_p(0.0)) / c.open_loop_step_rad;
    EXPECT_NEAR(cc[i].k, k_kinematic, 0.05 * k_kinematic);
    // The rule, applied: Kp = Ku / 1.7, Ti = Tu / 2, Td = Tu / 8.
    EXPECT_NEAR(zn[i].gains.kp, zn[i].ku / 1.7, 1e-9);
    EXPECT_NEAR(zn[i].gains.ti_s(), zn[i].tu_s / 2.0, 1e-9);
    EXPECT_NEAR(zn[i].gains.td_s(), zn[i].tu_s / 8.0, 1e-9);
  }
  // The paper's abs(E) cannot level the plate; the signed error does.
  EXPECT_GT(std::abs(units::rad_to_deg(o.paper_error.final_tilt_rad)), 2.0);
  EXPECT_LT(std::abs(units::rad_to_deg(o.signed_error.final_tilt_rad)), 1.0);
  EXPECT_TRUE(o.signed_error.settled);
}

}  // namespace
}  // namespace stewie::loads
