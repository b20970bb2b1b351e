#include "dynamics/mjcf_export.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>

#include "dynamics/kinematics.h"
#include "dynamics/reactions.h"
#include "dynamics/servo_model.h"
#include "geometry/body.h"
#include "geometry/mesh_export.h"
#include "geometry/units.h"

namespace stewie::dynamics {
namespace {
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Every number with round-trip precision: the cross-check compares torques at 1e-9.
std::string num(double v) { return fmt::format("{:.17g}", v); }
std::string vec(const Vector3d& v) { return fmt::format("{} {} {}", num(v.x()), num(v.y()), num(v.z())); }
// MJCF quaternions are w x y z.
std::string quat(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return fmt::format("{} {} {} {}", num(q.w()), num(q.x()), num(q.y()), num(q.z()));
}
std::string pose_attrs(const Isometry3d& X) {
  return fmt::format("pos=\"{}\" quat=\"{}\"", vec(X.translation()), quat(X.linear()));
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}
// An XML comment may not contain "--".
std::string comment(const std::string& s) {
  std::string out = s;
  for (std::size_t p; (p = out.find("--")) != std::string::npos;) out.replace(p, 2, "- -");
  return "<!-- " + out + " -->";
}
// Mesh file names: letters, digits, '.', '_' and '-' only.
std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') ? c : '_';
  return out;
}

// A body's <inertial>: the centre of mass and the central inertia in the body's own axes
// (fullinertia order: Ixx Iyy Izz Ixy Ixz Iyz). Nothing for a massless (fixed) body.
std::string inertial(const geometry::MassProperties& mp, const std::string& indent) {
  if (mp.mass_kg <= 0.0) return indent + comment("no mass") + "\n";
  const Matrix3d& I = mp.I_Bcm_B;
  return fmt::format("{}<inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n", indent,
                     vec(mp.p_BoBcm_B), num(mp.mass_kg), num(I(0, 0)), num(I(1, 1)), num(I(2, 2)), num(I(0, 1)),
                     num(I(0, 2)), num(I(1, 2)));
}

class Writer {
 public:
  Writer(const MjcfOptions& options, MjcfDocument* doc) : options_(options), doc_(doc) {}

  // The geoms of one body's parts, in the body frame. Geoms are for viewing only: the body's
  // <inertial> carries the mass (compiler inertiafromgeom="false") and the defaults turn
  // contacts off (stewie models none).
  std::string geoms(const geometry::Body& body, const std::string& prefix, const std::string& rgba,
                    const std::string& indent) {
    std::string out;
    for (const geometry::Part& part : body.parts) {
      const std::string name = escape(prefix + body.name + "." + part.name);
      const std::string head = fmt::format("{}<geom name=\"{}\" rgba=\"{}\" ", indent, name, rgba);
      const Isometry3d& X = part.X_BS;
      if (!std::holds_alternative<geometry::MeshShape>(part.shape)) ++primitive_parts_;
      if (const auto* b = std::get_if<geometry::Box>(&part.shape)) {
        out += head + fmt::format("type=\"box\" size=\"{}\" {}/>\n", vec(0.5 * b->size_m), pose_attrs(X));
      } else if (const auto* c = std::get_if<geometry::Cylinder>(&part.shape)) {
        out += head + fmt::format("type=\"cylinder\" size=\"{} {}\" {}/>\n", num(c->radius_m), num(0.5 * c->length_m),
                                  pose_attrs(X * z_to_axis(c->axis)));
      } else if (const auto* s = std::get_if<geometry::Sphere>(&part.shape)) {
        out += head + fmt::format("type=\"sphere\" size=\"{}\" {}/>\n", num(s->radius_m), pose_attrs(X));
      } else if (const auto* m = std::get_if<geometry::MeshShape>(&part.shape)) {
        if (options_.meshes) {
          out += head + fmt::format("type=\"mesh\" mesh=\"{}\" {}/>\n", mesh_asset(body.name + "." + part.name, m->mesh),
                                    pose_attrs(X));
        } else {
          // Fallback: the mesh's bounding box, centred where the mesh is.
          const geometry::Box3 bb = geometry::bounding_box(*m->mesh);
          Isometry3d Xc = X;
          Xc.translate(0.5 * (bb.min + bb.max));
          out += indent + comment(fmt::format("{}: CAD mesh {} replaced by its bounding box (meshes off)", name, m->source)) +
                 "\n";
          out += head + fmt::format("type=\"box\" size=\"{}\" {}/>\n", vec(0.5 * (bb.max - bb.min)), pose_attrs(Xc));
        }
      } else if (const auto* t = std::get_if<geometry::Tube>(&part.shape)) {
        // MJCF has no tube primitive: a tessellated mesh, or its outer cylinder without meshes.
        if (options_.meshes) {
          auto mesh = std::make_shared<geometry::TriangleMesh>(geometry::tessellate(part.shape));
          out += indent + comment(fmt::format("{}: tube as a 48-facet mesh (MJCF has no tube primitive)", name)) + "\n";
          out += head + fmt::format("type=\"mesh\" mesh=\"{}\" {}/>\n", mesh_asset(body.name + "." + part.name, mesh),
                                    pose_attrs(X));
        } else {
          out += indent + comment(fmt::format("{}: tube drawn as its outer cylinder (meshes off)", name)) + "\n";
          out += head + fmt::format("type=\"cylinder\" size=\"{} {}\" {}/>\n", num(t->outer_radius_m),
                                    num(0.5 * t->length_m), pose_attrs(X * z_to_axis(t->axis)));
        }
      }
    }
    return out;
  }

