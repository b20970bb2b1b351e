// The OpenCASCADE translation unit for reading STEP: XDE keeps the product names.
#include <BRepGProp.hxx>
#include <BRepTools.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <functional>
#include <STEPControl_Reader.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TDF_ChildIterator.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <fmt/format.h>
#include <map>

#include "geometry/input_file.h"
#include "geometry/cad_import.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {
constexpr double kMetresPerOcctUnit = units::mm_to_m(1.0);  // OpenCASCADE converts STEP to millimetres on read

// OpenCASCADE prints transfer statistics to stdout; the CLI's output is ours.
void quiet_occt() { Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream)); }

std::string label_name(const TDF_Label& label) {
  Handle(TDataStd_Name) name;
  if (label.FindAttribute(TDataStd_Name::GetID(), name)) return TCollection_AsciiString(name->Get()).ToCString();
  return {};
}

// Tessellates a shape (in its own coordinates) into one mesh, merging the nodes that faces
// share along their edges.
TriangleMesh mesh_of(const TopoDS_Shape& shape, const Tessellation& tol) {
  BRepMesh_IncrementalMesh mesher(shape, tol.chordal_m / kMetresPerOcctUnit, false, tol.angular_rad, false);
  TriangleMesh m;
  std::map<std::array<long long, 3>, int> index;
  auto vertex = [&](const gp_Pnt& p) {
    // Nodes on a shared edge are the same 3D points in both faces; 1e-9 mm keys merge them.
    const std::array<long long, 3> key = {std::llround(p.X() * 1e9), std::llround(p.Y() * 1e9), std::llround(p.Z() * 1e9)};
    const auto [it, inserted] = index.emplace(key, static_cast<int>(m.vertices.size()));
    if (inserted) m.vertices.emplace_back(p.X() * kMetresPerOcctUnit, p.Y() * kMetresPerOcctUnit, p.Z() * kMetresPerOcctUnit);
    return it->second;
  };
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face face = TopoDS::Face(ex.Current());
    TopLoc_Location loc;
    const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull()) continue;
    const gp_Trsf T = loc.Transformation();
    const bool reversed = face.Orientation() == TopAbs_REVERSED;
    for (int i = 1; i <= tri->NbTriangles(); ++i) {
      int a, b, c;
      tri->Triangle(i).Get(a, b, c);
      const int ia = vertex(tri->Node(a).Transformed(T)), ib = vertex(tri->Node(b).Transformed(T)),
                ic = vertex(tri->Node(c).Transformed(T));
      if (ia == ib || ib == ic || ia == ic) continue;  // collapsed by the merge: a sliver
      m.triangles.push_back(reversed ? std::array<int, 3>{ia, ic, ib} : std::array<int, 3>{ia, ib, ic});
    }
  }
  return m;
}

// The short name of a STEP length unit as OpenCASCADE names it (FileUnits gives an SI unit as
// "metre", "millimetre", ..., a conversion-based one by its own name: "INCH", "FOOT").
std::string short_unit_name(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::map<std::string, std::string> kShort = {
      {"metre", "m"},        {"meter", "m"},        {"millimetre", "mm"}, {"millimeter", "mm"}, {"centimetre", "cm"},
      {"centimeter", "cm"},  {"decimetre", "dm"},   {"decimeter", "dm"},  {"micrometre", "um"}, {"micrometer", "um"},
      {"micron", "um"},      {"kilometre", "km"},   {"kilometer", "km"},  {"nanometre", "nm"},  {"nanometer", "nm"},
      {"inch", "in"},        {"foot", "ft"},        {"feet", "ft"},       {"mile", "mi"},       {"yard", "yd"},
      {"mil", "mil"},        {"thou", "mil"}};
  const auto it = kShort.find(name);
  return it == kShort.end() ? name : it->second;
}

// The file's declared length unit(s), in order of appearance, each once.
std::vector<std::string> declared_length_units(STEPControl_Reader& reader) {
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  std::vector<std::string> units;
  for (int i = 1; i <= lengths.Length(); ++i) {
    const std::string u = short_unit_name(lengths.Value(i).ToCString());
    if (!u.empty() && std::find(units.begin(), units.end(), u) == units.end()) units.push_back(u);
  }
  return units;
}

MassProperties exact_properties(const TopoDS_Shape& shape) {
  GProp_GProps props;
  BRepGProp::VolumeProperties(shape, props);
  MassProperties mp;
  const double s = kMetresPerOcctUnit;
  mp.mass_kg = props.Mass() * s * s * s;
  const gp_Pnt c = props.CentreOfMass();
  mp.p_BoBcm_B = Eigen::Vector3d(c.X(), c.Y(), c.Z()) * s;
  const gp_Mat I = props.MatrixOfInertia();  // about the centre of mass
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mp.I_Bcm_B(i, j) = I(i + 1, j + 1) * s * s * s * s * s;
  return mp;
}
}  // namespace

