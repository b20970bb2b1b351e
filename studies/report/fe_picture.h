#pragma once
// Pictures of a finite-element part: its surface coloured by a nodal field (von Mises, a mode's
// displacement), drawn as SVG in two views, and the colour scale the glTF's vertex colours use.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "loads/fe/fe_result.h"

namespace stewie::studies {

/// The colour of `value` on a blue-green-yellow-red scale from lo to hi.
Eigen::Vector3d field_rgb(double value, double lo, double hi);

/// The surface seen from above (along -z of the part's frame) and from the side (along +y),
/// each triangle coloured by the mean of `value` at its corners (one per surface vertex), with
/// a colour bar labelled in `unit` (values multiplied by `scale` for the labels). `moved`, when
/// given, is each vertex's displaced position (a mode shape), drawn instead of the rest shape.
std::string svg_surface_field(const loads::fe::Surface& surface, const std::vector<double>& value, double scale,
                              const std::string& unit, const std::vector<Eigen::Vector3d>* moved = nullptr);

}  // namespace stewie::studies