  int primitive_parts() const { return primitive_parts_; }

  std::string assets() const {
    std::string out;
    // In the order the geoms first use them (deterministic output).
    for (const MjcfMeshFile& m : doc_->meshes)
      out += fmt::format("    <mesh name=\"{}\" file=\"{}\"/>\n", mesh_names_.at(m.mesh.get()), m.file);
    return out;
  }

 private:
  // The frame whose z is the body frame's axis `axis` (MJCF cylinders lie along z).
  static Isometry3d z_to_axis(int axis) {
    Isometry3d X = Isometry3d::Identity();
    if (axis == 0) X.linear() = Eigen::AngleAxisd(0.5 * units::kPi, Vector3d::UnitY()).toRotationMatrix();
    if (axis == 1) X.linear() = Eigen::AngleAxisd(-0.5 * units::kPi, Vector3d::UnitX()).toRotationMatrix();
    return X;
  }
  // One asset (and one file) per distinct mesh: the three legs share their crank and rod meshes.
  std::string mesh_asset(const std::string& base_name, const std::shared_ptr<const geometry::TriangleMesh>& mesh) {
    auto it = mesh_names_.find(mesh.get());
    if (it != mesh_names_.end()) return it->second;
    std::string name = file_safe(base_name);
    for (int k = 2; used_.count(name); ++k) name = file_safe(base_name) + fmt::format("_{}", k);
    used_[name] = true;
    mesh_names_[mesh.get()] = name;
    doc_->meshes.push_back({name + ".stl", mesh});
    return name;
  }

  const MjcfOptions& options_;
  MjcfDocument* doc_;
  std::map<const geometry::TriangleMesh*, std::string> mesh_names_;
  std::map<std::string, bool> used_;
  int primitive_parts_ = 0;
};

// Writes `path` whole: a temporary beside it, then a rename.
void write_whole(const std::string& path, const std::function<void(const std::string&)>& write_to) {
  const std::string tmp = path + ".tmp";
  try {
    write_to(tmp);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: cannot write the file ({})", path, e.what()));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: cannot write the file (rename failed)", path));
  }
}
}  // namespace

