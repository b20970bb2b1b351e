#pragma once
// Beam cross-sections: what a link's bending, torsion and axial stiffness (and, for the loads
// issue, its stresses) need. A section lies in the y-z plane of its link's frame (the link runs
// along x): Iy = integral of z^2 dA (bending that moves the link's tip along z), Iz = integral
// of y^2 dA, J the torsion constant.

#include <optional>
#include <string>

#include "geometry/body.h"

namespace stewie::geometry {

struct Section {
  double area_m2 = 0.0;
  double Iy_m4 = 0.0;
  double Iz_m4 = 0.0;
  double J_m4 = 0.0;   ///< Saint-Venant torsion constant
  double cy_m = 0.0;   ///< extreme fibre distance from the centroid along y
  double cz_m = 0.0;   ///< ... and along z
  std::string source;  ///< "rectangle 10 x 6 mm", "from part link2 (a prism along x)"
};

/// A solid rectangle, width b along y and height h along z. Torsion: Roark's series,
/// J = b' t^3 (1/3 - 0.21 (t/b') (1 - t^4 / (12 b'^4))), exact to 0.5 %.
Section rectangle_section(double width_y_m, double height_z_m);
/// A solid circle.
Section circle_section(double diameter_m);
/// A round tube.
Section tube_section(double outer_diameter_m, double inner_diameter_m);

/// The section of a part that is a prism along its body's x axis: every vertex of its surface
/// lies on one of the two end planes x = x_min and x = x_max (an extrusion). Area and second
/// moments come from the part's exact mass properties; the torsion constant is A^4 / (4 pi^2
/// Ip), exact for circles and ellipses (boxes use the rectangle formula). nullopt when the
/// part is not such a prism. Also gives the prism's length.
std::optional<Section> prism_section_along_x(const Part& part, double* length_m = nullptr);

}  // namespace stewie::geometry
