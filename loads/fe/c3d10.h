#pragma once
// The ten-node tetrahedron (C3D10, CalculiX's node order: geometry/tet_mesh.h) as stewie uses it
// outside CalculiX: its shape functions, and the consistent stiffness and mass matrices of a
// mesh, for the Craig-Bampton reduction (craig_bampton.h) whose products CalculiX does not
// write. SI units; a node's three translations are rows 3 i .. 3 i + 2.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>

#include "geometry/tet_mesh.h"
#include "loads/fe/calculix.h"

namespace stewie::loads::fe {

/// The shape functions at barycentric coordinates L (L[0] = 1 - xi1 - xi2 - xi3) and their
/// derivatives along xi = (L[1], L[2], L[3]).
struct C3D10Shape {
  std::array<double, 10> N{};
  Eigen::Matrix<double, 10, 3> dN_dxi = Eigen::Matrix<double, 10, 3>::Zero();
};
C3D10Shape c3d10_shape(const std::array<double, 4>& L);

/// The mesh's stiffness and consistent mass matrices (3 n x 3 n, n nodes, no supports).
/// Stiffness: the four-point rule, exact for a straight-sided element (CalculiX's own rule).
/// Mass: a 64-point collapsed Gauss product rule, exact for N_i N_j on a straight-sided element
/// (degree 4; the four-point rule would leave each element's mass singular).
struct StiffnessMass {
  Eigen::SparseMatrix<double> K, M;
};
StiffnessMass assemble_c3d10(const geometry::TetMesh& mesh, const Material& material);

}  // namespace stewie::loads::fe
