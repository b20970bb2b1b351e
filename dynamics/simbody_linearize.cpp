// The linear model from the Simbody model (linear_model.h). Simbody's headers are here, in
// simbody_model.cpp and simbody_system.h only.
#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>

#include "dynamics/equilibrium.h"
#include "dynamics/linear_model.h"
#include "dynamics/servo_model.h"
#include "dynamics/simbody_system.h"

namespace stewie::dynamics {
namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;
using SimTK::State;
using SimTK::Vec3;
using simbody::to_eigen;
using simbody::to_simtk;

// Central-difference step, in rad or m of a generalised coordinate (or their rates). The
// forces are smooth at the equilibrium; truncation is ~h^2 of their third derivatives and
// round-off ~1e-16 / h of the forces: both far below 1e-6 of the stiffnesses.
constexpr double kStep = 1e-7;
constexpr int kMaxNewton = 30;

// A base motion with this specific force and base angular acceleration at t = 0.
BaseMotion base_with(const Eigen::Vector3d& f, const Eigen::Vector3d& wdot) {
  BaseSample a, b;
  a.f_B_mps2 = b.f_B_mps2 = f;
  b.t_s = 1.0;
  b.w_B_radps = wdot;
  return BaseMotion::from_samples({a, b}, "linearisation");
}

class Linearizer {
 public:
  Linearizer(const SimbodyModel::System& sys, const Eigen::Vector3d& command, const Eigen::Vector3d& f0)
      : sys_(sys), command_(command), f0_(f0), motion_(base_with(f0, Eigen::Vector3d::Zero())) {}

  // The mechanism's coordinates: every mobility but the prescribed base's (nq = nu with Euler
  // angles, in the same order).
  void set_template(const Configuration& c) {
    tmpl_ = sys_.state_at(c, true, &motion_);
    sys_.set_command(tmpl_, command_);
    base_u0_ = sys_.base.getFirstUIndex(tmpl_);
    const int nu = tmpl_.getNU();
    for (int k = 0; k < nu; ++k)
      if (k < base_u0_ || k >= base_u0_ + 3) mech_.push_back(k);
    q_ = tmpl_.getQ();
  }
  int n() const { return static_cast<int>(mech_.size()); }
  int m() const { return tmpl_.getNQErr(); }

  // The state at mechanism positions q (full vector) and speeds u.
  State state(const SimTK::Vector& q, const SimTK::Vector& u, const BaseMotion* motion = nullptr) const {
    State s = tmpl_;
    if (motion) {
      SimTK::Value<const BaseMotion*>::updDowncast(sys_.forces.updDiscreteVariable(s, sys_.slots.base_motion)).upd() = motion;
      sys_.system.realize(s, SimTK::Stage::Instance);
    }
    s.updQ() = q;
    s.updU() = u;
    return s;
  }
  SimTK::Vector zero_u() const { return SimTK::Vector(tmpl_.getNU(), 0.0); }

  // Applied generalised forces on the mechanism's coordinates, at rest unless u is given.
  VectorXd forces(const State& s_in) const {
    State s = s_in;
    sys_.system.realize(s, SimTK::Stage::Dynamics);
    SimTK::Vector residual;
    sys_.matter.calcResidualForceIgnoringConstraints(s, sys_.system.getMobilityForces(s, SimTK::Stage::Dynamics),
                                                     sys_.system.getRigidBodyForces(s, SimTK::Stage::Dynamics),
                                                     SimTK::Vector(s.getNU(), 0.0), residual);
    VectorXd f(n());
    for (int k = 0; k < n(); ++k) f[k] = -residual[mech_[k]];
    return f;
  }
  // G^T lambda on the mechanism's coordinates (Position stage).
  VectorXd gt_lambda(const State& s_in, const VectorXd& lambda) const {
    if (m() == 0) return VectorXd::Zero(n());
    State s = s_in;
    sys_.system.realize(s, SimTK::Stage::Position);
    SimTK::Vector l(m()), out;
    for (int k = 0; k < m(); ++k) l[k] = lambda[k];
    sys_.matter.multiplyByGTranspose(s, l, out);
    VectorXd g(n());
    for (int k = 0; k < n(); ++k) g[k] = out[mech_[k]];
    return g;
  }
  MatrixXd G(const State& s_in) const {
    State s = s_in;
    sys_.system.realize(s, SimTK::Stage::Position);
    SimTK::Matrix G;
    sys_.matter.calcG(s, G);
    MatrixXd out(G.nrow(), n());
    for (int r = 0; r < G.nrow(); ++r)
      for (int k = 0; k < n(); ++k) out(r, k) = G(r, mech_[k]);
    return out;
  }
  VectorXd qerr(const State& s_in) const {
    State s = s_in;
    sys_.system.realize(s, SimTK::Stage::Position);
    VectorXd e(m());
    for (int k = 0; k < m(); ++k) e[k] = s.getQErr()[k];
    return e;
  }
  // q displaced by the mechanism speeds du (q' = N(q) u).
  SimTK::Vector displaced(const SimTK::Vector& q, const VectorXd& du) const {
    State s = tmpl_;
    s.updQ() = q;
    sys_.system.realize(s, SimTK::Stage::Position);
    SimTK::Vector u(s.getNU(), 0.0), dq;
    for (int k = 0; k < n(); ++k) u[mech_[k]] = du[k];
    sys_.matter.multiplyByN(s, false, u, dq);
    return q + dq;
  }
  SimTK::Vector full_u(const VectorXd& u_mech) const {
    SimTK::Vector u(tmpl_.getNU(), 0.0);
    for (int k = 0; k < n(); ++k) u[mech_[k]] = u_mech[k];
    return u;
  }