namespace {
// Checks the file, reads it with XDE and transfers it into `doc`. Throws CadError.
void read_step_document(const std::string& path, STEPCAFControl_Reader& reader, Handle(TDocStd_Document)& doc) {
  try {
    check_input_file(path, kMaxCadBytes, "STEP file");
  } catch (const InputFileError& e) {
    throw CadError(e.what());
  }
  if (std::filesystem::file_size(path) == 0) throw CadError(fmt::format("{}: the file is empty", path));
  quiet_occt();
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  reader.SetNameMode(true);
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) {
    throw CadError(fmt::format("{}: not a readable STEP file (OpenCASCADE could not parse it)", path));
  }
  if (!reader.Transfer(doc)) throw CadError(fmt::format("{}: the STEP file holds no transferable shapes", path));
}
}  // namespace

CadFile read_step(const std::string& path, const Tessellation& tol) {
  STEPCAFControl_Reader reader;
  Handle(TDocStd_Document) doc;
  read_step_document(path, reader, doc);
  const Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());

  CadFile out;
  out.file = path;
  out.format = "STEP";
  // OpenCASCADE converts the file's own length unit to millimetres on reading (the figures);
  // the unit the file is written in is its representation context's.
  const std::vector<std::string> declared = declared_length_units(reader.ChangeReader());
  for (const auto& u : declared) out.file_unit += (out.file_unit.empty() ? "" : ", ") + u;
  out.units_from_file = !declared.empty();
  out.units = LengthUnit::kMillimetre;
  if (declared.size() == 1) {
    if (const auto u = parse_unit(declared.front())) out.units = *u;
  }
  // Every simple shape (a part, not an assembly), in its own coordinates, counted per instance.
  std::map<std::string, int> instances;
  TDF_LabelSequence shapes;
  tool->GetShapes(shapes);
  for (int i = 1; i <= shapes.Length(); ++i) {
    const TDF_Label label = shapes.Value(i);
    if (!XCAFDoc_ShapeTool::IsSimpleShape(label)) continue;
    const TopoDS_Shape shape = XCAFDoc_ShapeTool::GetShape(label);
    bool has_solid = false;
    for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) has_solid = true;
    if (!has_solid) continue;
    CadPart part;
    part.name = label_name(label);
    if (part.name.empty()) part.name = fmt::format("part{}", out.parts.size() + 1);
    part.mesh = mesh_of(shape, tol);
    part.mesh.name = part.name;
    part.exact_unit_properties = exact_properties(shape);
    TDF_LabelSequence users;
    part.instances = std::max(1, XCAFDoc_ShapeTool::GetUsers(label, users));
    out.parts.push_back(std::move(part));
  }
  if (out.parts.empty()) throw CadError(fmt::format("{}: the STEP file holds no solid parts", path));
  return out;
}

std::vector<StepInstance> read_step_instances(const std::string& path) {
  STEPCAFControl_Reader reader;
  Handle(TDocStd_Document) doc;
  read_step_document(path, reader, doc);
  const Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  std::vector<StepInstance> out;
  // Down every assembly from the free shapes, composing each component's location.
  std::function<void(const TDF_Label&, const gp_Trsf&)> walk = [&](const TDF_Label& label, const gp_Trsf& X_WL) {
    if (XCAFDoc_ShapeTool::IsAssembly(label)) {
      TDF_LabelSequence components;
      XCAFDoc_ShapeTool::GetComponents(label, components);
      for (int i = 1; i <= components.Length(); ++i) {
        const TDF_Label c = components.Value(i);
        TDF_Label referred;
        if (!XCAFDoc_ShapeTool::GetReferredShape(c, referred)) continue;
        walk(referred, X_WL * XCAFDoc_ShapeTool::GetLocation(c).Transformation());
      }
      return;
    }
    StepInstance inst;
    inst.product = label_name(label);
    const double s = kMetresPerOcctUnit;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) inst.X_WP.linear()(r, c) = X_WL.Value(r + 1, c + 1);
      inst.X_WP.translation()[r] = X_WL.Value(r + 1, 4) * s;
    }
    out.push_back(inst);
  };
  TDF_LabelSequence free;
  tool->GetFreeShapes(free);
  for (int i = 1; i <= free.Length(); ++i) walk(free.Value(i), gp_Trsf());
  return out;
}

void write_step_product_brep(const std::string& step_path, const std::string& product, const std::string& brep_path) {
  STEPCAFControl_Reader reader;
  Handle(TDocStd_Document) doc;
  read_step_document(step_path, reader, doc);
  const Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  TDF_LabelSequence shapes;
  tool->GetShapes(shapes);
  std::string names;
  for (int i = 1; i <= shapes.Length(); ++i) {
    const TDF_Label label = shapes.Value(i);
    if (!XCAFDoc_ShapeTool::IsSimpleShape(label)) continue;
    const std::string name = label_name(label);
    names += (names.empty() ? "" : ", ") + name;
    if (name != product) continue;
    const TopoDS_Shape shape = XCAFDoc_ShapeTool::GetShape(label);
    if (!BRepTools::Write(shape, brep_path.c_str())) {
      throw CadError(fmt::format("{}: cannot write product {}'s B-rep to {}", step_path, product, brep_path));
    }
    return;
  }
  throw CadError(fmt::format("{}: no product named {} (it has: {})", step_path, product, names));
}

}  // namespace stewie::geometry
