#pragma once
// One part of the robot as a finite-element model under the mechanism's loads: which part a
// case names, its mesh (finer at its joints), its material, the seats where its joints bear on
// it, and the loads the multibody solve puts there, spread as distributing couplings.
//
// A part's joints and their reactions (dynamics/reactions.h), in the part's own shape frame S:
//   plate            the three ball joints (the plate is their child: the force on it is the reaction)
//   legN.crank       the servo (child: +reaction) and the elbow (parent: -reaction)
//   legN.rod         the elbow (child: +reaction) and the ball (parent: -reaction)
// A seat is the part's boundary nearest the joint: its surface nodes within (the nearest node's
// distance + seat width) of the ball centre, or of the revolute's axis line.
//
// A distributing coupling spreads a force F and moment M at a reference point r0 over a seat's
// nodes i with weights w_i (their share of the seat's area), as a rigid-body-weighted field
// about the seat's weighted centroid c:  f_i = w_i (F / W + theta x (r_i - c)),  with theta
// solving T theta = M + (r0 - c) x F,  T = sum w_i (|d_i|^2 I - d_i d_i^T). The forces sum to F
// and their moment about r0 is M; no stiffness is added (Abaqus's *DISTRIBUTING COUPLING
// under a load at its reference node gives the same nodal forces).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/reactions.h"
#include "dynamics/robot.h"
#include "geometry/materials.h"
#include "geometry/tet_mesh.h"
#include "loads/archive.h"
#include "loads/fe/calculix.h"

