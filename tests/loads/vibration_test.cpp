// Vibration against independent answers: the GEVS levels' Grms, closed-form frequencies, the
// servo gain's square-root law, the effective-mass sum rule, the quasi-static limit of a sine
// sweep against the statics, the free response's spectrum against the modes, and a random
// time history through the simulator against the frequency-domain RMS.
#include <gtest/gtest.h>

#include <fftw3.h>

#include <cmath>
#include <complex>

#include "dynamics/servo_model.h"
#include "geometry/units.h"
#include "loads/vibration/modal.h"
#include "loads/vibration/random_vibration.h"
#include "loads/vibration/sine_sweep.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Vector3d;
using units::kStandardGravity_mps2;

TEST(Psd, GevsLevelsHaveTheirStandardGrms) {
  // GSFC-STD-7000A prints 14.1 (qualification), 10.0 (acceptance, 3 dB lower) and 6.8 Grms
  // (workmanship); the exact log-log integral must round to them.
  EXPECT_NEAR(Psd::gevs_qualification().grms(), 14.1, 0.05);
  EXPECT_NEAR(Psd::gevs_acceptance().grms(), 10.0, 0.05);
  EXPECT_NEAR(Psd::gevs_workmanship().grms(), 6.8, 0.05);
  EXPECT_NEAR(Psd::gevs_acceptance().grms(), Psd::gevs_qualification().grms() / std::sqrt(2.0), 1e-12);
  // The slopes: +6 dB/oct from 0.026 at 20 Hz gives 0.16 at 50 Hz.
  EXPECT_NEAR(Psd::gevs_qualification().at(35.0), 0.026 * std::pow(35.0 / 20.0, std::log(0.16 / 0.026) / std::log(2.5)), 1e-12);
  EXPECT_NEAR(Psd::gevs_qualification().at(400.0), 0.16, 1e-12);
}

TEST(Psd, ASynthesisedSeriesHasTheSpectrumsMeanSquare) {
  // The amplitudes are deterministic (only the phases are random), so the mean square is the
  // sum of the bins' S df: within 1 % of the continuous integral for 0.06 Hz bins.
  const Psd psd = Psd::gevs_workmanship();
  const std::vector<double> x = synthesize(psd, 4096.0, 65536, 7);
  double ms = 0.0;
  for (double v : x) ms += v * v;
  EXPECT_NEAR(std::sqrt(ms / x.size()), psd.grms(), 0.01 * psd.grms());
}

// A robot whose servos are linear (no dead band) and whose structure is rigid: the linear
// model and the plants are then the same equations.
dynamics::Robot linear_robot(double back_emf_cut = 1.0, double gain = 0.0) {
  const dynamics::Robot& ref = testing::reference_robot();
  dynamics::ServoSpec s = ref.servo;
  s.deadband_us = 0.0;
  s.no_load_speed_radps *= back_emf_cut;  // a faster motor: less back-EMF damping
  if (gain > 0) s.position_gain_Nm_per_rad = gain;
  return dynamics::RobotBuilder(ref).servo(s).structure(dynamics::Structure{}).build();
}

VibrationBase pad(double n_g = 1.0, double payload = 0.612) {
  VibrationBase b;
  b.gravity_B_mps2 = Vector3d(0, 0, -n_g * kStandardGravity_mps2);
  b.payload = dynamics::Payload::point(payload);
  return b;
}

