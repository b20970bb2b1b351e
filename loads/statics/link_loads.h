#pragma once
// Internal loads and stresses of the links (cranks and rods), the servo output shaft, the ball
// sockets and the elbow bolts, from the joint reactions of a quasi-static solution.
//
// A link is cut at sections s along it, s from its parent-side joint (the servo for a crank,
// the elbow for a rod). The internal load at s is the resultant of every load on the part
// beyond the cut (the child-side joint's reaction, and the apparent weight of the link's mass
// beyond s), in the link's frame: x along the link toward its child joint, z along the parent
// joint's axis for a crank (the servo axis) and the elbow axis for a rod, y = z x x.
//   axial_N      x . F   (positive in tension: the outboard part pulls away from the cut)
//   shear_N      [y . F, z . F]
//   torsion_Nm   x . M   (M about the section's centre)
//   bending_Nm   [y . M, z . M]
// The link's mass is lumped at its centre of mass (ASSUMPTION: a crank or rod of a few grams
// against joint loads of tens of newtons; the lumping moves no end value, only the shape of
// the diagrams between the joints).
//
// Stresses at the extreme fibre (geometry::Section): sigma = |N| / A + |My| cz / Iy + |Mz| cy / Iz
// (a circular section: |M| c / I), tau = T t / J (t: the section's thickness for a rectangle,
// its outer radius for a circle or tube), von Mises sqrt(sigma^2 + 3 tau^2). Margins follow
// NASA-STD-5001: MS = allowable / (FS x limit) - 1, with the yield and ultimate factors.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/kinematics.h"
#include "dynamics/reactions.h"
#include "geometry/mass_properties.h"
#include "dynamics/robot.h"
#include "loads/archive.h"

namespace stewie::loads {

/// Factors of safety on the limit load (NASA-STD-5001B for metallic flight structures verified
/// by test: 1.25 on yield, 1.4 on ultimate; config `factors_of_safety: {yield, ultimate}`).
struct StrengthFactors {
  double yield = 1.25;
  double ultimate = 1.4;
};

struct LinkSection {
  double s_m = 0.0;
  double axial_N = 0.0;
  std::array<double, 2> shear_N{};
  double torsion_Nm = 0.0;
  std::array<double, 2> bending_Nm{};
  double von_mises_Pa = 0.0;
};
template <class A>
void io(A& a, LinkSection& x) { fields(a, x.s_m, x.axial_N, x.shear_N, x.torsion_Nm, x.bending_Nm, x.von_mises_Pa); }


/// A rod's buckling, pinned at both ends (effective length L), about its weaker axis. With the
/// radius of gyration r = sqrt(I_min / A), the slenderness L / r and the transition
/// slenderness C_c = sqrt(2 pi^2 E / sigma_y) (where Euler's stress is half the yield):
///   L / r >= C_c  Euler:   P_cr = pi^2 E I_min / L^2
///   L / r <  C_c  Johnson: P_cr = A (sigma_y - sigma_y^2 (L / r)^2 / (4 pi^2 E))
/// The two are equal, with equal slopes, at C_c. Below C_c Euler overstates a short column
/// (inelastic buckling): Johnson's parabola runs from A sigma_y at L / r = 0 to Euler at C_c.
struct Buckling {
  double critical_N = 0.0;     ///< P_cr, by `formula`
  double compression_N = 0.0;  ///< the rod's largest compression (0 in tension)
  double margin = 0.0;         ///< critical / (ultimate factor x compression) - 1; infinite in tension
  double slenderness = 0.0;             ///< L / r
  double transition_slenderness = 0.0;  ///< C_c = sqrt(2 pi^2 E / sigma_y)
  std::string formula;                  ///< "euler" or "johnson"
};
template <class A>
void io(A& a, Buckling& x) {
  fields(a, x.critical_N, x.compression_N, x.margin, x.slenderness, x.transition_slenderness, x.formula);
}


/// The critical load of a pinned-pinned column of length `length_m` (Buckling's formulas):
/// Euler at or above the transition slenderness, Johnson below it. `critical_N`,
/// `slenderness`, `transition_slenderness` and `formula` are set; the rest is left at 0.
/// Throws std::invalid_argument unless the section's area and second moments, E, sigma_y and
/// the length are positive.
Buckling column_buckling(const geometry::Section& section, double youngs_Pa, double yield_Pa, double length_m);

struct LinkResult {
  std::string name;  ///< "leg1.crank", "leg1.rod"
  double length_m = 0.0;
  std::vector<LinkSection> sections;
  bool has_section = false;  ///< false: no beam section (robot file), so loads but no stresses
  double max_von_mises_Pa = 0.0;
  double yield_Pa = 0.0, ultimate_Pa = 0.0;
  double margin_yield = 0.0, margin_ultimate = 0.0;
  std::optional<Buckling> buckling;  ///< rods
};
template <class A>
void io(A& a, LinkResult& x) {
  fields(a, x.name, x.length_m, x.sections, x.has_section, x.max_von_mises_Pa, x.yield_Pa, x.ultimate_Pa, x.margin_yield,
         x.margin_ultimate, x.buckling);
}


struct LinkStressSummary;

/// What the link loads need of a robot, computed once (its kinematics for the link frames, and
/// the crank's and rod's mass properties), for callers that evaluate many cases: a sweep, a
/// sizing solve. The free functions below build one per call.
class LinkModel {
 public:
  explicit LinkModel(const dynamics::Kinematics& kin);
  std::vector<LinkResult> loads(const dynamics::Configuration& config, const std::vector<dynamics::JointReaction>& joints,
                                const Eigen::Vector3d& gravity_B_mps2, const StrengthFactors& factors,
                                int sections_per_link = 11) const;
  LinkStressSummary stress_summary(const dynamics::Configuration& config, const std::vector<dynamics::JointReaction>& joints,
                                   const Eigen::Vector3d& gravity_B_mps2, const StrengthFactors& factors) const;

