#pragma once
// Reading CAD into triangle meshes: STEP through OpenCASCADE, meshes through assimp. Both
// behind this plain interface (the heavy headers stay in step_import.cpp and mesh_import.cpp).

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace stewie::geometry {

/// A file that cannot be read, or does not hold what was asked for. The message names the
/// file and the reason.
class CadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Length units a file can be in.
enum class LengthUnit { kMillimetre, kMetre, kInch };
/// Metres per unit.
double metres_per(LengthUnit u);
const char* unit_name(LengthUnit u);
/// Parses "mm", "m" or "in"; nullopt otherwise.
std::optional<LengthUnit> parse_unit(const std::string& s);

/// STEP tessellation tolerances: the chordal deviation bounds the distance between the facets
/// and the true surface; the angular one bounds the angle between adjacent facet normals.
struct Tessellation {
  double chordal_m = 1e-6;    ///< 1 um: volume error of a curved part ~ (4/3) chordal / radius
  double angular_rad = 0.05;  ///< ~2.9 deg
};

struct CadPart {
  std::string name;   ///< STEP product name, or the mesh/node name in a mesh file
  TriangleMesh mesh;  ///< metres, in the part's own frame (STEP: the product's coordinates)
  int instances = 1;  ///< how often an assembly places it
  /// Corners at exactly the same position merged on reading (STL stores every corner; assimp
  /// splits OBJ/PLY corners per face). Reported, since it also joins a file's own duplicates.
  int merged_vertices = 0;
  /// STEP only: exact B-rep properties at unit density from OpenCASCADE (an independent
  /// check on the tessellated mesh); absent for meshes.
  std::optional<MassProperties> exact_unit_properties;
  /// Whether the mesh bounds a solid (check_mesh(mesh).is_solid()), when read_cad_cached()
  /// knows it: checked once when the entry is made, so a robot's load need not check it again.
  std::optional<bool> solid;
};

struct CadFile {
  std::string file;
  std::string format;      ///< "STEP", "STL", "OBJ", "PLY", "OFF", "glTF", "3MF", ...
  /// The file's length unit: the one it declares (STEP's SI_UNIT or conversion-based unit, glTF
  /// metres, 3MF millimetres), else the caller's. A declared unit other than these three (cm, ft,
  /// ...) is kMillimetre here, and named in `file_unit`. The parts' meshes are in metres whatever it is.
  LengthUnit units = LengthUnit::kMillimetre;
  bool units_from_file = false;  ///< true when the file itself declares its units
  /// The length unit as the file declares it ("m", "mm", "cm", "in", "ft", ...; several joined by
  /// ", " when its parts differ); empty when the file declares none.
  std::string file_unit;
  std::vector<CadPart> parts;
};

/// Reads a STEP file (AP203/AP214/AP242), one part per product, tessellated with `tol`.
/// Units come from the file. Throws CadError.
CadFile read_step(const std::string& path, const Tessellation& tol = {});

/// One placed product of a STEP assembly: its name and where the assembly puts its own frame
/// (every enclosing component's location composed), in metres.
struct StepInstance {
  std::string product;
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
};

/// Every instance of a STEP file's assemblies (OpenCASCADE's XDE reader, each location
/// applied), in the file's order. Throws CadError.
std::vector<StepInstance> read_step_instances(const std::string& path);

/// Writes STEP product `product`'s solid, in the product's own coordinates and OpenCASCADE's
/// millimetres, as an OpenCASCADE .brep file (for the FE mesher, geometry/tet_mesh.h). Throws
/// CadError when the file or the product is not there.
void write_step_product_brep(const std::string& step_path, const std::string& product, const std::string& brep_path);

/// Reads a mesh file through assimp (STL ASCII/binary, OBJ, PLY, OFF, glTF/GLB, 3MF, ...).
/// glTF is metres by its specification and 3MF millimetres by default; the others carry no
/// units and are read in `units_if_unstated`. Throws CadError.
CadFile read_mesh_file(const std::string& path, LengthUnit units_if_unstated);

/// Whether read_cad() reads `path` as STEP (by its extension: .step or .stp, any case).
bool is_step_path(const std::string& path);

/// Either of the above, chosen by the file's extension.
CadFile read_cad(const std::string& path, LengthUnit units_if_unstated, const Tessellation& tol = {});

}  // namespace stewie::geometry