  // The static equilibrium: f(q) - G^T lambda = 0 and the constraints, by Newton with a
  // finite-difference Jacobian (the KKT matrix of the loaded structure).
  bool equilibrium(std::string* why) {
    const int N = n(), M = m();
    VectorXd lambda = VectorXd::Zero(M);
    {
      const State s = state(q_, zero_u());
      const MatrixXd Gm = G(s);
      if (M > 0) lambda = Gm.transpose().completeOrthogonalDecomposition().solve(forces(s));
    }
    auto residual = [&](const SimTK::Vector& q, const VectorXd& l) {
      const State s = state(q, zero_u());
      VectorXd r(N + M);
      r.head(N) = forces(s) - gt_lambda(s, l);
      if (M > 0) r.tail(M) = qerr(s);
      return r;
    };
    for (int it = 0; it < kMaxNewton; ++it) {
      const VectorXd r = residual(q_, lambda);
      residual_N_ = r.head(N).cwiseAbs().maxCoeff();
      const double qerr_m = M > 0 ? r.tail(M).cwiseAbs().maxCoeff() : 0.0;
      if (residual_N_ < 1e-9 && qerr_m < 1e-13) {
        lambda_ = lambda;
        return true;
      }
      MatrixXd J(N + M, N + M);
      for (int k = 0; k < N; ++k) {
        VectorXd e = VectorXd::Zero(N);
        e[k] = kStep;
        J.col(k) = (residual(displaced(q_, e), lambda) - residual(displaced(q_, -e), lambda)) / (2 * kStep);
      }
      if (M > 0) {
        const MatrixXd Gm = G(state(q_, zero_u()));
        J.block(0, N, N, M) = -Gm.transpose();
        J.block(N, N, M, M).setZero();
      }
      const VectorXd dz = J.fullPivLu().solve(-r);
      if (!dz.allFinite()) break;
      q_ = displaced(q_, dz.head(N));
      if (M > 0) lambda += dz.tail(M);
    }
    *why = fmt::format("the loaded structure's equilibrium did not converge (force residual {:.2e} N)", residual_N_);
    return false;
  }

