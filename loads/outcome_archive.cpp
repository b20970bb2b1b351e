#include "loads/outcome_archive.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "geometry/mesh.h"
#include "loads/statics/clearance_sweep.h"
#include "loads/flight/flight.h"
#include "loads/vibration/modal.h"
#include "loads/statics/quasi_static.h"
#include "loads/vibration/random_vibration.h"
#include "loads/vibration/sine_sweep.h"
#include "loads/transient/transient.h"
#include "loads/flight/tuning.h"

namespace stewie::loads {
namespace {

// One archive type writes, the other reads; the io() functions below take either, so each
// struct's field list is written once for both directions.
class Writer {
 public:
  static constexpr bool kLoading = false;
  template <class T>
  void raw(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    out.append(p, sizeof(T));
  }
  void bytes(const char* p, std::size_t n) { out.append(p, n); }
  std::string out;
  std::map<const void*, std::uint32_t> shared_ids;  // meshes written so far: 1, 2, ...
};

class Reader {
 public:
  static constexpr bool kLoading = true;
  explicit Reader(std::string_view in) : in_(in) {}
  template <class T>
  void raw(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  void bytes(char* p, std::size_t n) {
    need(n);
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  bool done() const { return pos_ == in_.size(); }
  std::vector<std::shared_ptr<const void>> shared;  // meshes read so far, by id - 1

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n) throw std::runtime_error("outcome archive: truncated (fewer bytes than its fields)");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

// ---- Declarations first: every io() sees every other, whatever the order of definition. --

template <class A, class T, std::enable_if_t<std::is_arithmetic_v<T> || std::is_enum_v<T>, int> = 0>
void io(A& a, T& v);
template <class A>
void io(A& a, std::string& s);
template <class A, class T>
void io(A& a, std::vector<T>& v);
template <class A, class T, std::size_t N>
void io(A& a, std::array<T, N>& v);
template <class A, class T, std::size_t N>
void io(A& a, T (&v)[N]);
template <class A, class T>
void io(A& a, std::optional<T>& v);
template <class A, class T, class U>
void io(A& a, std::pair<T, U>& v);
template <class A, class S, int R, int C, int O, int MR, int MC>
void io(A& a, Eigen::Matrix<S, R, C, O, MR, MC>& m);
template <class A>
void io(A& a, Eigen::Isometry3d& x);
template <class A>
void io(A& a, std::shared_ptr<const geometry::TriangleMesh>& mesh);

// Every struct an outcome holds, with the fields it ships.
#define STEWIE_IO(T) \
  template <class A> \
  void io(A& a, T& x)
STEWIE_IO(Failure);
STEWIE_IO(Governing);
STEWIE_IO(Sizing);
STEWIE_IO(dynamics::PlatePose);
STEWIE_IO(dynamics::Configuration);
STEWIE_IO(dynamics::JointReaction);
STEWIE_IO(ServoMargin);
STEWIE_IO(Capacity);
STEWIE_IO(LinkSection);
STEWIE_IO(Buckling);
STEWIE_IO(LinkResult);
STEWIE_IO(ShaftResult);
STEWIE_IO(JointCheck);
STEWIE_IO(CaseChecks);
STEWIE_IO(CompliantResult);
STEWIE_IO(TransientSample);
STEWIE_IO(TransientServoPeak);
STEWIE_IO(TransientJointPeak);
STEWIE_IO(PlantSelfCheck);
STEWIE_IO(BodyShape);
STEWIE_IO(ModeResult);
STEWIE_IO(SkeletonSegment);
STEWIE_IO(ScenePart);
STEWIE_IO(SweepPeak);
STEWIE_IO(RandomServo);
STEWIE_IO(RandomJoint);
STEWIE_IO(MilesCheck);
STEWIE_IO(EnvelopeBest);
STEWIE_IO(EnvelopePoint);
STEWIE_IO(EnvelopeServo);
STEWIE_IO(EnvelopeJoint);
STEWIE_IO(EnvelopeLink);
STEWIE_IO(EnvelopeSelfCheck);
STEWIE_IO(EnvelopePartial);
STEWIE_IO(FlightPhaseStats);
STEWIE_IO(FlightServoPeak);
STEWIE_IO(FlightJointPeak);
STEWIE_IO(control::FaultCounters);
STEWIE_IO(PulseSafety);
STEWIE_IO(FlightSample);
STEWIE_IO(FlightOutcome::Findings);
STEWIE_IO(FlightEvent);
STEWIE_IO(PilCost);
STEWIE_IO(LegGains);
STEWIE_IO(LegIdentification);
STEWIE_IO(StepResponse);
STEWIE_IO(TuningMethodResult);

template <class A, class... T>
void fields(A& a, T&... f) {
  (io(a, f), ...);
}

// ---- Leaves and containers ------------------------------------------------------------

template <class A, class T, std::enable_if_t<std::is_arithmetic_v<T> || std::is_enum_v<T>, int>>
void io(A& a, T& v) {
  a.raw(v);
}
template <class A>
void io(A& a, std::string& s) {
  std::uint64_t n = s.size();
  a.raw(n);
  if constexpr (A::kLoading) s.resize(n);
  a.bytes(s.data(), n);
}
template <class A, class T>
void io(A& a, std::vector<T>& v) {
  std::uint64_t n = v.size();
  a.raw(n);
  if constexpr (A::kLoading) {
    v.clear();
    v.resize(n);
  }
  for (auto& e : v) io(a, e);
}
template <class A, class T, std::size_t N>
void io(A& a, std::array<T, N>& v) {
  for (auto& e : v) io(a, e);
}
template <class A, class T, std::size_t N>
void io(A& a, T (&v)[N]) {
  for (auto& e : v) io(a, e);
}
template <class A, class T>
void io(A& a, std::optional<T>& v) {
  bool has = v.has_value();
  a.raw(has);
  if constexpr (A::kLoading) {
    if (has) v.emplace();
    else v.reset();
  }
  if (has) io(a, *v);
}
template <class A, class T, class U>
void io(A& a, std::pair<T, U>& v) {
  io(a, v.first);
  io(a, v.second);
}
template <class A, class S, int R, int C, int O, int MR, int MC>
void io(A& a, Eigen::Matrix<S, R, C, O, MR, MC>& m) {
  std::int64_t rows = m.rows(), cols = m.cols();
  a.raw(rows);
  a.raw(cols);
  if constexpr (A::kLoading) {
    if ((R != Eigen::Dynamic && rows != R) || (C != Eigen::Dynamic && cols != C)) {
      throw std::runtime_error("outcome archive: a fixed-size matrix of another size");
    }
    m.resize(rows, cols);
  }
  for (Eigen::Index i = 0; i < m.size(); ++i) io(a, m.data()[i]);
}
template <class A>
void io(A& a, Eigen::Isometry3d& x) {
  Eigen::Matrix4d m = x.matrix();
  io(a, m);
  if constexpr (A::kLoading) x.matrix() = m;
}
// Meshes by value, each once: parts that share a mesh (the three legs' cranks) share it again
// on the other side, as the glTF writer expects (it writes a shared mesh once). An id: 0 for
// none, the next new one followed by the mesh, or one already sent.
template <class A>
void io(A& a, std::shared_ptr<const geometry::TriangleMesh>& mesh) {
  std::uint32_t id = 0;
  if constexpr (A::kLoading) {
    a.raw(id);
    if (id == 0) return mesh.reset();
    if (id <= a.shared.size()) {
      mesh = std::static_pointer_cast<const geometry::TriangleMesh>(a.shared[id - 1]);
      return;
    }
    if (id != a.shared.size() + 1) throw std::runtime_error("outcome archive: a mesh out of order");
    geometry::TriangleMesh m;
    fields(a, m.name, m.vertices, m.triangles);
    mesh = std::make_shared<const geometry::TriangleMesh>(std::move(m));
    a.shared.push_back(mesh);
  } else {
    if (!mesh) return a.raw(id);
    const auto [at, is_new] = a.shared_ids.emplace(mesh.get(), static_cast<std::uint32_t>(a.shared_ids.size() + 1));
    id = at->second;
    a.raw(id);
    if (!is_new) return;
    auto& m = const_cast<geometry::TriangleMesh&>(*mesh);  // a Writer only reads it
    fields(a, m.name, m.vertices, m.triangles);
  }
}

// ---- The structs: every field, in declaration order ------------------------------------

STEWIE_IO(Failure) { fields(a, x.check, x.name, x.margin); }
STEWIE_IO(Governing) { fields(a, x.check, x.name, x.margin, x.failures); }
STEWIE_IO(Sizing) { fields(a, x.servo_torque_needed_Nm, x.max_payload_kg, x.max_payload_limited_by); }
STEWIE_IO(dynamics::PlatePose) { fields(a, x.p_BP_B, x.R_BP); }
STEWIE_IO(dynamics::Configuration) { fields(a, x.servo_rad, x.elbow_rad, x.plate); }
STEWIE_IO(dynamics::JointReaction) { fields(a, x.id, x.p_BJ_B, x.axis_B, x.force_B_N, x.moment_B_Nm); }
STEWIE_IO(ServoMargin) {
  fields(a, x.name, x.torque_Nm, x.stall_torque_Nm, x.margin, x.deflection_rad, x.gear_torque_Nm, x.gear_strength_Nm,
         x.gear_margin);
}
STEWIE_IO(Capacity) {
  fields(a, x.rated, x.basis, x.includes_factor_of_safety, x.allowable_N, x.applied_N, x.lateral_N, x.applied_where, x.margin,
         x.model_limited_N, x.limiting);
}
STEWIE_IO(LinkSection) { fields(a, x.s_m, x.axial_N, x.shear_N, x.torsion_Nm, x.bending_Nm, x.von_mises_Pa); }
STEWIE_IO(Buckling) {
  fields(a, x.critical_N, x.compression_N, x.margin, x.slenderness, x.transition_slenderness, x.formula);
}
STEWIE_IO(LinkResult) {
  fields(a, x.name, x.length_m, x.sections, x.has_section, x.max_von_mises_Pa, x.yield_Pa, x.ultimate_Pa, x.margin_yield,
         x.margin_ultimate, x.buckling);
}
STEWIE_IO(ShaftResult) { fields(a, x.name, x.bending_Nm, x.torsion_Nm, x.von_mises_Pa, x.margin_yield, x.margin_ultimate); }
STEWIE_IO(JointCheck) { fields(a, x.name, x.check, x.applied_N, x.allowable_N, x.margin); }
STEWIE_IO(CaseChecks) {
  fields(a, x.equilibrium_residual, x.plate_free_reaction_N, x.constraint_error_m, x.locked_conditioning,
         x.compliant_residual_Nm);
}
STEWIE_IO(CompliantResult) {
  fields(a, x.equilibrium, x.reason, x.back_driven_rest, x.commanded, x.iterations, x.sag_m, x.tilt_change_rad);
}
STEWIE_IO(TransientSample) {
  fields(a, x.t_s, x.p_BP_B, x.rpy_rad, x.servo_rad, x.command_rad, x.rate_radps, x.torque_Nm, x.joint_force_B_N,
         x.gear_torque_Nm);
}
STEWIE_IO(TransientServoPeak) {
  fields(a, x.name, x.torque_Nm, x.at_s, x.margin, x.saturated_s, x.max_deflection_rad, x.min_angle_rad, x.max_angle_rad,
         x.beyond_travel, x.gear_torque_Nm, x.gear_at_s, x.gear_margin);
}
STEWIE_IO(TransientJointPeak) { fields(a, x.name, x.force_N, x.at_s); }
STEWIE_IO(PlantSelfCheck) { fields(a, x.against, x.sampled, x.worst_relative_difference); }
STEWIE_IO(BodyShape) { fields(a, x.body, x.translation_m, x.rotation_rad); }
STEWIE_IO(ModeResult) { fields(a, x.frequency_Hz, x.damping_ratio, x.effective_mass, x.shape, x.in_band); }
STEWIE_IO(SkeletonSegment) { fields(a, x.a_B, x.b_B, x.body); }
STEWIE_IO(ScenePart) { fields(a, x.name, x.mesh, x.X_BS, x.body); }
STEWIE_IO(SweepPeak) { fields(a, x.name, x.value, x.at_Hz); }
STEWIE_IO(RandomServo) {
  fields(a, x.name, x.torque_static_Nm, x.torque_rms_Nm, x.torque_3sigma_Nm, x.stall_torque_Nm, x.margin,
         x.gear_torque_rms_Nm, x.gear_torque_3sigma_Nm, x.gear_strength_Nm, x.gear_margin);
}
STEWIE_IO(RandomJoint) { fields(a, x.name, x.force_static_N, x.force_rms_N, x.force_3sigma_N); }
STEWIE_IO(MilesCheck) {
  fields(a, x.frequency_Hz, x.q, x.asd_g2_per_Hz, x.effective_mass_fraction, x.grms_miles, x.grms_full, x.ratio);
}
STEWIE_IO(EnvelopeBest) { fields(a, x.value, x.index, x.signed_value); }
STEWIE_IO(EnvelopePoint) {
  fields(a, x.index, x.pose, x.payload, x.direction, x.magnitude, x.roll_rad, x.pitch_rad, x.heave_m, x.load_factor_g,
         x.payload_kg);
}
STEWIE_IO(EnvelopeServo) { fields(a, x.name, x.torque_Nm, x.margin, x.at, x.gear_torque_Nm, x.gear_margin); }
STEWIE_IO(EnvelopeJoint) { fields(a, x.name, x.force_N, x.at); }
STEWIE_IO(EnvelopeLink) { fields(a, x.name, x.von_mises_Pa, x.margin_yield, x.at, x.evaluations, x.candidates); }
STEWIE_IO(EnvelopeSelfCheck) {
  fields(a, x.sampled, x.worst_relative_difference, x.link_stress_relative_difference, x.link_bound_violations, x.error);
}
STEWIE_IO(EnvelopePartial) {
  fields(a, x.first_pose, x.end_pose, x.servo, x.joint, x.link, x.cases, x.poses, x.beyond_travel, x.unreachable,
         x.singular, x.link_evaluations, x.pose_margin, x.threads, x.error);
}
STEWIE_IO(FlightPhaseStats) {
  fields(a, x.name, x.start_s, x.end_s, x.tilt_max_rad, x.tilt_rms_rad, x.tilt_max_at_s, x.base_tilt_max_rad, x.max_load_g,
         x.plate_max_load_g, x.peak_servo_torque_Nm, x.saturation_s, x.limited);
}
STEWIE_IO(FlightServoPeak) {
  fields(a, x.name, x.peak_torque_Nm, x.at_s, x.margin, x.saturated_s, x.gear_peak_torque_Nm, x.gear_at_s, x.gear_margin);
}
STEWIE_IO(FlightJointPeak) { fields(a, x.name, x.peak_force_N, x.at_s); }
STEWIE_IO(control::FaultCounters) {
  fields(a, x.imu_stale, x.imu_nan, x.imu_range, x.imu_stuck, x.output_saturated, x.deadline_missed, x.held_steps,
         x.safe_steps, x.unaligned_steps, x.resets, x.steps);
}
STEWIE_IO(PulseSafety) { fields(a, x.pulses_written, x.pulses_out_of_range, x.non_finite_commands); }
STEWIE_IO(FlightSample) {
  fields(a, x.t_s, x.tilt_rad, x.base_tilt_rad, x.load_g, x.servo_rad, x.command_rad, x.torque_Nm, x.plate_rpy_rad,
         x.joint_force_N, x.status, x.faults, x.in_model_range);
}
STEWIE_IO(FlightEvent) { fields(a, x.name, x.t_s, x.source); }
STEWIE_IO(FlightOutcome::Findings) { fields(a, x.imu_range, x.imu_stale, x.safe_mode_s, x.end_stop_s, x.resets); }
STEWIE_IO(PilCost) {
  fields(a, x.control_steps, x.instructions_max, x.instructions_mean, x.instructions_max_at_s, x.instructions_max_phase,
         x.tick_instructions_max, x.budget_instructions, x.frames_compared, x.frames_differing, x.wall_s);
}
STEWIE_IO(LegGains) { fields(a, x.kp, x.ki, x.kd); }
STEWIE_IO(LegIdentification) {
  fields(a, x.leg, x.ku, x.tu_s, x.k, x.tau_d_s, x.tau_m_s, x.t1_s, x.t2_s, x.gains, x.ok, x.why);
}
STEWIE_IO(StepResponse) {
  fields(a, x.label, x.gains, x.mode, x.overshoot, x.settling_s, x.final_tilt_rad, x.settled, x.saturated_steps,
         x.peak_servo_torque_Nm, x.t_s, x.tilt_rad);
}
STEWIE_IO(TuningMethodResult) { fields(a, x.method, x.legs, x.step); }
#undef STEWIE_IO

// ---- The outcomes: the common fields, then each type's own (not `input`: the blank has it)

template <class A>
void io_results(A& a, QuasiStaticOutcome& x) {
  fields(a, x.config, x.plate_rpy_rad, x.joints, x.servos, x.capacity, x.links, x.servo_shafts, x.joint_checks, x.checks,
         x.compliant);
}
template <class A>
void io_results(A& a, TransientOutcome& x) {
  fields(a, x.samples, x.servo_peaks, x.joint_peaks, x.self_check, x.stall_torque_Nm, x.integrator_steps, x.simulated_s,
         x.wall_s, x.gear_strength_Nm);
}
template <class A>
void io_results(A& a, ModalOutcome& x) {
  fields(a, x.equilibrium, x.body_origin_B, x.skeleton, x.scene, x.modes, x.dof, x.structural, x.moving_mass_kg,
         x.effective_mass_sum, x.in_band_Hz);
}
template <class A>
void io_results(A& a, SineSweepOutcome& x) {
  fields(a, x.f_Hz, x.input_g, x.plate_rel_accel_g, x.servo_torque_Nm, x.joint_force_N, x.plate_peak, x.servo_peaks,
         x.joint_peaks, x.servos, x.joint_peak_loads, x.static_servo_torque_Nm, x.gear_torque_Nm, x.gear_peaks);
}
template <class A>
void io_results(A& a, RandomVibrationOutcome& x) {
  fields(a, x.input_grms, x.plate_accel_grms, x.servos, x.joints, x.miles, x.f_Hz, x.input_g2_per_Hz, x.plate_g2_per_Hz,
         x.servo_Nm2_per_Hz);
}
template <class A>
void io_results(A& a, ClearanceOutcome& x) {
  fields(a, x.poses_checked, x.poses_unreachable, x.pairs, x.min_clearance_m, x.part_a, x.part_b, x.worst, x.worst_rpy_rad,
         x.worst_heave_m, x.point_B, x.interference, x.margin);
}
// Not results_path nor temporary_file: the rows are in a file of the sender's (a distributed
// envelope ships its shares instead, EnvelopePartial, and its rows separately).
template <class A>
void io_results(A& a, EnvelopeOutcome& x) {
  fields(a, x.allowable_torque_Nm, x.cases_total, x.cases_evaluated, x.poses_total, x.poses_evaluated, x.poses_skipped,
         x.skipped_beyond_travel, x.skipped_unreachable, x.skipped_singular, x.servos, x.joints, x.worst_servo, x.worst_joint,
         x.link, x.self_check, x.pose_margin, x.pose_margin_worst_direction, x.seconds, x.self_check_seconds, x.threads,
         x.results_csv);
}
template <class A>
void io_results(A& a, FlightOutcome& x) {
  fields(a, x.duration_s, x.max_load_g, x.max_load_at_s, x.plate_max_load_g, x.plate_max_load_at_s, x.tilt_max_rad, x.tilt_rms_rad, x.tilt_max_at_s, x.tilt_worst_phase,
         x.phases, x.saturation_s, x.servos, x.joints, x.counters, x.bus_errors, x.safety, x.samples, x.events, x.notes,
         x.stall_torque_Nm, x.wall_s, x.simulated_s, x.plant_steps, x.plant_failure, x.link_failure, x.pil, x.gear_strength_Nm,
         x.outside_range_s, x.outside_range_from_s, x.findings, x.crank_excursion_rad, x.crank_excursion_at_s,
         x.crank_excursion_margin, x.crank_travel_rad, x.crank_excursion_leg, x.plate_drop_m, x.plate_drop_at_s);
}
template <class A>
void io_results(A& a, TuningOutcome& x) {
  fields(a, x.methods, x.paper_error, x.signed_error, x.wall_s);
}

// The one place that knows the outcome types: each tried in turn (the archive starts with
// the type name, so a mismatch is named rather than misread).
template <class A, class O, class... More>
bool io_derived(A& a, Outcome& o) {
  if (auto* d = dynamic_cast<O*>(&o)) return io_results(a, *d), true;
  if constexpr (sizeof...(More) > 0) return io_derived<A, More...>(a, o);
  return false;
}
template <class A>
void io_outcome(A& a, Outcome& o) {
  fields(a, o.name, o.type, o.verdict, o.error, o.headline, o.governing, o.sizing, o.elapsed_s);
  const bool known = io_derived<A, QuasiStaticOutcome, TransientOutcome, ModalOutcome, SineSweepOutcome, RandomVibrationOutcome,
                                ClearanceOutcome, EnvelopeOutcome, FlightOutcome, TuningOutcome>(a, o);
  if (!known) throw std::runtime_error(fmt::format("outcome archive: no field list for outcomes of type '{}'", o.type));
}

}  // namespace

std::string save_outcome(const Outcome& o) {
  Writer w;
  std::string type = o.type;
  io(w, type);
  io_outcome(w, const_cast<Outcome&>(o));  // a Writer only reads the fields
  return std::move(w.out);
}

void load_outcome(std::string_view bytes, Outcome& into) {
  Reader r(bytes);
  std::string type;
  io(r, type);
  if (type != into.type) {
    throw std::runtime_error(
        fmt::format("outcome archive: an outcome of type '{}' loaded into one of type '{}'", type, into.type));
  }
  io_outcome(r, into);
  if (!r.done()) throw std::runtime_error("outcome archive: bytes left over after the outcome's fields");
}

std::string save_envelope_partial(const EnvelopePartial& p) {
  Writer w;
  io(w, const_cast<EnvelopePartial&>(p));
  return std::move(w.out);
}

EnvelopePartial load_envelope_partial(std::string_view bytes) {
  Reader r(bytes);
  EnvelopePartial p;
  io(r, p);
  if (!r.done()) throw std::runtime_error("envelope share archive: bytes left over after its fields");
  return p;
}

}  // namespace stewie::loads
