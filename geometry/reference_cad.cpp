// The OpenCASCADE translation unit that builds STEWIE's solids and writes the STEP assembly.
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepAlgoAPI_Fuse.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <Interface_Static.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <STEPControl_Controller.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <gp_Ax2.hxx>
#include <gp_Trsf.hxx>

#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <fmt/format.h>
#include <map>
#include <variant>

#include "geometry/cad_import.h"
#include "geometry/reference_cad.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {
// OpenCASCADE works in millimetres here, as STEP files usually do.
double mm(double m) { return units::m_to_mm(m); }

TopoDS_Shape cut(const TopoDS_Shape& a, const TopoDS_Shape& b) {
  BRepAlgoAPI_Cut op(a, b);
  if (!op.IsDone()) throw CadError("OpenCASCADE boolean cut failed");
  return op.Shape();
}
TopoDS_Shape fuse(const TopoDS_Shape& a, const TopoDS_Shape& b) {
  BRepAlgoAPI_Fuse op(a, b);
  if (!op.IsDone()) throw CadError("OpenCASCADE boolean fuse failed");
  return op.Shape();
}
// A cylinder of radius r from `base` along `dir` for length h (all in mm).
TopoDS_Shape cylinder(gp_Pnt base, gp_Dir dir, double r, double h) {
  return BRepPrimAPI_MakeCylinder(gp_Ax2(base, dir), r, h).Shape();
}
TopoDS_Shape centred_box(const Eigen::Vector3d& size_m, const Eigen::Vector3d& centre_m) {
  const Eigen::Vector3d lo = centre_m - size_m / 2;
  return BRepPrimAPI_MakeBox(gp_Pnt(mm(lo.x()), mm(lo.y()), mm(lo.z())), mm(size_m.x()), mm(size_m.y()), mm(size_m.z())).Shape();
}
// A disc centred on the origin along z, with a centre hole.
TopoDS_Shape holed_disc(double radius_m, double thickness_m, double hole_d_m, double z0_m) {
  TopoDS_Shape disc = cylinder(gp_Pnt(0, 0, mm(z0_m)), gp::DZ(), mm(radius_m), mm(thickness_m));
  if (hole_d_m > 0) disc = cut(disc, cylinder(gp_Pnt(0, 0, mm(z0_m) - 1), gp::DZ(), mm(hole_d_m / 2), mm(thickness_m) + 2));
  return disc;
}

std::map<std::string, TopoDS_Shape> make_products(const ReferenceCadParams& p) {
  std::map<std::string, TopoDS_Shape> s;
  // top_plate: 85 mm disc, top surface at z = 0, socket holes and a centre hole.
  TopoDS_Shape plate = holed_disc(p.plate_radius_m, p.plate_thickness_m, p.centre_hole_diameter_m, -p.plate_thickness_m);
  for (const auto& xy : p.socket_xy_m) {
    plate = cut(plate, cylinder(gp_Pnt(mm(xy.x()), mm(xy.y()), -mm(p.plate_thickness_m) - 1), gp::DZ(),
                                mm(p.socket_diameter_m / 2), mm(p.plate_thickness_m) + 2));
  }
  s["top_plate"] = plate;
  // link1: a bar along x with pin holes on the servo axis and at the elbow (along z), and the
  // servo-horn hub on the -z side around the servo axis.
  TopoDS_Shape crank = centred_box(p.crank_box_m, {p.crank_box_centre_x_m, 0, 0});
  crank = fuse(crank, cylinder(gp_Pnt(0, 0, -mm(p.crank_box_m.z() / 2) - mm(p.hub_length_m)), gp::DZ(), mm(p.hub_radius_m),
                               mm(p.hub_length_m) + 0.5));
  for (double x : {0.0, p.crank_length_m}) {
    crank = cut(crank, cylinder(gp_Pnt(mm(x), 0, -mm(p.crank_box_m.z()) - mm(p.hub_length_m) - 1), gp::DZ(),
                                mm(p.pin_hole_diameter_m / 2), 2 * mm(p.crank_box_m.z()) + mm(p.hub_length_m) + 2));
  }
  s["link1"] = crank;
  // link2: the rod, from the elbow to the ball centre along x.
  s["link2"] = cylinder(gp_Pnt(0, 0, 0), gp::DX(), mm(p.rod_radius_m), mm(p.rod_length_m));
  s["ball_joint"] = BRepPrimAPI_MakeSphere(gp_Pnt(0, 0, 0), mm(p.ball_radius_m)).Shape();
  s["base_plate"] = holed_disc(p.plate_radius_m, p.base_plate_thickness_m, p.cable_hole_diameter_m, -p.base_plate_thickness_m / 2);
  s["middle_plate"] = holed_disc(p.plate_radius_m, p.middle_plate_thickness_m, p.cable_hole_diameter_m, -p.middle_plate_thickness_m / 2);
  s["servo"] = centred_box(p.servo_box_m, Eigen::Vector3d::Zero());
  return s;
}