TEST(Modal, TheHeaveFrequencyIsTheHandFormulaForLightLinks) {
  // Light links, no rotor, zero g: sqrt(3 k / (r^2 m)) / 2 pi (as in the plant test). The
  // linearisation is exact to its finite differences (1e-9); the 1 mg links shift it by ~1e-6.
  dynamics::ServoSpec s = dynamics::sg90_servo();
  s.rotor_inertia_kgm2 = 0.0;
  const double k = s.position_gain_Nm_per_rad, m = 0.5, r = 0.015;
  const dynamics::Plant plant(testing::stewie_like(1e-6, 1e-6, m, s).build());
  ModalCase c;
  c.name = "heave";
  c.base = pad(0.0, 0.0);
  const ModalOutcome out = modal_analysis(plant, c);
  ASSERT_TRUE(out.ok()) << out.error;
  ASSERT_EQ(out.dof, 3);
  const double hand = std::sqrt(3.0 * k / (r * r * m)) / (2.0 * units::kPi);
  // The heave mode is the one with effective mass along z.
  const auto heave = std::max_element(out.modes.begin(), out.modes.end(),
                                      [](const auto& a, const auto& b) { return a.effective_mass[2] < b.effective_mass[2]; });
  EXPECT_NEAR(heave->frequency_Hz, hand, 1e-5 * hand);
  EXPECT_NEAR(heave->effective_mass[2], m, 1e-4 * m);  // the whole plate heaves
}

TEST(SineSweep, TheRotorSplitsTheTorqueBetweenMotorAndGearsAsTwoInertiasDo) {
  // A two-inertia system per leg: the rotor J_r (the motor's inertia reflected through an ideal
  // gear) on the motor side, driven by the servo loop (gain k, back-EMF damping c), and through
  // the rigid output shaft its share of the heaving plate, J_L = m r^2 / 3 (light links at home:
  // cranks level, rods vertical, so a heave dz turns each crank by dz / r), zero g. For a base
  // acceleration a e^(i w t) along +z (q > 0 raises the crank tip):
  //   (J_r + J_L) q'' + c q' + k q = -(m r / 3) a
  //   tau_motor = -(k + i w c) q                   (the servo law: what stalls or back-drives)
  //   tau_gear  = tau_motor - J_r q'' = tau_motor + J_r w^2 q   (what the gears carry)
  // so f_n = sqrt(k / (J_r + J_L)) / 2 pi and tau_gear / tau_motor = 1 - J_r w^2 / (k + i w c):
  // equal at low frequency, apart above f_n, where the rotor's inertia torque is carried by the
  // gears. The 1 mg links and the linearisation's differences (1e-9) leave 1e-5.
  dynamics::ServoSpec s = dynamics::sg90_servo();
  s.deadband_us = 0.0;
  const double k = s.position_gain_Nm_per_rad, c = s.damping_Nms_per_rad + s.back_emf_damping_Nms_per_rad();
  const double J_r = s.rotor_inertia_kgm2, m = 0.5, r = 0.015, J_L = m * r * r / 3.0;
  ASSERT_GT(J_r, J_L);  // the SG-90's rotor outweighs its share of a 0.5 kg plate: the split is large
  const dynamics::Plant plant(testing::stewie_like(1e-6, 1e-6, m, s).build());
  VibrationBase base = pad(0.0, 0.0);
  ModalCase mc;
  mc.name = "two-inertia";
  mc.base = base;
  const ModalOutcome modes = modal_analysis(plant, mc);
  ASSERT_TRUE(modes.ok()) << modes.error;
  const auto heave = std::max_element(modes.modes.begin(), modes.modes.end(),
                                      [](const auto& a, const auto& b) { return a.effective_mass[2] < b.effective_mass[2]; });
  const double w_n = std::sqrt(k / (J_r + J_L));
  EXPECT_NEAR(heave->frequency_Hz, w_n / (2.0 * units::kPi), 1e-5 * w_n / (2.0 * units::kPi));

  const dynamics::LinearModel model = linearize_case(plant, base);
  ASSERT_TRUE(model.ok) << model.error;
  namespace lo = dynamics::linear_output;
  using C = std::complex<double>;
  for (const double ratio : {0.2, 1.0, 3.0}) {
    const double w = ratio * w_n;
    const C q = -(m * r / 3.0) / (k - w * w * (J_r + J_L) + C(0, w * c));
    const C motor = -(k + C(0, w * c)) * q, gear = motor + J_r * w * w * q;
    const Eigen::VectorXcd y = frequency_response(model, Excitation::translation(Vector3d::UnitZ()), w / (2.0 * units::kPi));
    std::printf("  f/f_n %.1f: motor %.5f%+.5fi (closed form %.5f%+.5fi), gears %.5f%+.5fi (%.5f%+.5fi) N m per m/s^2\n",
                ratio, y[lo::kServoTorque].real(), y[lo::kServoTorque].imag(), motor.real(), motor.imag(),
                y[lo::kGearTorque].real(), y[lo::kGearTorque].imag(), gear.real(), gear.imag());
    for (int i = 0; i < dynamics::kNumLegs; ++i) {
      EXPECT_LT(std::abs(y[lo::kServoTorque + i] - motor), 1e-5 * std::abs(motor)) << "leg " << i << " at " << ratio << " f_n";
      EXPECT_LT(std::abs(y[lo::kGearTorque + i] - gear), 1e-5 * std::abs(gear)) << "leg " << i << " at " << ratio << " f_n";
    }
  }
  // The split is real: at 3 f_n the gears carry about twice the motor's torque (1.9 x: the
  // back-EMF damping keeps the motor's own torque up).
  const Eigen::VectorXcd y3 = frequency_response(model, Excitation::translation(Vector3d::UnitZ()), 3.0 * w_n / (2.0 * units::kPi));
  EXPECT_GT(std::abs(y3[lo::kGearTorque]), 1.5 * std::abs(y3[lo::kServoTorque]));
}