  LinearModel build(const Robot& robot, double total_mass) {
    LinearModel out;
    const int N = n(), M = m();
    const State s0 = state(q_, zero_u());
    // Mass matrix and constraint Jacobian.
    State sp = s0;
    sys_.system.realize(sp, SimTK::Stage::Position);
    SimTK::Matrix Mfull;
    sys_.matter.calcM(sp, Mfull);
    MatrixXd Mm(N, N);
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b) Mm(a, b) = Mfull(mech_[a], mech_[b]);
    const MatrixXd Gm = M > 0 ? G(s0) : MatrixXd(0, N);
    // Stiffness (with the preload's geometric stiffness) and damping, by central differences.
    MatrixXd K(N, N), Kno(N, N), C(N, N);
    State s_nostruct = s0;
    for (const auto& f : sys_.structural) f.disable(s_nostruct);
    sys_.system.realize(s_nostruct, SimTK::Stage::Instance);
    for (int k = 0; k < N; ++k) {
      VectorXd e = VectorXd::Zero(N);
      e[k] = kStep;
      const SimTK::Vector qp = displaced(q_, e), qm = displaced(q_, -e);
      const State a = state(qp, zero_u()), b = state(qm, zero_u());
      K.col(k) = -((forces(a) - gt_lambda(a, lambda_)) - (forces(b) - gt_lambda(b, lambda_))) / (2 * kStep);
      State an = s_nostruct, bn = s_nostruct;
      an.updQ() = qp, bn.updQ() = qm;
      Kno.col(k) = -((forces(an) - gt_lambda(an, lambda_)) - (forces(bn) - gt_lambda(bn, lambda_))) / (2 * kStep);
      const State ua = state(q_, full_u(e)), ub = state(q_, full_u(-e));
      C.col(k) = -(forces(ua) - forces(ub)) / (2 * kStep);
    }
    // The constraint manifold: an orthonormal basis of null(G).
    MatrixXd Nb = MatrixXd::Identity(N, N);
    if (M > 0) {
      Eigen::JacobiSVD<MatrixXd> svd(Gm, Eigen::ComputeFullV);
      svd.setThreshold(1e-9);
      const int rank = static_cast<int>(svd.rank());
      Nb = svd.matrixV().rightCols(N - rank);
    }
    const int n = static_cast<int>(Nb.cols());
    out.n = n;
    out.full_dof = N;
    out.M = Nb.transpose() * Mm * Nb;
    const MatrixXd Kr = Nb.transpose() * K * Nb, Ks = Nb.transpose() * (K - Kno) * Nb, Cr = Nb.transpose() * C * Nb;
    out.K = 0.5 * (Kr + Kr.transpose());
    out.K_structure = 0.5 * (Ks + Ks.transpose());
    out.C = 0.5 * (Cr + Cr.transpose());
    out.M = 0.5 * (out.M + out.M.transpose());
    out.structural_damping_ratio = robot.structure.damping_ratio;
    out.structural = robot.structure.compliant();
    out.equilibrium_residual_N = residual_N_;
    out.equilibrium = sys_.configuration(sp);
    (void)total_mass;

    // Base excitation: translations through the apparent field, rotations through the
    // coupling of the mechanism's inertia to the base's prescribed rotation.
    MatrixXd Gamma(N, 6);
    for (int k = 0; k < 3; ++k) {
      const BaseMotion shifted = base_with(f0_ + Eigen::Vector3d::Unit(k), Eigen::Vector3d::Zero());
      Gamma.col(k) = -(forces(state(q_, zero_u(), &shifted)) - forces(s0));
    }
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < N; ++a) Gamma(a, 3 + k) = Mfull(mech_[a], base_u0_ + k);
    out.Gamma = Nb.transpose() * Gamma;

