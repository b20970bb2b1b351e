#include "loads/vibration/flexible_plate.h"

#include <Eigen/Dense>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "geometry/skew.h"

namespace stewie::loads {
namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;

using geometry::skew;

const dynamics::BodyMotion& body(const dynamics::LinearModel& m, const std::string& name) {
  for (const auto& b : m.bodies)
    if (b.name == name) return b;
  throw std::logic_error("the linear model has no body " + name);
}

// A point's displacement (B) per coordinate, on a body whose map is `b`: u_o + theta x r.
MatrixXd point_map(const dynamics::BodyMotion& b, const Vector3d& p_B) {
  return b.map.bottomRows(3) - skew(p_B - b.p_BO_B) * b.map.topRows(3);
}

// Series stiffness, as the Simbody model takes the socket with the rod's axial stiffness.
double series(double a, double b) { return std::isfinite(b) ? 1.0 / (1.0 / a + 1.0 / b) : a; }

}  // namespace

PlateDeformation reduce_plate(const dynamics::Robot& robot, const PlateReductionOptions& o) {
  PlateDeformation out;
  std::string why;
  const auto ref = fe::find_part(robot, "plate", &why);
  if (!ref) throw std::runtime_error("structure.plate: flexible: " + why);
  fe::MeshSpec spec;
  spec.size_m = o.mesh_size_m;
  out.part = fe::build_part_model(robot, *ref, spec, -1.0, false);
  std::vector<fe::BallInterface> balls;
  for (const fe::Seat& s : out.part.seats)
    if (s.joint_id >= 0) balls.push_back({s.name, s.p_S, s.nodes});
  const fe::ModelMaterial& mm = out.part.material;
  out.cb = fe::craig_bampton(out.part.mesh, {mm.E_Pa * o.youngs_scale, mm.nu, mm.rho_kgpm3}, balls, o.modes);
  const fe::CraigBampton& cb = out.cb;
  const int n = static_cast<int>(out.part.mesh.nodes_S_m.size()), nb = cb.boundary, m = cb.modes;

  // The six rigid motions about the plate frame's origin (rotation, then translation, as a
  // BodyMotion), over the nodes and at the ball centres.
  const Vector3d o_S = out.part.X_BodyS.inverse() * Vector3d::Zero();
  MatrixXd R(3 * n, 6), Rb(nb, 6);
  for (int i = 0; i < n; ++i) {
    R.block<3, 3>(3 * i, 0) = -skew(out.part.mesh.nodes_S_m[i] - o_S);
    R.block<3, 3>(3 * i, 3).setIdentity();
  }
  for (int k = 0; k < nb / 3; ++k) {
    Rb.block<3, 3>(3 * k, 0) = -skew(balls[k].p_S - o_S);
    Rb.block<3, 3>(3 * k, 3).setIdentity();
  }
  // The constraint modes span the rigid motions (a rigid motion of the balls is strain-free):
  // keep their complement, the interface's strains; then take the rigid content out of those
  // and of the modes, mass-orthogonally.
  Eigen::JacobiSVD<MatrixXd> svd(Rb, Eigen::ComputeFullU);
  const MatrixXd Q = svd.matrixU().rightCols(nb - 6);
  out.p = nb - 6 + m;
  MatrixXd D0(3 * n, out.p), b0 = MatrixXd::Zero(nb, out.p);
  D0 << cb.V.leftCols(nb) * Q, cb.V.rightCols(m);
  b0.leftCols(nb - 6) = Q;
  const MatrixXd MR = cb.full.M * R;
  const MatrixXd RMR = R.transpose() * MR;
  const MatrixXd C = RMR.ldlt().solve(MR.transpose() * D0);
  out.shapes_S = D0 - R * C;
  out.ball_S = b0 - Rb * C;
  const MatrixXd MD = cb.full.M * out.shapes_S;
  out.M = out.shapes_S.transpose() * MD;
  out.K = out.shapes_S.transpose() * (cb.full.K * out.shapes_S);
  out.M = 0.5 * (out.M + out.M.transpose()).eval();
  out.K = 0.5 * (out.K + out.K.transpose()).eval();
  const MatrixXd left = R.transpose() * MD;
  for (int j = 0; j < out.p; ++j) {
    out.rigid_residual = std::max(out.rigid_residual, left.col(j).norm() / (RMR.norm() * out.shapes_S.col(j).norm()));
  }
  return out;
}