TEST(Modal, FourTimesTheServoGainDoublesTheServoModes) {
  // With rigid links and joints and no preload (zero g), every mode is a servo mode whose
  // stiffness is the servo gain: f ~ sqrt(kp).
  const dynamics::Plant soft(linear_robot(1.0, 2.0)), stiff(linear_robot(1.0, 8.0));
  ModalCase c;
  c.name = "gain";
  c.base = pad(0.0);
  const ModalOutcome a = modal_analysis(soft, c), b = modal_analysis(stiff, c);
  ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
  ASSERT_EQ(a.modes.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.modes[i].frequency_Hz / a.modes[i].frequency_Hz, 2.0, 1e-6) << i;
}

TEST(Modal, WithACompliantStructureTheEffectiveMassesSumToTheMovingMass) {
  // With every joint compliant nothing is held by a constraint, so each base translation is a
  // combination of the modes and its effective masses sum to the whole moving mass (robot and
  // payload). With rigid joints the constraints carry part of it. Round-off: 1e-9.
  const dynamics::Plant& plant = testing::reference_plant();
  ASSERT_TRUE(plant.robot().structure.joints && plant.robot().structure.links);
  ModalCase c;
  c.name = "sum";
  c.base = pad();
  const ModalOutcome out = modal_analysis(plant, c);
  ASSERT_TRUE(out.ok()) << out.error;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.effective_mass_sum[k], out.moving_mass_kg, 1e-9 * out.moving_mass_kg) << k;
  const ModalOutcome rigid = modal_analysis(dynamics::Plant(linear_robot()), c);
  EXPECT_LT(rigid.effective_mass_sum[0], 0.5 * rigid.moving_mass_kg);
}

