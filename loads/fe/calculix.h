#pragma once
// Linear finite elements of one part with CalculiX: stewie writes the input deck (ten-node
// tetrahedra, one isotropic material, supports, nodal loads), runs `ccx` as a process in a
// private temporary folder, and reads the results back (.frd for the fields, .dat for the
// eigenvalues, participation factors, effective masses and reaction totals). SI throughout:
// metres, newtons, pascals, kilograms, seconds, so CalculiX's frequencies are in Hz. Numbers go
// into the deck with 13 significant digits (CalculiX reads a field of at most 20 characters).

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/tet_mesh.h"

namespace stewie::loads::fe {

/// CalculiX missing, failing or not converging: the message names ccx and what it printed.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Isotropic linear elasticity.
struct Material {
  double E_Pa = 0.0;
  double nu = 0.0;
  double rho_kgpm3 = 0.0;
};

/// A node held in some of its three translations (displacement zero).
struct Support {
  int node = 0;
  std::array<bool, 3> fixed = {true, true, true};
};

/// A seat held at a ball's centre: its nodes tied rigidly to a reference point there, which is
/// held, while the seat may rotate about it (a ball carries no moment). CalculiX's *RIGID BODY
/// with its REF NODE fixed and its ROT NODE free.
struct BallSeatHold {
  std::vector<int> nodes;
  Eigen::Vector3d centre_S_m = Eigen::Vector3d::Zero();
};

struct Problem {
  const geometry::TetMesh* mesh = nullptr;
  Material material;
  std::vector<Support> supports;
  std::vector<BallSeatHold> ball_seats;
  /// One force per node (or empty): joint reactions spread over their seats, the inertia and
  /// gravity field integrated over the elements (body_field_nodal_loads).
  std::vector<Eigen::Vector3d> nodal_force_N;
  /// Static solves: CalculiX's iterative solver (preconditioned conjugate gradients) instead of
  /// SPOOLES's direct one.
  bool iterative = false;
};

struct StaticSolution {
  std::vector<Eigen::Vector3d> u_m;  ///< per node
  /// Per node: CalculiX's stresses extrapolated from the integration points and averaged over
  /// the elements meeting there, xx yy zz xy yz zx.
  std::vector<Eigen::Matrix<double, 6, 1>> stress_Pa;
  std::vector<double> von_mises_Pa;
  Eigen::Vector3d support_reaction_N = Eigen::Vector3d::Zero();  ///< summed over the supports
  double solve_seconds = 0.0;
};

struct ModalSolution {
  std::vector<double> frequency_hz;
  /// Per mode: participation factors and effective masses along x, y, z and about x, y, z
  /// (kg and kg m^2), as CalculiX prints them (mass-normalised modes).
  std::vector<std::array<double, 6>> participation;
  std::vector<std::array<double, 6>> effective_mass;
  /// CalculiX's total effective mass: the mass of the unconstrained nodes along x, y, z and their
  /// inertia about the origin's axes (what the modes' effective masses would sum to, all modes).
  std::array<double, 6> total_mass{};
  std::vector<std::vector<Eigen::Vector3d>> shapes;  ///< per mode, per node (mass-normalised)
  double solve_seconds = 0.0;
};

/// The ccx to run: $STEWIE_CCX when set, else `ccx` on PATH.
std::string ccx_command();

/// Solves the linear static problem. Throws SolverError.
StaticSolution solve_static(const Problem& problem);

/// The lowest `modes` natural frequencies and shapes. A free part (no supports) has six rigid
/// motions near 0 Hz among them. Throws SolverError.
ModalSolution solve_modal(const Problem& problem, int modes);

/// Consistent nodal loads of the body force per unit mass f(x) = f0 + A (x - x0) over the
/// elements (density rho): F_i = integral of N_i rho f dV, exact for a linear field (a
/// degree-3 rule on each element). Their sum is the part's mass times f at its centroid.
std::vector<Eigen::Vector3d> body_field_nodal_loads(const geometry::TetMesh& mesh, double rho_kgpm3,
                                                    const Eigen::Vector3d& f0_mps2, const Eigen::Matrix3d& A_per_s2,
                                                    const Eigen::Vector3d& x0_m);

/// Von Mises stress of xx yy zz xy yz zx.
double von_mises(const Eigen::Matrix<double, 6, 1>& s);

}  // namespace stewie::loads::fe
