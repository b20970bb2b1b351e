#pragma once
// Tuning studies: the paper's three ways of tuning the leg PIDs, repeated on the simulated
// plant with the flight firmware in the loop (loads/loop/sitl.h), on the pad with the payload:
//
//   ziegler_nichols  per leg, proportional only (the other legs held), the gain raised by
//                    bisection until the oscillation after a kick neither grows nor decays:
//                    the ultimate gain Ku and period Tu; the paper's rule Kp = Ku / 1.7,
//                    Ti = Tu / 2, Td = Tu / 8.
//   cohen_coon       per leg, open loop (all legs held, the firmware only estimating): a
//                    servo step, the ball height's response fitted by a first order plus dead
//                    time through the paper's two points, tau_m = 1.5 (t2 - t1) and
//                    tau_d = t2 - tau_m (t1, t2: 28.3 % and 63.2 % of the final change), then
//                    the Cohen-Coon PID rule.
//   custom           the paper's starting point, Kp = Ki = 0.5, Kd = 0.
//
// Each gain set then flies a closed-loop step: the base tilts by step_deg in 50 ms, and the
// plate's true tilt gives the overshoot and the settling time. The same step with the
// paper's |E| error and the signed error compares the two.
//
// Units: the firmware's PID takes the height error in m and gives the servo angle in rad. The
// paper's gains have no units; this study reads them as degrees of servo per millimetre of
// height (its output is the servo angle, its input the height error, both in the units a
// hobby servo and a CAD model use), so 1 deg/mm = 17.45 rad/m. Reports show both.

#include <string>
#include <vector>

#include "geometry/units.h"
#include "loads/analysis.h"
#include "loads/archive.h"
#include "loads/loop/sitl.h"

namespace stewie::loads {

/// Paper units (deg/mm, deg/(mm s), deg s/mm) from SI (rad/m ...): the factor is the same,
/// degrees per radian times metres per millimetre.
inline constexpr double kPaperGainPerSi = units::rad_to_deg(1.0) * units::mm_to_m(1.0);

struct TuningCase {
  std::string name;
  std::vector<std::string> methods = {"ziegler_nichols", "cohen_coon", "custom"};
  dynamics::Payload payload;
  dynamics::PlantKind plant = dynamics::PlantKind::kFast;
  uint64_t seed = 1;
  double step_deg = 2.0;           ///< the closed-loop step: the base tilts by this
  double settle_band = 0.05;       ///< settled within this fraction of the step
  double open_loop_step_rad = 0.1; ///< the Cohen-Coon servo step
  double factor_of_safety = 1.5;
};

struct LegGains {
  double kp = 0.0, ki = 0.0, kd = 0.0;  ///< SI: rad/m, rad/(m s), rad s/m
  double ti_s() const { return ki > 0.0 ? kp / ki : 0.0; }
  double td_s() const { return kp > 0.0 ? kd / kp : 0.0; }
};
template <class A>
void io(A& a, LegGains& x) { fields(a, x.kp, x.ki, x.kd); }


struct LegIdentification {
  std::string leg;
  // Ziegler-Nichols
  double ku = 0.0, tu_s = 0.0;  ///< rad/m, s
  // Cohen-Coon
  double k = 0.0, tau_d_s = 0.0, tau_m_s = 0.0, t1_s = 0.0, t2_s = 0.0;  ///< k in m/rad
  LegGains gains;
  bool ok = true;
  std::string why;  ///< when !ok
};
template <class A>
void io(A& a, LegIdentification& x) {
  fields(a, x.leg, x.ku, x.tu_s, x.k, x.tau_d_s, x.tau_m_s, x.t1_s, x.t2_s, x.gains, x.ok, x.why);
}


struct StepResponse {
  std::string label;           ///< "ziegler_nichols", "paper |E|", ...
  std::vector<LegGains> gains;
  control::ErrorMode mode = control::ErrorMode::kSigned;
  double overshoot = 0.0;      ///< fraction of the step, beyond the tilt held before the step
  double settling_s = 0.0;     ///< from the step to the last exit from the band around it (inf: never)
  double final_tilt_rad = 0.0; ///< mean over the last second (against the local vertical)
  bool settled = false;
  uint32_t saturated_steps = 0;
  double peak_servo_torque_Nm = 0.0;
  std::vector<double> t_s, tilt_rad;  ///< the signed tilt about the step's axis, at 200 Hz
};
template <class A>
void io(A& a, StepResponse& x) {
  fields(a, x.label, x.gains, x.mode, x.overshoot, x.settling_s, x.final_tilt_rad, x.settled, x.saturated_steps,
         x.peak_servo_torque_Nm, x.t_s, x.tilt_rad);
}


struct TuningMethodResult {
  std::string method;
  std::vector<LegIdentification> legs;
  StepResponse step;
};
template <class A>
void io(A& a, TuningMethodResult& x) { fields(a, x.method, x.legs, x.step); }


/// The paper's printed values, per leg (Tables 6 and 8), for the report beside ours.
struct PaperTuningRow {
  double ku, tu, kp, ti, td;  // Ziegler-Nichols (Table 6)
};
struct PaperCohenCoonRow {
  double k, tau_d, tau_m, kp, ti, td;  // Cohen-Coon (Table 8)
};
const PaperTuningRow* paper_ziegler_nichols();  ///< 3 rows
const PaperCohenCoonRow* paper_cohen_coon();    ///< 3 rows

/// Its results are shipped between processes with the fields STEWIE_OUTCOME_FIELDS lists in its .cpp: a field added here
/// is added there too.
struct TuningOutcome : Outcome {
  void save_results(ArchiveWriter& a) const override;
  void load_results(ArchiveReader& a) override;
  TuningCase input;
  std::vector<TuningMethodResult> methods;
  StepResponse paper_error;   ///< the firmware's gains with E = |Z_o - Z_p|
  StepResponse signed_error;  ///< the same with the signed error
  double wall_s = 0.0;
};

TuningOutcome tune(const dynamics::Plant& plant, const TuningCase& c, Progress* progress = nullptr);

class TuningAnalysis final : public Analysis {
 public:
  /// The `type:` of its cases in a study, in its outcomes and in report.json.
  static constexpr const char* kType = "tuning";
  explicit TuningAnalysis(TuningCase c) : case_(std::move(c)) {}
  const std::string& name() const override { return case_.name; }
  const char* type() const override { return kType; }
  std::unique_ptr<Outcome> blank_outcome(const RunContext&) const override {
    return make_blank_outcome<TuningOutcome>(case_, type());
  }
  std::unique_ptr<Outcome> run(const RunContext& context) const override;

 private:
  TuningCase case_;
};

}  // namespace stewie::loads