TEST(SineSweep, AtLowFrequencyTheServoTorqueFollowsTheStatics) {
  // Far below every mode the response is quasi-static: 1 g more along z changes each servo's
  // torque by what the compliant statics says (central difference of two quasi-static cases,
  // +-0.01 g). The plate moves with the base (no relative acceleration).
  const dynamics::Plant plant(linear_robot());
  SineSweepCase s;
  s.name = "slow";
  s.base = pad();
  s.amplitude_g = {{0.01, 1.0}};
  s.f_min_Hz = 0.01, s.f_max_Hz = 0.02;
  s.points_per_decade = 10;
  const SineSweepOutcome out = sine_sweep(plant, s);
  ASSERT_TRUE(out.ok()) << out.error;
  auto torque = [&](double n) {
    QuasiStaticCase q;
    q.name = "q";
    q.gravity_B_mps2 = Vector3d(0, 0, -n * kStandardGravity_mps2);
    q.payload = dynamics::Payload::point(0.612);
    q.compliant = true;
    const QuasiStaticOutcome r = evaluate(plant, q);
    EXPECT_TRUE(r.compliant && r.compliant->equilibrium);
    return Vector3d(r.servos[0].torque_Nm, r.servos[1].torque_Nm, r.servos[2].torque_Nm);
  };
  const Vector3d dtau = (torque(1.01) - torque(0.99)) / 0.02;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.servo_torque_Nm[i].front(), std::abs(dtau[i]), 1e-5 * std::abs(dtau[i]));
  EXPECT_LT(out.plate_rel_accel_g.front(), 1e-4);
}

// The spectrum's peak nearest f, refined by a parabola through the three bins around it.
double peak_near(const std::vector<double>& x, double dt, double f, double window) {
  const int n = static_cast<int>(x.size());
  fftw_complex* X = fftw_alloc_complex(n / 2 + 1);
  std::vector<double> in(x);
  const fftw_plan plan = fftw_plan_dft_r2c_1d(n, in.data(), X, FFTW_ESTIMATE);
  fftw_execute(plan);
  const double df = 1.0 / (n * dt);
  int best = -1;
  double best_a = 0.0;
  std::vector<double> a(n / 2 + 1);
  for (int k = 0; k <= n / 2; ++k) a[k] = std::hypot(X[k][0], X[k][1]);
  for (int k = 1; k < n / 2; ++k) {
    if (std::abs(k * df - f) > window) continue;
    if (a[k] > best_a && a[k] >= a[k - 1] && a[k] >= a[k + 1]) best = k, best_a = a[k];
  }
  fftw_destroy_plan(plan);
  fftw_free(X);
  if (best < 0) return NAN;
  const double d = 0.5 * (a[best - 1] - a[best + 1]) / (a[best - 1] - 2 * a[best] + a[best + 1]);
  return (best + d) * df;
}

TEST(Modal, TheFreeResponsesSpectrumPeaksAtTheModes) {
  // The fast plant (the same mechanism, integrated in time), released from its loaded
  // equilibrium with a small kick, rings at its modes. With the back-EMF damping cut tenfold
  // (zeta ~ 0.05) the peaks are sharp: 12 s at 2 kHz resolve 0.08 Hz, and the damped peak sits
  // zeta^2 / 2 = 0.1 % below the undamped frequency: 1 % holds both.
  const dynamics::Plant plant(linear_robot(10.0));
  ModalCase c;
  c.name = "free";
  c.base = pad();
  const ModalOutcome modes = modal_analysis(plant, c);
  ASSERT_TRUE(modes.ok()) << modes.error;
  ASSERT_EQ(modes.modes.size(), 3u);
  dynamics::SimSetup setup;
  setup.payload = c.base.payload;
  setup.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::constant(-c.base.gravity_B_mps2));
  setup.initial = modes.equilibrium;
  setup.initial_command_rad = plant.kinematics().inverse(0, 0, 0).config.servo_rad;
  setup.initial_rate_radps = Vector3d(0.02, -0.015, 0.006);
  auto sim = plant.simulator(dynamics::PlantKind::kFast, setup);
  const double dt = 5e-4;
  std::vector<double> z, roll, pitch;
  for (int k = 1; k <= 24000; ++k) {
    ASSERT_TRUE(sim->advance_to(k * dt)) << sim->error();
    const dynamics::SimSample s = sim->sample();
    z.push_back(s.config.plate.p_BP_B.z());
    const Vector3d rpy = dynamics::rpy_from_rotation(s.config.plate.R_BP);
    roll.push_back(rpy.x()), pitch.push_back(rpy.y());
  }
  for (auto* v : {&z, &roll, &pitch}) {
    double mean = 0.0;
    for (double x : *v) mean += x / v->size();
    for (double& x : *v) x -= mean;
  }
  const double heave = modes.modes[0].effective_mass[2] > modes.modes[1].effective_mass[2] ? modes.modes[0].frequency_Hz
                                                                                             : modes.modes[1].frequency_Hz;
  double tilt = 0.0;
  for (const auto& m : modes.modes)
    if (m.effective_mass[2] < 1e-6) tilt = m.frequency_Hz;
  EXPECT_NEAR(peak_near(z, dt, heave, 3.0), heave, 0.01 * heave);
  const double f_roll = peak_near(roll, dt, tilt, 3.0), f_pitch = peak_near(pitch, dt, tilt, 3.0);
  EXPECT_NEAR(std::isfinite(f_roll) ? f_roll : f_pitch, tilt, 0.01 * tilt);
}