BallBushing ball_bushing(const dynamics::LinearModel& rigid, const dynamics::Robot& robot, int i) {
  const dynamics::Structure& st = robot.structure;
  const double k_across = st.ball.translational_N_per_m;
  const double k_along =
      series(k_across, st.links && st.rod ? st.rod->youngs_Pa * st.rod->section.area_m2 / robot.rod_length_m
                                          : std::numeric_limits<double>::infinity());
  const Vector3d ball_B = rigid.equilibrium.plate.p_BP_B + rigid.equilibrium.plate.R_BP * robot.legs[i].p_PBall_P;
  const dynamics::BodyMotion& rod = body(rigid, fmt::format("leg{}.rod", i + 1));
  const Vector3d a = (ball_B - rod.p_BO_B).normalized();
  BallBushing b;
  b.K_B = k_along * a * a.transpose() + k_across * (Matrix3d::Identity() - a * a.transpose());
  b.L = point_map(body(rigid, "plate"), ball_B) - point_map(rod, ball_B);
  return b;
}

dynamics::LinearModel with_flexible_plate(const dynamics::LinearModel& rigid, const dynamics::Robot& robot,
                                          const dynamics::Payload& payload, const PlateDeformation& plate) {
  if (!robot.structure.joints) {
    throw std::invalid_argument(
        "structure: plate: flexible needs joints: true (the ball joints as bushings, where the plate's seats couple in)");
  }
  if (!rigid.ok) return rigid;
  namespace out_row = dynamics::linear_output;
  const int n = rigid.n, p = plate.p, N = n + p;
  const Matrix3d R_BP = rigid.equilibrium.plate.R_BP;
  const Vector3d p_BP = rigid.equilibrium.plate.p_BP_B;
  const Matrix3d R_BS = R_BP * plate.part.X_BodyS.linear();
  const dynamics::BodyMotion& pm = body(rigid, "plate");

  MatrixXd M = MatrixXd::Zero(N, N), K = MatrixXd::Zero(N, N), Ks = MatrixXd::Zero(N, N);
  M.topLeftCorner(n, n) = rigid.M;
  K.topLeftCorner(n, n) = rigid.K;
  Ks.topLeftCorner(n, n) = rigid.K_structure;
  M.bottomRightCorner(p, p) = plate.M;
  K.bottomRightCorner(p, p) = plate.K;
  Ks.bottomRightCorner(p, p) = plate.K;
  MatrixXd Yx = MatrixXd::Zero(out_row::kCount, N), Yv = MatrixXd::Zero(out_row::kCount, N);
  Yx.leftCols(n) = rigid.Yx;
  Yv.leftCols(n) = rigid.Yv;

  // The ball bushings: d = (ball centre on the plate) - (rod tip) gains the seat's motion.
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const BallBushing bushing = ball_bushing(rigid, robot, i);
    const Matrix3d& Kb = bushing.K_B;
    const MatrixXd& L = bushing.L;                                     // 3 x n
    const MatrixXd H = R_BS * plate.ball_S.middleRows(3 * i, 3);      // 3 x p
    const MatrixXd Kxe = L.transpose() * Kb * H, Kee = H.transpose() * Kb * H;
    for (MatrixXd* k : {&K, &Ks}) {
      k->topRightCorner(n, p) += Kxe;
      k->bottomLeftCorner(p, n) += Kxe.transpose();
      k->bottomRightCorner(p, p) += Kee;
    }
    // The force of the rod on the plate, -K_b d.
    Yx.block(out_row::kJointForce + 3 * dynamics::joint_id(i, dynamics::JointType::kBall), n, 3, p) = -Kb * H;
  }

  // The payload rides on the load patch's rigid fit: its rotation and its origin's translation.
  MatrixXd Gamma = MatrixXd::Zero(N, 6);
  Gamma.topRows(n) = rigid.Gamma;
  if (payload.mass_kg > 0) {
    const fe::Seat& patch = plate.part.seats.back();
    const auto& x = plate.part.mesh.nodes_S_m;
    double W = 0;
    Vector3d c = Vector3d::Zero();
    for (std::size_t k = 0; k < patch.nodes.size(); ++k) W += patch.weights[k], c += patch.weights[k] * x[patch.nodes[k]];
    c /= W;
    Matrix3d T = Matrix3d::Zero();
    MatrixXd mean = MatrixXd::Zero(3, p), moment = MatrixXd::Zero(3, p);
    for (std::size_t k = 0; k < patch.nodes.size(); ++k) {
      const int i = patch.nodes[k];
      const double w = patch.weights[k];
      const Vector3d r = x[i] - c;
      T += w * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose());
      mean += (w / W) * plate.shapes_S.middleRows(3 * i, 3);
      moment += w * skew(r) * plate.shapes_S.middleRows(3 * i, 3);
    }
    const MatrixXd theta = T.ldlt().solve(moment);
    const Vector3d q_S = plate.part.X_BodyS.inverse() * payload.p_PQ_P;
    MatrixXd A(6, p);  // rotation, then Q's translation (B)
    A.topRows(3) = R_BS * theta;
    A.bottomRows(3) = R_BS * (mean - skew(q_S - c) * theta);
    const Vector3d p_BQ = p_BP + R_BP * payload.p_PQ_P;
    MatrixXd Qr(6, n);
    Qr.topRows(3) = pm.map.topRows(3);
    Qr.bottomRows(3) = point_map(pm, p_BQ);
    Eigen::Matrix<double, 6, 6> M6 = Eigen::Matrix<double, 6, 6>::Zero();
    M6.topLeftCorner<3, 3>() = R_BP * payload.I_Q_P * R_BP.transpose();
    M6.bottomRightCorner<3, 3>() = payload.mass_kg * Matrix3d::Identity();
    const MatrixXd Mxe = Qr.transpose() * M6 * A;
    M.topRightCorner(n, p) += Mxe;
    M.bottomLeftCorner(p, n) += Mxe.transpose();
    M.bottomRightCorner(p, p) += A.transpose() * M6 * A;
    // The payload's motion with the base (per unit translation a_k, per unit rotation about
    // the base's origin): its share of Gamma, as the rigid model's Gamma is each body's.
    Eigen::Matrix<double, 6, 6> VQ = Eigen::Matrix<double, 6, 6>::Zero();
    for (int k = 0; k < 3; ++k) {
      VQ.block<3, 1>(3, k) = Vector3d::Unit(k);
      VQ.block<3, 1>(0, 3 + k) = Vector3d::Unit(k);
      VQ.block<3, 1>(3, 3 + k) = Vector3d::Unit(k).cross(p_BQ);
    }
    Gamma.bottomRows(p) = A.transpose() * M6 * VQ;
  }
  MatrixXd C = MatrixXd::Zero(N, N);
  C.topLeftCorner(n, n) = rigid.C;

  // Outputs that are accelerations: replace the rigid model's dynamics in them by the coupled
  // model's. Rows y = y_kin + A x'' with x'' = -M^-1 (K x + C x' + Gamma a).
  MatrixXd Yb = rigid.Yb;
  const Eigen::LDLT<MatrixXd> rigid_M(rigid.M), coupled_M(M);
  const MatrixXd rK = rigid_M.solve(rigid.K), rC = rigid_M.solve(rigid.C), rG = rigid_M.solve(rigid.Gamma);
  const MatrixXd cK = coupled_M.solve(K), cC = coupled_M.solve(C), cG = coupled_M.solve(Gamma);
  auto replace = [&](int row, int rows, const MatrixXd& A_rigid) {
    MatrixXd A = MatrixXd::Zero(rows, N);
    A.leftCols(n) = A_rigid;
    Yx.block(row, 0, rows, n) += A_rigid * rK;
    Yv.block(row, 0, rows, n) += A_rigid * rC;
    Yb.middleRows(row, rows) += A_rigid * rG;
    Yx.middleRows(row, rows) -= A * cK;
    Yv.middleRows(row, rows) -= A * cC;
    Yb.middleRows(row, rows) -= A * cG;
  };
  replace(out_row::kPlateAccel, 3, pm.map.bottomRows(3));
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const dynamics::BodyMotion& crank = body(rigid, fmt::format("leg{}.crank", i + 1));
    replace(out_row::kGearTorque + i, 1, -robot.servo.rotor_inertia_kgm2 * robot.legs[i].axis_B.transpose() * crank.map.topRows(3));
  }

  dynamics::LinearModel out = rigid;
  out.n = N;
  out.M = 0.5 * (M + M.transpose());
  out.K = 0.5 * (K + K.transpose());
  out.K_structure = 0.5 * (Ks + Ks.transpose());
  out.C = C;
  out.Gamma = Gamma;
  out.Yx = Yx;
  out.Yv = Yv;
  out.Yb = Yb;
  for (auto& b : out.bodies) b.map.conservativeResize(6, N), b.map.rightCols(p).setZero();
  out.structural = true;
  return out;
}

}  // namespace stewie::loads