gp_Trsf to_trsf(const Eigen::Isometry3d& X) {
  gp_Trsf T;
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d t = units::m_to_mm(Eigen::Vector3d(X.translation()));
  T.SetValues(R(0, 0), R(0, 1), R(0, 2), t.x(), R(1, 0), R(1, 1), R(1, 2), t.y(), R(2, 0), R(2, 1), R(2, 2), t.z());
  return T;
}
}  // namespace

Eigen::Isometry3d product_frame_in_part(const ReferenceCadParams& p, const std::string& product) {
  Eigen::Isometry3d X_SP = Eigen::Isometry3d::Identity();
  if (product == "top_plate") X_SP.translation() = Eigen::Vector3d(0, 0, p.plate_thickness_m / 2);
  if (product == "link1") X_SP.translation() = Eigen::Vector3d(-p.crank_box_centre_x_m, 0, 0);
  if (product == "link2") X_SP.translation() = Eigen::Vector3d(-p.rod_length_m / 2, 0, 0);
  return X_SP;
}

namespace {
// One product per name, each placed by its instances, as an AP203/214/242 assembly in mm.
void write_assembly(const std::map<std::string, TopoDS_Shape>& products, const std::vector<ProductInstance>& instances,
                    const std::string& path, StepSchema schema) {
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));  // no transfer chatter
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  const Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  std::map<std::string, TDF_Label> labels;
  for (const auto& [name, shape] : products) {
    const TDF_Label label = tool->AddShape(shape, false);
    TDataStd_Name::Set(label, TCollection_ExtendedString(name.c_str()));
    labels[name] = label;
  }
  const TDF_Label assembly = tool->NewShape();
  TDataStd_Name::Set(assembly, "stewie");
  for (const auto& inst : instances) {
    const auto it = labels.find(inst.product);
    if (it == labels.end()) throw CadError(fmt::format("no product '{}' in the assembly", inst.product));
    tool->AddComponent(assembly, it->second, TopLoc_Location(to_trsf(inst.X_WP)));
  }
  tool->UpdateAssemblies();
  STEPControl_Controller::Init();  // registers the write.step.* parameters before they are set
  Interface_Static::SetCVal("write.step.schema",
                            schema == StepSchema::kAP203 ? "AP203" : schema == StepSchema::kAP242 ? "AP242DIS" : "AP214IS");
  Interface_Static::SetCVal("write.step.unit", "MM");
  STEPCAFControl_Writer writer;
  writer.SetNameMode(true);
  if (!writer.Transfer(doc, STEPControl_AsIs)) throw CadError(fmt::format("{}: STEP transfer failed", path));
  if (writer.Write(path.c_str()) != IFSelect_RetDone) throw CadError(fmt::format("{}: cannot write the STEP file", path));
}

// A part's analytic shape as a solid centred on its frame, as geometry/shapes.h defines them.
TopoDS_Shape solid_of(const std::string& name, const Shape& shape) {
  const gp_Dir axes[3] = {gp::DX(), gp::DY(), gp::DZ()};
  auto along = [&](int axis, double length_m) {
    Eigen::Vector3d base = Eigen::Vector3d::Zero();
    base[axis] = -length_m / 2;
    return gp_Pnt(mm(base.x()), mm(base.y()), mm(base.z()));
  };
  if (const auto* b = std::get_if<Box>(&shape)) return centred_box(b->size_m, Eigen::Vector3d::Zero());
  if (const auto* c = std::get_if<Cylinder>(&shape)) return cylinder(along(c->axis, c->length_m), axes[c->axis], mm(c->radius_m), mm(c->length_m));
  if (const auto* t = std::get_if<Tube>(&shape)) {
    TopoDS_Shape outer = cylinder(along(t->axis, t->length_m), axes[t->axis], mm(t->outer_radius_m), mm(t->length_m));
    if (t->inner_radius_m <= 0) return outer;
    return cut(outer, cylinder(along(t->axis, t->length_m + 0.002), axes[t->axis], mm(t->inner_radius_m), mm(t->length_m) + 2));
  }
  if (const auto* s = std::get_if<Sphere>(&shape)) return BRepPrimAPI_MakeSphere(gp_Pnt(0, 0, 0), mm(s->radius_m)).Shape();
  throw CadError(fmt::format("part '{}': a mesh shape cannot be written as a STEP solid (only box, cylinder, tube and sphere)", name));
}
}  // namespace

void write_reference_step(const ReferenceCadParams& params, const std::vector<ProductInstance>& instances,
                          const std::string& path, StepSchema schema) {
  write_assembly(make_products(params), instances, path, schema);
}

void write_shapes_step(const std::map<std::string, Shape>& products, const std::vector<ProductInstance>& instances,
                       const std::string& path, StepSchema schema) {
  std::map<std::string, TopoDS_Shape> solids;
  for (const auto& [name, shape] : products) solids[name] = solid_of(name, shape);
  write_assembly(solids, instances, path, schema);
}

}  // namespace stewie::geometry
