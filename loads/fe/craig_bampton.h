#pragma once
// A part reduced by Craig-Bampton at its ball seats (docs/fe.md, "A flexible plate in the
// mechanism's modes"). Each ball seat is tied rigidly to its ball's centre and may rotate about
// it (a ball carries no moment), so the interface is three translations a ball. The basis, as
// full nodal fields in the part's shape frame S:
//   constraint modes  one ball centre moved a unit along x, y or z, the others held, every seat
//                     free to turn: static shapes from stewie's own C3D10 stiffness (c3d10.h);
//   fixed-interface   the part's lowest modes with the ball centres held: CalculiX's
//   modes             (*FREQUENCY with *RIGID BODY seats), as its .frd gives them.
// The reduced stiffness and mass are the basis's products with stewie's K and M (a Ritz
// reduction: no orthogonality is assumed of CalculiX's shapes against stewie's matrices).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/tet_mesh.h"
#include "loads/fe/c3d10.h"
#include "loads/fe/calculix.h"

namespace stewie::loads::fe {

/// One ball's seat: its nodes and the ball's centre (S).
struct BallInterface {
  std::string name;
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();
  std::vector<int> nodes;
};

struct CraigBampton {
  int boundary = 0;  ///< 3 per ball: the ball centres' translations, ball by ball
  int modes = 0;     ///< fixed-interface modes kept
  /// 3 n x (boundary + modes): the constraint modes, then the fixed-interface modes (S, m).
  Eigen::MatrixXd V;
  Eigen::MatrixXd K, M;  ///< V' K V (N/m) and V' M V (kg)
  /// boundary x (boundary + modes): each column's ball-centre translations ([I 0]).
  Eigen::MatrixXd ball_values;
  /// The reduced model's natural frequencies with the ball centres held (its mode block), and
  /// CalculiX's own for the same hold, Hz.
  std::vector<double> fixed_interface_Hz;
  std::vector<double> calculix_fixed_interface_Hz;
  StiffnessMass full;  ///< the mesh's K and M (no supports)
  double calculix_seconds = 0.0;
};

/// Reduces the mesh at `balls` (non-collinear, disjoint seats), keeping `modes` fixed-interface
/// modes. Throws SolverError (CalculiX), std::runtime_error for a singular hold.
CraigBampton craig_bampton(const geometry::TetMesh& mesh, const Material& material,
                           const std::vector<BallInterface>& balls, int modes);

}  // namespace stewie::loads::fe