 private:
  const dynamics::Kinematics& kin_;
  geometry::MassProperties crank_, rod_;
};

/// Internal loads and stresses of every crank and rod at `sections_per_link` evenly spaced
/// sections (both ends included). `gravity_B_mps2` is the apparent gravity of the case.
std::vector<LinkResult> link_loads(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                   const std::vector<dynamics::JointReaction>& joints, const Eigen::Vector3d& gravity_B_mps2,
                                   const StrengthFactors& factors, int sections_per_link = 11);

/// The servo output shaft at its bearing: bending from the crank's force and moment, torsion
/// from the servo torque (a solid round shaft: sigma = 32 M / (pi d^3), tau = 16 T / (pi d^3)).
/// The bearing's side of the crank is not in the robot file, so both are taken and the worse kept.
struct ShaftResult {
  std::string name;  ///< "leg1.servo_shaft"
  double bending_Nm = 0.0, torsion_Nm = 0.0, von_mises_Pa = 0.0;
  double margin_yield = 0.0, margin_ultimate = 0.0;
};
template <class A>
void io(A& a, ShaftResult& x) { fields(a, x.name, x.bending_Nm, x.torsion_Nm, x.von_mises_Pa, x.margin_yield, x.margin_ultimate); }


/// A joint against a declared allowable (robot file `allowables:`), with the ultimate factor.
struct JointCheck {
  std::string name;   ///< "leg1.ball", "leg1.elbow"
  std::string check;  ///< "pull-out", "bearing", "shear"
  double applied_N = 0.0, allowable_N = 0.0, margin = 0.0;
};
template <class A>
void io(A& a, JointCheck& x) { fields(a, x.name, x.check, x.applied_N, x.allowable_N, x.margin); }


std::vector<ShaftResult> servo_shafts(const dynamics::Robot& robot, const std::vector<dynamics::JointReaction>& joints,
                                      const StrengthFactors& factors);
/// The ball's pull-out is the force pulling it out of the plate, along the plate normal
/// (`plate_normal_B`); bearing and shear are the whole joint force.
std::vector<JointCheck> joint_checks(const dynamics::Robot& robot, const std::vector<dynamics::JointReaction>& joints,
                                     const Eigen::Vector3d& plate_normal_B, const StrengthFactors& factors);

/// The largest von Mises stress over every link's sections, and the worst yield margin, for
/// sweeps that keep only the worst (no per-section output). Links without a section count 0.
struct LinkStressSummary {
  double max_von_mises_Pa = 0.0;
  double worst_margin_yield = 0.0;
  std::string link;  ///< where the worst margin is
};
LinkStressSummary link_stress_summary(const dynamics::Robot& robot, const dynamics::Configuration& config,
                                      const std::vector<dynamics::JointReaction>& joints, const Eigen::Vector3d& gravity_B_mps2,
                                      const StrengthFactors& factors);

}  // namespace stewie::loads