namespace stewie::loads::fe {

/// Which part a case names (`part:` in the study file).
struct PartRef {
  dynamics::BodyKind body = dynamics::BodyKind::kPlate;
  int leg = 0;      ///< 0-2 for a crank or a rod
  int part = 0;     ///< index into the body's parts
  std::string label;  ///< "plate.top_plate", "leg1.crank.link1"
};

/// Resolves `spec`: a body (`plate`, `leg1.crank`, `leg2.rod`: its heaviest part), a body's
/// part (`plate.top_plate`, `leg2.rod.link2`, `leg1.link1`), or a plate part's name alone
/// (`top_plate`). A leg's part named without its leg is refused (each leg loads it
/// differently). Returns nullopt with the reason in `why`.
std::optional<PartRef> find_part(const dynamics::Robot& robot, const std::string& spec, std::string* why);

/// The dynamics ids of the joints of the part's body (the plate's three balls; a crank's servo
/// and elbow; a rod's elbow and ball), in the order of PartModel::seats.
std::vector<int> part_joint_ids(const PartRef& ref);

/// Polymers that are 3D printed (ABS, PLA, PETG, nylon): their knockdown defaults below 1.
bool is_printed_polymer(const std::string& material);
/// The default print knockdown: 0.5 for a printed polymer, 1 for any other material.
/// ASSUMPTION (docs/fe.md): FDM parts are weakest across their layers; Ahn et al. (2002,
/// Rapid Prototyping J. 8(4)) measured ABS across layers at 10-70 % of moulded strength.
double default_print_knockdown(const std::string& material);

struct MeshSpec {
  double size_m = 2e-3;
  double hole_size_factor = 1.0 / 3.0;  ///< element size at the joints, as a fraction of size_m
  double seat_width_m = 1e-3;           ///< beyond the nearest node, what a seat takes in
  double load_radius_m = 15e-3;         ///< the plate's load patch around the plate point
};

/// The material a part is modelled in: isotropic, E and strengths times the knockdown, the
/// density scaled so the part weighs its declared mass (non-structural mass smeared) unless
/// `cad_density`.
struct ModelMaterial {
  std::string name;
  double E_Pa = 0.0, nu = 0.0, rho_kgpm3 = 0.0;
  double yield_Pa = 0.0, ultimate_Pa = 0.0;
  double knockdown = 1.0;
  bool printed = false;
  double mass_kg = 0.0;          ///< the mesh's mass at rho
  std::string density_basis;     ///< "declared mass 53 g" or "material density"
};
template <class A>
void io(A& a, ModelMaterial& x) {
  fields(a, x.name, x.E_Pa, x.nu, x.rho_kgpm3, x.yield_Pa, x.ultimate_Pa, x.knockdown, x.printed, x.mass_kg,
         x.density_basis);
}

/// Where a joint (or the plate's load patch) bears on the part.
struct Seat {
  std::string name;                      ///< "leg1.ball", "leg1.servo", "load patch"
  int joint_id = -1;                     ///< dynamics joint id; -1 for the load patch
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();  ///< the joint point (ball centre, on the axis)
  Eigen::Vector3d axis_S = Eigen::Vector3d::Zero();  ///< a revolute's axis; zero for a ball
  std::vector<int> nodes;
  std::vector<double> weights;           ///< area shares, m^2
  double area_m2 = 0.0;
};

struct PartModel {
  PartRef ref;
  MeshSpec spec;
  const geometry::Part* part = nullptr;
  Eigen::Isometry3d X_BodyS = Eigen::Isometry3d::Identity();  ///< the part's shape frame in its body's
  ModelMaterial material;
  geometry::TetMesh mesh;
  std::vector<Seat> seats;  ///< the body's joints, in joint order; the plate's load patch last
};

/// Meshes the part and finds its seats. `knockdown` < 0: the default for its material.
/// Throws geometry::MeshingError, or std::runtime_error for a part with nothing to mesh.
PartModel build_part_model(const dynamics::Robot& robot, const PartRef& ref, const MeshSpec& spec, double knockdown,
                           bool cad_density);

/// Adds a distributing coupling of (F, M about r0) over `seat` to `nodal` (one per node).
/// Returns the part of M the seat could not carry (a seat whose nodes lie on a line carries no
/// moment about that line), zero otherwise.
Eigen::Vector3d add_distributing_coupling(const geometry::TetMesh& mesh, const Seat& seat, const Eigen::Vector3d& r0,
                                          const Eigen::Vector3d& F, const Eigen::Vector3d& M,
                                          std::vector<Eigen::Vector3d>* nodal);

/// The mechanism's loads on one part, in S.
struct SeatLoad {
  std::string seat;
  Eigen::Vector3d force_S_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_S_Nm = Eigen::Vector3d::Zero();  ///< about the seat's joint point
  int nodes = 0;
  double area_m2 = 0.0;
};
template <class A>
void io(A& a, SeatLoad& x) {
  fields(a, x.seat, x.force_S_N, x.moment_S_Nm, x.nodes, x.area_m2);
}

struct MechanismLoad {
  /// The joint reactions of the body (B frame, as the solve gives them), its pose, the
  /// apparent gravity (B), and for the plate its payload and plate force.
  std::vector<dynamics::JointReaction> joints;
  dynamics::BodyPoses poses;
  /// The body force per unit mass on the part (gravity less its absolute acceleration, B):
  /// gravity_B_mps2 + gradient_B (x - at_B). A quasi-static case's is uniform (no gradient); a
  /// moving body's grows away from its origin with its angular velocity and acceleration.
  Eigen::Vector3d gravity_B_mps2 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d gradient_B_per_s2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d at_B_m = Eigen::Vector3d::Zero();
  dynamics::Payload payload;
  /// The payload's own rotational inertia torque on the plate, -(I alpha + w x I w), B.
  Eigen::Vector3d payload_moment_B_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d plate_force_B_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d field_B(const Eigen::Vector3d& x_B) const { return gravity_B_mps2 + gradient_B_per_s2 * (x_B - at_B_m); }
};

/// The body force per unit mass of a rigid body moving relative to the base, which itself
/// accelerates (specific force f_base at its origin) and turns (w_base, wdot_base): the body's
/// origin O at p_O with velocity v_O and acceleration a_O, turning at w with acceleration alpha,
/// all relative to B and in B. Sets the field of `load` (gravity, gradient, at).
void set_rigid_body_field(const Eigen::Vector3d& f_base_B_mps2, const Eigen::Vector3d& w_base_B,
                          const Eigen::Vector3d& wdot_base_B, const Eigen::Vector3d& p_O_B, const Eigen::Vector3d& v_O_B,
                          const Eigen::Vector3d& a_O_B, const Eigen::Vector3d& w_B, const Eigen::Vector3d& alpha_B,
                          MechanismLoad* load);

/// The nodal loads of `load` on the part: each joint's reaction over its seat, the payload and
/// plate force over the load patch, the part's own inertia field, and the body's other parts'
/// weight at the seat nearest each. `seat_loads` lists what each seat carries.
std::vector<Eigen::Vector3d> mechanism_nodal_loads(const dynamics::Robot& robot, const PartModel& model,
                                                   const MechanismLoad& load, std::vector<SeatLoad>* seat_loads);

/// The paper's supports: every node of each ball-joint seat held in all three translations.
/// Returns the seats held (none for a part without ball joints: a crank).
std::vector<std::string> hold_ball_seats(const PartModel& model, std::vector<Support>* supports);

/// A statically determinate hold (3-2-1) on three well-separated corner nodes: a balanced load
/// leaves nothing in it, so the stresses are the free part's (inertia relief for balanced loads).
std::vector<Support> three_two_one(const geometry::TetMesh& mesh);

}  // namespace stewie::loads::fe
