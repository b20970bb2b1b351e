#include "loads/fe/craig_bampton.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "geometry/units.h"

namespace stewie::loads::fe {

CraigBampton craig_bampton(const geometry::TetMesh& mesh, const Material& material,
                           const std::vector<BallInterface>& balls, int modes) {
  using Eigen::MatrixXd;
  using Eigen::SparseMatrix;
  const int n = static_cast<int>(mesh.nodes_S_m.size());
  CraigBampton out;
  out.full = assemble_c3d10(mesh, material);
  const int nb = 3 * static_cast<int>(balls.size());
  out.boundary = nb;

  // The seats tied to their balls: reduced coordinates are the free nodes' translations, each
  // seat's rotation (interior: the plate resists it), then the ball centres' translations.
  std::vector<int> seat_of(n, -1);
  for (std::size_t s = 0; s < balls.size(); ++s)
    for (int i : balls[s].nodes) {
      if (seat_of[i] >= 0) throw std::runtime_error(fmt::format("node {} is in two ball seats", i + 1));
      seat_of[i] = static_cast<int>(s);
    }
  std::vector<int> first(n, -1);
  int ni = 0;
  for (int i = 0; i < n; ++i)
    if (seat_of[i] < 0) first[i] = ni, ni += 3;
  const int theta0 = ni;
  ni += nb;  // one rotation (3) per seat
  const int nr = ni + nb;
  std::vector<Eigen::Triplet<double>> tt;
  for (int i = 0; i < n; ++i) {
    if (seat_of[i] < 0) {
      for (int d = 0; d < 3; ++d) tt.emplace_back(3 * i + d, first[i] + d, 1.0);
      continue;
    }
    // u_i = u_ball + theta x r,  r from the ball's centre.
    const int s = seat_of[i];
    const Eigen::Vector3d r = mesh.nodes_S_m[i] - balls[s].p_S;
    const int th = theta0 + 3 * s, ub = ni + 3 * s;
    for (int d = 0; d < 3; ++d) tt.emplace_back(3 * i + d, ub + d, 1.0);
    tt.emplace_back(3 * i + 0, th + 1, r.z()), tt.emplace_back(3 * i + 0, th + 2, -r.y());
    tt.emplace_back(3 * i + 1, th + 2, r.x()), tt.emplace_back(3 * i + 1, th + 0, -r.z());
    tt.emplace_back(3 * i + 2, th + 0, r.y()), tt.emplace_back(3 * i + 2, th + 1, -r.x());
  }
  SparseMatrix<double> T(3 * n, nr);
  T.setFromTriplets(tt.begin(), tt.end());
  const SparseMatrix<double> Kr = T.transpose() * out.full.K * T;

  // Constraint modes: K_ii psi_i = -K_ib, one column per ball-centre translation.
  const SparseMatrix<double> Kii = Kr.topLeftCorner(ni, ni);
  const MatrixXd Kib = MatrixXd(Kr.topRightCorner(ni, nb));
  Eigen::SimplicialLDLT<SparseMatrix<double>> ldlt(Kii);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("the part held at its balls is singular (collinear seats?)");
  MatrixXd psi_r(nr, nb);
  psi_r.topRows(ni) = ldlt.solve(-Kib);
  psi_r.bottomRows(nb).setIdentity();
  const MatrixXd psi = T * psi_r;

  // Fixed-interface modes: CalculiX, the same hold.
  Problem p;
  p.mesh = &mesh;
  p.material = material;
  for (const BallInterface& b : balls) p.ball_seats.push_back({b.nodes, b.p_S});
  const ModalSolution modal = solve_modal(p, modes);
  out.calculix_seconds = modal.solve_seconds;
  out.calculix_fixed_interface_Hz = modal.frequency_hz;
  out.modes = static_cast<int>(modal.shapes.size());
  MatrixXd phi(3 * n, out.modes);
  for (int k = 0; k < out.modes; ++k)
    for (int i = 0; i < n; ++i) phi.block<3, 1>(3 * i, k) = modal.shapes[k][i];

  out.V.resize(3 * n, nb + out.modes);
  out.V << psi, phi;
  out.K = out.V.transpose() * (out.full.K * out.V);
  out.M = out.V.transpose() * (out.full.M * out.V);
  out.K = 0.5 * (out.K + out.K.transpose()).eval();
  out.M = 0.5 * (out.M + out.M.transpose()).eval();
  out.ball_values = MatrixXd::Zero(nb, nb + out.modes);
  out.ball_values.leftCols(nb).setIdentity();
  // The reduced model held at its balls: the mode block alone.
  if (out.modes > 0) {
    Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(out.K.bottomRightCorner(out.modes, out.modes),
                                                          out.M.bottomRightCorner(out.modes, out.modes));
    for (int k = 0; k < out.modes; ++k) out.fixed_interface_Hz.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[k])) / units::kTwoPi);
  }
  return out;
}

}  // namespace stewie::loads::fe
