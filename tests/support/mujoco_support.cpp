#include "tests/support/mujoco_support.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <filesystem>
#include <stdexcept>

namespace stewie::testing {
namespace {
int id_of(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("MJCF export has no '" + name + "'");
  return id;
}
}  // namespace

MujocoRobot::MujocoRobot(const dynamics::Robot& robot, const dynamics::MjcfOptions& options, const std::string& dir)
    : kin_(robot), home_(kin_.complete(Eigen::Vector3d::Zero(), kin_.home())) {
  std::filesystem::create_directories(dir);
  xml_path_ = (std::filesystem::path(dir) / "robot.xml").string();
  dynamics::write_mjcf(robot, xml_path_, options);
  char error[1000] = "";
  m_ = mj_loadXML(xml_path_.c_str(), nullptr, error, sizeof(error));
  if (!m_) throw std::runtime_error(fmt::format("{}: MuJoCo did not load it: {}", xml_path_, error));
  d_ = mj_makeData(m_);
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    const std::string leg = robot.legs[i].name;
    const int servo = id_of(m_, mjOBJ_JOINT, leg + ".servo"), elbow = id_of(m_, mjOBJ_JOINT, leg + ".elbow");
    servo_qpos_[i] = m_->jnt_qposadr[servo];
    servo_dof_[i] = m_->jnt_dofadr[servo];
    elbow_qpos_[i] = m_->jnt_qposadr[elbow];
    actuator_[i] = id_of(m_, mjOBJ_ACTUATOR, leg + ".servo");
    connect_[i] = id_of(m_, mjOBJ_EQUALITY, leg + ".ball");
  }
  plate_qpos_ = m_->jnt_qposadr[id_of(m_, mjOBJ_JOINT, "plate")];
  plate_body_ = id_of(m_, mjOBJ_BODY, "plate");
}

MujocoRobot::~MujocoRobot() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void MujocoRobot::set_configuration(const dynamics::Configuration& c, bool reset) {
  if (reset) mj_resetData(m_, d_);
  mju_zero(d_->qvel, m_->nv);
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    d_->qpos[servo_qpos_[i]] = c.servo_rad[i];
    d_->qpos[elbow_qpos_[i]] = c.elbow_rad[i] - home_.elbow_rad[i];
  }
  const Eigen::Quaterniond q(c.plate.R_BP);
  for (int k = 0; k < 3; ++k) d_->qpos[plate_qpos_ + k] = c.plate.p_BP_B[k];
  d_->qpos[plate_qpos_ + 3] = q.w();
  d_->qpos[plate_qpos_ + 4] = q.x();
  d_->qpos[plate_qpos_ + 5] = q.y();
  d_->qpos[plate_qpos_ + 6] = q.z();
}

Eigen::Vector3d MujocoRobot::servo_rad() const {
  return {d_->qpos[servo_qpos_[0]], d_->qpos[servo_qpos_[1]], d_->qpos[servo_qpos_[2]]};
}

dynamics::PlatePose MujocoRobot::plate_pose() const {
  // The plate body's frame is the plate frame P (the free joint's qpos is its pose in B).
  dynamics::PlatePose p;
  p.p_BP_B = Eigen::Map<const Eigen::Vector3d>(d_->qpos + plate_qpos_);
  p.R_BP = Eigen::Quaterniond(d_->qpos[plate_qpos_ + 3], d_->qpos[plate_qpos_ + 4], d_->qpos[plate_qpos_ + 5],
                              d_->qpos[plate_qpos_ + 6])
               .normalized()
               .toRotationMatrix();
  return p;
}

MujocoStatics MujocoRobot::solve_rigid_statics(const Eigen::Vector3d& g, const Eigen::Vector3d& plate_force_B_N,
                                               bool full_forward) {
  const int nv = m_->nv, nu = m_->nu;
  m_->opt.jacobian = mjJAC_DENSE;  // efc_J as a dense (nefc x nv) block
  for (int k = 0; k < 3; ++k) m_->opt.gravity[k] = g[k];
  mju_zero(d_->qvel, nv);
  mju_zero(d_->ctrl, nu);
  mju_zero(d_->qfrc_applied, nv);
  if (full_forward) {
    mj_forward(m_, d_);
  } else {
    mj_fwdPosition(m_, d_);  // kinematics, efc_J, actuator_moment
    mj_fwdVelocity(m_, d_);  // qfrc_bias (gravity alone at qvel = 0), qfrc_passive
  }

  // The plate force at the plate reference point, as generalized forces (xfrc_applied would act
  // at the body's centre of mass).
  Eigen::VectorXd f_applied = Eigen::VectorXd::Zero(nv);
  mjtNum force[3] = {plate_force_B_N.x(), plate_force_B_N.y(), plate_force_B_N.z()}, torque[3] = {0, 0, 0};
  mj_applyFT(m_, d_, force, torque, d_->xpos + 3 * plate_body_, plate_body_, f_applied.data());

  // At rest M qacc + qfrc_bias = qfrc_passive + qfrc_applied + qfrc_actuator + J' lambda with
  // qacc = 0; qfrc_bias is then gravity alone. Unknowns: the connects' 9 multipliers and the 3
  // actuator forces (their generalized directions are the rows of actuator_moment).
  MujocoStatics out;
  // Each connect's three rows, in leg order (efc_id names the equality of a row).
  std::vector<int> rows;
  for (int i = 0; i < dynamics::kNumLegs; ++i)
    for (int r = 0; r < d_->nefc; ++r)
      if (d_->efc_type[r] == mjCNSTR_EQUALITY && d_->efc_id[r] == connect_[i]) rows.push_back(r);
  for (int r = 0; r < d_->nefc; ++r) out.equality_rows += d_->efc_type[r] == mjCNSTR_EQUALITY;
  if (out.equality_rows != 3 * dynamics::kNumLegs || rows.size() != 9 || nv != 12 || nu != 3)
    throw std::runtime_error(fmt::format("MJCF export: {} equality rows, nv {}, nu {} (want 9, 12, 3)", rows.size(), nv, nu));
  Eigen::MatrixXd A(nv, 12);
  for (int k = 0; k < 9; ++k) {
    A.col(k) = Eigen::Map<const Eigen::VectorXd>(d_->efc_J + rows[k] * nv, nv);
    out.connect_error_m = std::max(out.connect_error_m, std::abs(d_->efc_pos[rows[k]]));
  }
  for (int a = 0; a < nu; ++a) A.col(9 + a) = Eigen::Map<const Eigen::VectorXd>(d_->actuator_moment + a * nv, nv);
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(d_->qfrc_bias, nv) -
                            Eigen::Map<const Eigen::VectorXd>(d_->qfrc_passive, nv) - f_applied;
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  out.residual = (A * x - b).norm() / std::max(b.norm(), 1e-300);
  // The connect's rows are d(p1 - p2)/dq, p1 on the rod (body1): lambda is the force on the rod.
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    out.ball_force_on_rod_B_N[i] = x.segment<3>(3 * i);
    out.servo_torque_Nm[i] = x[9 + actuator_[i]];
  }
  return out;
}

}  // namespace stewie::testing