    // Outputs, from Simbody's forward dynamics at perturbed states.
    out.y0 = outputs(state(q_, zero_u()), f0_);
    const int ny = linear_output::kCount;
    out.Yx.resize(ny, n), out.Yv.resize(ny, n), out.Yb.resize(ny, 6);
    for (int j = 0; j < n; ++j) {
      const VectorXd dx = Nb.col(j) * kStep;
      out.Yx.col(j) = (outputs(state(displaced(q_, dx), zero_u()), f0_) - outputs(state(displaced(q_, -dx), zero_u()), f0_)) /
                      (2 * kStep);
      out.Yv.col(j) = (outputs(state(q_, full_u(dx)), f0_) - outputs(state(q_, full_u(-dx)), f0_)) / (2 * kStep);
    }
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k % 3);
      const BaseMotion plus = k < 3 ? base_with(f0_ + kStep * e, Eigen::Vector3d::Zero()) : base_with(f0_, kStep * e);
      const BaseMotion minus = k < 3 ? base_with(f0_ - kStep * e, Eigen::Vector3d::Zero()) : base_with(f0_, -kStep * e);
      out.Yb.col(k) = (outputs(state(q_, zero_u(), &plus), k < 3 ? f0_ + kStep * e : f0_) -
                       outputs(state(q_, zero_u(), &minus), k < 3 ? f0_ - kStep * e : f0_)) /
                      (2 * kStep);
    }
    // Each body's small motion per reduced coordinate.
    const std::string legs[3] = {"leg1", "leg2", "leg3"};
    std::vector<std::pair<std::string, SimTK::MobilizedBody>> bodies = {{"plate", sys_.plate}};
    for (int i = 0; i < kNumLegs; ++i) {
      bodies.push_back({legs[i] + ".crank", sys_.crank[i]});
      bodies.push_back({legs[i] + ".rod", sys_.rod[i]});
    }
    for (const auto& [name, mobod] : bodies) {
      BodyMotion bm;
      bm.name = name;
      bm.p_BO_B = to_eigen(mobod.getBodyOriginLocation(sp));
      bm.map.resize(6, n);
      out.bodies.push_back(bm);
    }
    for (int j = 0; j < n; ++j) {
      SimTK::Vector_<SimTK::SpatialVec> V;
      sys_.matter.multiplyBySystemJacobian(sp, full_u(Nb.col(j)), V);
      for (std::size_t b = 0; b < bodies.size(); ++b) {
        const SimTK::SpatialVec& v = V[bodies[b].second.getMobilizedBodyIndex()];
        out.bodies[b].map.col(j) << to_eigen(v[0]), to_eigen(v[1]);
      }
    }
    out.ok = true;
    return out;
  }

 private:
  // The outputs (linear_output) of a state: forward dynamics with the constraints.
  VectorXd outputs(const State& s_in, const Eigen::Vector3d& f_base) const {
    State s = s_in;
    sys_.system.realize(s, SimTK::Stage::Acceleration);
    VectorXd y(linear_output::kCount);
    // An accelerometer on the plate: its acceleration in the frame that falls with gravity and
    // moves with the base origin, plus the base's specific force.
    const Vec3 a = sys_.plate.getBodyOriginAcceleration(s);
    y.segment<3>(linear_output::kPlateAccel) = to_eigen(a) + f_base;
    for (int i = 0; i < kNumLegs; ++i) {
      const SimTK::MobilizedBody& c = sys_.crank[i];
      const double tau =
          servo_torque(sys_.servo_spec, command_[i], c.getOneQ(s, SimTK::MobilizerQIndex(0)), c.getOneU(s, SimTK::MobilizerUIndex(0)))
              .torque_Nm;
      y[linear_output::kServoTorque + i] = tau;
      y[linear_output::kGearTorque + i] = tau - sys_.servo_spec.rotor_inertia_kgm2 * c.getOneUDot(s, SimTK::MobilizerUIndex(0));
    }
    const JointReactions r = sys_.reactions(s);
    for (int j = 0; j < kNumJoints; ++j) y.segment<3>(linear_output::kJointForce + 3 * j) = r[j].force_B_N;
    return y;
  }

  const SimbodyModel::System& sys_;
  Eigen::Vector3d command_, f0_;
  BaseMotion motion_;
  State tmpl_;
  std::vector<int> mech_;
  int base_u0_ = 0;
  SimTK::Vector q_;
  VectorXd lambda_;
  double residual_N_ = 0.0;
};
}  // namespace

LinearModel linearize(const Plant& plant, const Eigen::Vector3d& command, const Eigen::Vector3d& gravity,
                      const Payload& payload) {
  LinearModel out;
  const Robot& robot = plant.robot();
  const MovingMasses masses = MovingMasses::of(robot, payload);
  // The servos' compliant equilibrium on the rigid structure: the starting point.
  const EquilibriumResult eq =
      solve_compliant_equilibrium(plant.kinematics(), masses, command, gravity, Eigen::Vector3d::Zero());
  if (!eq.ok) {
    out.error = "no equilibrium to linearise about: " + eq.why;
    return out;
  }
  // The linear system's servos have no dead band: shift each loaded servo's command by half of
  // it, so that its small-signal law holds the same torque at the same angle.
  const ServoSpec& s = robot.servo;
  const double half_zone = 0.5 * (s.deadband_rad() + s.backlash_rad);
  Eigen::Vector3d effective = command;
  for (int i = 0; i < kNumLegs; ++i) {
    const double e = command[i] - eq.config.servo_rad[i];
    if (std::abs(e) > half_zone) effective[i] = command[i] - (e > 0 ? half_zone : -half_zone);
    else effective[i] = eq.config.servo_rad[i];
  }
  const SimbodyModel::System& sys = plant.simbody().system_for(payload, true);
  Linearizer lin(sys, effective, -gravity);
  lin.set_template(eq.config);
  if (!lin.equilibrium(&out.error)) return out;
  const double total = moving_mass_kg(robot) + payload.mass_kg;
  return lin.build(robot, total);
}

}  // namespace stewie::dynamics