MjcfDocument mjcf_document(const Robot& robot, const MjcfOptions& o, const std::string& mesh_dir) {
  MjcfDocument doc;
  const Kinematics kin(robot);
  const Configuration home = kin.complete(Vector3d::Zero(), kin.home());
  const BodyPoses X = kin.body_poses(home);
  // The plants' own mass properties: the crank is the geometry's alone, and the rotor is the
  // hinge's armature, as in every plant (MovingMasses::rotor_inertia_kgm2).
  const MovingMasses masses = MovingMasses::of(robot, o.payload);
  const geometry::MassProperties crank_mp = geometry::body_mass_properties(robot.crank);
  const geometry::MassProperties base_mp = geometry::body_mass_properties(robot.base);
  const ServoSpec& s = robot.servo;
  Writer w(o, &doc);

  // What MJCF cannot say exactly; each note is also a comment at the top of the file.
  if (s.deadband_us > 0.0 || s.backlash_rad > 0.0)
    doc.notes.push_back(fmt::format("ASSUMPTION: the servos' dead band ({:g} us) and backlash ({:g} rad) are left out; "
                                    "MuJoCo's position actuator has neither",
                                    s.deadband_us, s.backlash_rad));
  if (s.friction_Nm > 0.0)
    doc.notes.push_back(fmt::format("servo friction {:g} N m as hinge frictionloss (MuJoCo's Coulomb constraint; "
                                    "stewie smooths it with tanh(w / {:g} rad/s))",
                                    s.friction_Nm, kFrictionSmoothing_radps));
  if (s.hard_stop_rad > 0.0)
    doc.notes.push_back(fmt::format("the gear train's end stops at +-{:.4f} rad as hinge limits (MuJoCo's soft limit "
                                    "constraint; stewie's stop is a spring of 100 x the position gain)",
                                    s.hard_stop_rad));
  doc.notes.push_back(fmt::format("the servo command is ctrl, rad, held by the caller; stewie samples and holds it "
                                  "once per {:g} Hz PWM frame and maps pulses through the calibration",
                                  s.frame_hz));
  if (!o.meshes) doc.notes.push_back("meshes off: CAD parts drawn as primitive geoms (their bounding boxes)");
  if (o.payload.mass_kg > 0.0)
    doc.notes.push_back(fmt::format("the plate body includes a {:g} kg payload (centre of mass {} m in the plate frame)",
                                    o.payload.mass_kg, vec(o.payload.p_PQ_P)));

  std::string body;
  const std::string base_rgba = "0.5 0.5 0.55 1", moving_rgba = "0.85 0.55 0.2 1";
  body += "    <body name=\"base\">\n";
  body += inertial(base_mp, "      ");
  body += w.geoms(robot.base, "", base_rgba, "      ");
  for (int i = 0; i < kNumLegs; ++i) {
    const std::string leg = escape(robot.legs[i].name);
    const Isometry3d X_CR = X.X_BC[i].inverse() * X.X_BR[i];
    body += fmt::format("      <body name=\"{}.crank\" {}>\n", leg, pose_attrs(X.X_BC[i]));
    body += inertial(crank_mp, "        ");
    body += fmt::format("        <joint name=\"{}.servo\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" armature=\"{}\" "
                        "damping=\"{}\" frictionloss=\"{}\"{}/>\n",
                        leg, num(s.rotor_inertia_kgm2), num(s.back_emf_damping_Nms_per_rad()), num(s.friction_Nm),
                        s.hard_stop_rad > 0.0
                            ? fmt::format(" limited=\"true\" range=\"{} {}\"", num(-s.hard_stop_rad), num(s.hard_stop_rad))
                            : std::string());
    body += w.geoms(robot.crank, robot.legs[i].name + ".", moving_rgba, "        ");
    body += fmt::format("        <body name=\"{}.rod\" {}>\n", leg, pose_attrs(X_CR));
    body += inertial(masses.rod, "          ");
    body += fmt::format("          <joint name=\"{}.elbow\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\"/>\n", leg);
    body += w.geoms(robot.rod, robot.legs[i].name + ".", moving_rgba, "          ");
    body += fmt::format("          <site name=\"{}.ball\" pos=\"{} 0 0\"/>\n", leg, num(robot.rod_length_m));
    body += "        </body>\n      </body>\n";
  }
  body += "    </body>\n";
  // A free joint must sit on a top-level body; the base is at the world origin, so the plate's
  // pose in the world is its pose in B.
  body += fmt::format("    <body name=\"plate\" {}>\n", pose_attrs(X.X_BP));
  body += "      <freejoint name=\"plate\"/>\n";
  body += inertial(masses.plate_and_payload, "      ");
  body += w.geoms(robot.plate, "", moving_rgba, "      ");
  body += "      <site name=\"plate.point\" pos=\"0 0 0\"/>\n";
  body += "    </body>\n";

  if (w.primitive_parts() > 0)
    doc.notes.push_back(fmt::format("{} parts are simple solids in the robot file, not CAD: drawn as MJCF primitives "
                                    "(box, cylinder, sphere; a tube as a mesh). Geoms are for viewing only",
                                    w.primitive_parts()));
  std::string eq, act;
  const std::string solref = fmt::format("{} 1", num(o.connect_timeconst_s));
  const std::string solimp = fmt::format("{0} {0} 0.001 0.5 2", num(o.connect_impedance));
  for (int i = 0; i < kNumLegs; ++i) {
    const std::string leg = escape(robot.legs[i].name);
    eq += fmt::format("    <connect name=\"{}.ball\" body1=\"{}.rod\" body2=\"plate\" anchor=\"{} 0 0\" solref=\"{}\" "
                      "solimp=\"{}\"/>\n",
                      leg, leg, num(robot.rod_length_m), solref, solimp);
    // servo_model.h below its dead band: drive = clamp(kp (ctrl - q) - d qdot, +-stall); the
    // back-EMF (stall / no-load speed) acts outside the clamp, as the hinge's damping.
    // (0.0 - d, not -d: no "-0" in the file when there is no damping.)
    act += fmt::format("    <general name=\"{}.servo\" joint=\"{}.servo\" gaintype=\"fixed\" gainprm=\"{}\" "
                       "biastype=\"affine\" biasprm=\"0 {} {}\" ctrllimited=\"true\" ctrlrange=\"{} {}\" "
                       "forcelimited=\"true\" forcerange=\"{} {}\"/>\n",
                       leg, leg, num(s.position_gain_Nm_per_rad), num(-s.position_gain_Nm_per_rad),
                       num(0.0 - s.damping_Nms_per_rad), num(s.min_angle_rad), num(s.max_angle_rad), num(-s.stall_torque_Nm),
                       num(s.stall_torque_Nm));
  }

  std::string& x = doc.xml;
  x += fmt::format("<mujoco model=\"{}\">\n", escape(robot.name));
  x += "  " + comment(fmt::format("Written by stewie export-mjcf from {}. SI units; the world frame is the base frame B. "
                                  "Assembled at the home pose: qpos0 = every servo at 0. docs/mujoco.md has the mapping.",
                                  robot.source_file.empty() ? robot.name : robot.source_file)) +
       "\n";
  for (const std::string& n : doc.notes) x += "  " + comment(n) + "\n";
  x += fmt::format("  <compiler angle=\"radian\" inertiafromgeom=\"false\"{}/>\n",
                   doc.meshes.empty() ? "" : fmt::format(" meshdir=\"{}\"", escape(mesh_dir)));
  x += fmt::format("  <option timestep=\"{}\" gravity=\"{}\"/>\n", num(o.timestep_s), vec(o.gravity_B_mps2));
  x += "  <default>\n    <geom contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n  </default>\n";
  const std::string assets = w.assets();
  if (!assets.empty()) x += "  <asset>\n" + assets + "  </asset>\n";
  x += "  <worldbody>\n" + body + "  </worldbody>\n";
  x += "  <equality>\n" + eq + "  </equality>\n";
  x += "  <actuator>\n" + act + "  </actuator>\n";
  x += "</mujoco>\n";
  return doc;
}

MjcfDocument write_mjcf(const Robot& robot, const std::string& path, const MjcfOptions& options) {
  namespace fs = std::filesystem;
  const fs::path out(path);
  const std::string mesh_dir = out.stem().string() + ".meshes";
  // Nothing is created outside an existing directory (the mesh folder only inside it).
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw std::runtime_error(fmt::format("{}: cannot write the file (no directory {})", path, parent.string()));
  MjcfDocument doc = mjcf_document(robot, options, mesh_dir);
  if (!doc.meshes.empty()) {
    const fs::path dir = parent / mesh_dir;
    fs::create_directory(dir, ec);
    if (ec) throw std::runtime_error(fmt::format("{}: cannot create the mesh directory ({})", dir.string(), ec.message()));
    for (const MjcfMeshFile& m : doc.meshes) {
      const std::string file = (dir / m.file).string();
      write_whole(file, [&](const std::string& tmp) { geometry::write_stl(*m.mesh, tmp, geometry::LengthUnit::kMetre); });
    }
  }
  write_whole(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw std::runtime_error("cannot open it");
    const bool ok = std::fputs(doc.xml.c_str(), f) >= 0;
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("write failed");
  });
  return doc;
}

}  // namespace stewie::dynamics