TEST(RandomVibration, ATimeHistoryThroughThePlantHasTheFrequencyDomainRms) {
  // A base acceleration synthesised from a flat 10-400 Hz ASD (small enough that the servos
  // stay linear), fed to the fast plant as a base-motion series at 2048 Hz for 16 s: the RMS of
  // each servo's torque and of the plate's vertical acceleration (after the first second)
  // matches the frequency-domain answer. The response's bandwidth (the 20-24 Hz servo modes,
  // zeta ~ 0.5) over 15 s gives a statistical spread of a few percent; 10 % is about 3 sigma.
  const dynamics::Plant plant(linear_robot());
  RandomVibrationCase c;
  c.name = "random";
  c.base = pad();
  c.psd = Psd({{10.0, 2e-4}, {400.0, 2e-4}}, "flat");
  const RandomVibrationOutcome fd = random_vibration(plant, c);
  ASSERT_TRUE(fd.ok()) << fd.error;
  const double fs = 2048.0;
  const int n = 32768;
  const std::vector<double> a_g = synthesize(c.psd, fs, n, 11);
  std::vector<dynamics::BaseSample> samples;
  for (int k = 0; k < n; ++k) {
    dynamics::BaseSample s;
    s.t_s = k / fs;
    s.f_B_mps2 = Vector3d(0, 0, (1.0 + a_g[k]) * kStandardGravity_mps2);
    samples.push_back(s);
  }
  dynamics::SimSetup setup;
  setup.payload = c.base.payload;
  setup.base = std::make_shared<const dynamics::BaseMotion>(dynamics::BaseMotion::from_samples(samples, "synthesised"));
  ModalCase m;
  m.name = "eq";
  m.base = c.base;
  setup.initial = modal_analysis(plant, m).equilibrium;
  setup.initial_command_rad = plant.kinematics().inverse(0, 0, 0).config.servo_rad;
  auto sim = plant.simulator(dynamics::PlantKind::kFast, setup);
  std::vector<double> tau[3], az;
  for (int k = 1; k < n; k += 2) {
    ASSERT_TRUE(sim->advance_to(k / fs)) << sim->error();
    if (k / fs < 1.0) continue;
    const dynamics::SimSample s = sim->sample();
    for (int i = 0; i < 3; ++i) tau[i].push_back(s.servo_torque_Nm[i]);
    az.push_back(s.plate.a_BP_B.z() + s.base.f_B_mps2.z());
  }
  auto rms = [](const std::vector<double>& v) {
    double mean = 0.0, ms = 0.0;
    for (double x : v) mean += x / v.size();
    for (double x : v) ms += (x - mean) * (x - mean) / v.size();
    return std::sqrt(ms);
  };
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rms(tau[i]), fd.servos[i].torque_rms_Nm, 0.10 * fd.servos[i].torque_rms_Nm) << i;
  EXPECT_NEAR(rms(az) / kStandardGravity_mps2, fd.plate_accel_grms.z(), 0.10 * fd.plate_accel_grms.z());
}

}  // namespace
}  // namespace stewie::loads
