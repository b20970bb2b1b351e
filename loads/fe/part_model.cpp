#include "loads/fe/part_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <set>
#include <stdexcept>

#include "geometry/body.h"
#include "geometry/skew.h"
#include "geometry/units.h"

namespace stewie::loads::fe {
namespace {

using dynamics::BodyKind;
using dynamics::JointType;

const geometry::Body& body_of(const dynamics::Robot& robot, BodyKind kind) {
  switch (kind) {
    case BodyKind::kPlate: return robot.plate;
    case BodyKind::kCrank: return robot.crank;
    case BodyKind::kRod: return robot.rod;
    default: return robot.base;
  }
}

bool has_solid(const geometry::Part& p) {
  if (const auto* m = std::get_if<geometry::MeshShape>(&p.shape)) return !m->step_path.empty() || m->mesh != nullptr;
  return true;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t dot = s.find('.'); ; dot = s.find('.', start)) {
    out.push_back(s.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

// A joint of the part's body: its id, and whether the body is the joint's child (the reaction
// acts on it as it is) or its parent (the opposite).
struct BodyJoint {
  int id;
  bool child;
};
std::vector<BodyJoint> joints_of(const PartRef& ref) {
  using dynamics::joint_id;
  switch (ref.body) {
    case BodyKind::kPlate:
      return {{joint_id(0, JointType::kBall), true}, {joint_id(1, JointType::kBall), true}, {joint_id(2, JointType::kBall), true}};
    case BodyKind::kCrank:
      return {{joint_id(ref.leg, JointType::kServo), true}, {joint_id(ref.leg, JointType::kElbow), false}};
    case BodyKind::kRod:
      return {{joint_id(ref.leg, JointType::kElbow), true}, {joint_id(ref.leg, JointType::kBall), false}};
    default: return {};
  }
}

// Where a joint is in its body's frame, and its axis (zero for a ball).
void joint_in_body(const dynamics::Robot& robot, const PartRef& ref, int id, Eigen::Vector3d* p, Eigen::Vector3d* axis) {
  const int leg = dynamics::joint_leg(id);
  switch (dynamics::joint_type(id)) {
    case JointType::kBall:
      *axis = Eigen::Vector3d::Zero();
      *p = ref.body == BodyKind::kPlate ? robot.legs[leg].p_PBall_P : Eigen::Vector3d(robot.rod_length_m, 0, 0);
      return;
    case JointType::kServo:
      *p = Eigen::Vector3d::Zero();
      *axis = Eigen::Vector3d::UnitZ();
      return;
    case JointType::kElbow:
      *p = ref.body == BodyKind::kCrank ? Eigen::Vector3d(robot.crank_length_m, 0, 0) : Eigen::Vector3d::Zero();
      *axis = Eigen::Vector3d::UnitZ();
      return;
  }
}

// Distance from x to the joint: to the ball centre, or to a revolute's axis line.
double joint_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& p, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d d = x - p;
  if (axis.squaredNorm() == 0) return d.norm();
  return (d - axis * axis.dot(d)).norm();
}

// The seat of a point: boundary nodes within (nearest + width), then their area shares from
// the boundary triangles whose corners are all in it (consistent weights of a six-node
// triangle under a uniform traction: nothing at the corners, a third of its area at each
// midside node). `keep` filters candidates further (the load patch keeps its top face).
template <class Keep>
Seat make_seat(const geometry::TetMesh& mesh, const std::vector<char>& on_boundary, std::string name, int id,
               const Eigen::Vector3d& p, const Eigen::Vector3d& axis, double width, Keep keep) {
  Seat seat;
  seat.name = std::move(name);
  seat.joint_id = id;
  seat.p_S = p;
  seat.axis_S = axis;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mesh.nodes_S_m.size(); ++i) {
    if (on_boundary[i]) nearest = std::min(nearest, joint_distance(mesh.nodes_S_m[i], p, axis));
  }
  std::vector<char> in(mesh.nodes_S_m.size(), 0);
  for (std::size_t i = 0; i < mesh.nodes_S_m.size(); ++i) {
    if (on_boundary[i] && joint_distance(mesh.nodes_S_m[i], p, axis) <= nearest + width) in[i] = 1;
  }
  keep(&in);
  std::vector<double> w(mesh.nodes_S_m.size(), 0.0);
  for (const auto& t : mesh.boundary) {
    if (!in[t[0]] || !in[t[1]] || !in[t[2]]) continue;
    const auto& x = mesh.nodes_S_m;
    const double a = 0.5 * (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).norm();
    for (int k = 3; k < 6; ++k) w[t[k]] += a / 3.0;
    seat.area_m2 += a;
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i] > 0) seat.nodes.push_back(static_cast<int>(i)), seat.weights.push_back(w[i]);
  }
  return seat;
}

}  // namespace

std::vector<int> part_joint_ids(const PartRef& ref) {
  std::vector<int> ids;
  for (const BodyJoint& j : joints_of(ref)) ids.push_back(j.id);
  return ids;
}

bool is_printed_polymer(const std::string& material) {
  static const std::set<std::string> printed = {"ABS", "PLA", "PETG", "nylon"};
  return printed.count(material) > 0;
}

double default_print_knockdown(const std::string& material) { return is_printed_polymer(material) ? 0.5 : 1.0; }

std::optional<PartRef> find_part(const dynamics::Robot& robot, const std::string& spec, std::string* why) {
  std::vector<std::string> words = split(spec);
  PartRef ref;
  std::size_t next = 0;
  auto leg_of = [](const std::string& w) -> int {
    if (w.size() == 4 && w.rfind("leg", 0) == 0 && w[3] >= '1' && w[3] <= '0' + dynamics::kNumLegs) return w[3] - '1';
    return -1;
  };
  auto body_named = [](const std::string& w, BodyKind* kind) {
    if (w == "plate") return *kind = BodyKind::kPlate, true;
    if (w == "crank") return *kind = BodyKind::kCrank, true;
    if (w == "rod") return *kind = BodyKind::kRod, true;
    return false;
  };
  auto part_index = [&](const geometry::Body& b, const std::string& name) -> int {
    for (std::size_t i = 0; i < b.parts.size(); ++i)
      if (b.parts[i].name == name) return static_cast<int>(i);
    return -1;
  };
  auto part_names = [&](const geometry::Body& b) {
    std::string s;
    for (const auto& p : b.parts) s += (s.empty() ? "" : ", ") + p.name;
    return s;
  };
  const int leg = words.empty() ? -1 : leg_of(words[0]);
  if (leg >= 0) {
    ref.leg = leg;
    next = 1;
    if (next < words.size() && body_named(words[next], &ref.body) && ref.body != BodyKind::kPlate) {
      ++next;
    } else if (next < words.size()) {
      // legN.PART: the crank's or the rod's part of that name.
      const int c = part_index(robot.crank, words[next]), r = part_index(robot.rod, words[next]);
      if (c < 0 && r < 0) {
        *why = fmt::format("{}: a leg's crank or rod, or one of their parts (crank: {}; rod: {})", spec,
                           part_names(robot.crank), part_names(robot.rod));
        return std::nullopt;
      }
      ref.body = c >= 0 ? BodyKind::kCrank : BodyKind::kRod;
    } else {
      *why = fmt::format("{}: name the leg's body too (`{}.crank` or `{}.rod`)", spec, words[0], words[0]);
      return std::nullopt;
    }
  } else if (!words.empty() && words[0] == "plate") {
    ref.body = BodyKind::kPlate;
    next = 1;
  } else if (words.size() == 1) {
    if (part_index(robot.plate, words[0]) >= 0) {
      ref.body = BodyKind::kPlate;
    } else if (part_index(robot.crank, words[0]) >= 0 || part_index(robot.rod, words[0]) >= 0) {
      *why = fmt::format("{} is a part of every leg, and each leg loads it differently: name the leg (`leg1.{}`)", spec,
                         spec);
      return std::nullopt;
    } else {
      *why = fmt::format("{}: expected `plate`, `legN.crank`, `legN.rod`, or a part's name (plate: {}; crank: {}; rod: {})",
                         spec, part_names(robot.plate), part_names(robot.crank), part_names(robot.rod));
      return std::nullopt;
    }
  } else {
    *why = fmt::format("{}: expected `plate`, `legN.crank`, `legN.rod` or one of their parts", spec);
    return std::nullopt;
  }
  const geometry::Body& body = body_of(robot, ref.body);
  const std::string body_label = ref.body == BodyKind::kPlate ? "plate"
                                                               : fmt::format("leg{}.{}", ref.leg + 1,
                                                                             ref.body == BodyKind::kCrank ? "crank" : "rod");
  std::string part_name;
  if (words.size() == 1 && ref.body == BodyKind::kPlate && words[0] != "plate") part_name = words[0];
  if (next < words.size()) part_name = words[next++];
  if (next < words.size()) {
    *why = fmt::format("{}: too many names (expected BODY or BODY.PART)", spec);
    return std::nullopt;
  }
  if (!part_name.empty()) {
    ref.part = part_index(body, part_name);
    if (ref.part < 0) {
      *why = fmt::format("{}: {} has no part {} (it has: {})", spec, body_label, part_name, part_names(body));
      return std::nullopt;
    }
  } else {
    // The body's heaviest part: its structure (a rod's ball rides on it).
    double heaviest = -1;
    for (std::size_t i = 0; i < body.parts.size(); ++i) {
      const double m = geometry::part_mass_properties(body.parts[i]).mass_kg;
      if (has_solid(body.parts[i]) && m > heaviest) heaviest = m, ref.part = static_cast<int>(i);
    }
    if (heaviest < 0) {
      *why = fmt::format("{}: {} has no part with a solid", spec, body_label);
      return std::nullopt;
    }
  }
  ref.label = body_label + "." + body.parts[ref.part].name;
  return ref;
}

PartModel build_part_model(const dynamics::Robot& robot, const PartRef& ref, const MeshSpec& spec, double knockdown,
                           bool cad_density) {
  PartModel m;
  m.ref = ref;
  m.spec = spec;
  const geometry::Body& body = body_of(robot, ref.body);
  m.part = &body.parts.at(ref.part);
  m.X_BodyS = m.part->X_BS;
  const Eigen::Isometry3d X_SBody = m.X_BodyS.inverse();

  // The joints in S, refined around.
  geometry::TetMeshOptions options;
  options.size_m = spec.size_m;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> joint_points;  // p, axis
  for (const BodyJoint& j : joints_of(ref)) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::Zero();
    joint_in_body(robot, ref, j.id, &p, &axis);
    joint_points.push_back({X_SBody * p, X_SBody.linear() * axis});
    options.refinements.push_back({X_SBody * p, 2.0 * spec.size_m, spec.size_m * spec.hole_size_factor});
  }
  m.mesh = geometry::mesh_solid(m.part->shape, options);

  // Material: the robot file's, its modulus and strengths knocked down for a printed polymer,
  // the density the one the model's mass uses.
  const auto mat = geometry::find_material(m.part->material);
  if (!mat) throw std::runtime_error(fmt::format("{}: material {} has no elastic constants", ref.label, m.part->material));
  ModelMaterial& mm = m.material;
  mm.name = mat->name;
  mm.printed = is_printed_polymer(mat->name);
  mm.knockdown = knockdown >= 0 ? knockdown : default_print_knockdown(mat->name);
  mm.E_Pa = mat->youngs_Pa * mm.knockdown;
  mm.nu = mat->youngs_Pa / (2.0 * mat->shear_Pa) - 1.0;
  mm.yield_Pa = mat->yield_Pa * mm.knockdown;
  mm.ultimate_Pa = mat->ultimate_Pa * mm.knockdown;
  // The elements' own volume, curved sides and all (the same quadrature as their loads), so
  // the inertia load of the declared mass is the declared mass's.
  double volume = 0;
  for (const auto& f : body_field_nodal_loads(m.mesh, 1.0, Eigen::Vector3d::UnitX(), Eigen::Matrix3d::Zero(),
                                              Eigen::Vector3d::Zero())) {
    volume += f.x();
  }
  const double declared = m.part->declared_mass_kg.value_or(0.0);
  if (!cad_density && declared > 0 && volume > 0) {
    mm.rho_kgpm3 = declared / volume;
    mm.density_basis = fmt::format("its declared mass, {:.4g} g, over the mesh's volume (non-structural mass smeared)",
                                   units::kg_to_g(declared));
  } else {
    mm.rho_kgpm3 = m.part->density_kgpm3 > 0 ? m.part->density_kgpm3 : mat->density_kgpm3;
    mm.density_basis = "the material's density";
  }
  mm.mass_kg = mm.rho_kgpm3 * volume;

  // Seats, in joint order, then the plate's load patch.
  std::vector<char> on_boundary(m.mesh.nodes_S_m.size(), 0);
  for (const auto& t : m.mesh.boundary)
    for (int k : t) on_boundary[k] = 1;
  const auto joints = joints_of(ref);
  for (std::size_t k = 0; k < joints.size(); ++k) {
    m.seats.push_back(make_seat(m.mesh, on_boundary, dynamics::joint_name(joints[k].id), joints[k].id, joint_points[k].first,
                                joint_points[k].second, spec.seat_width_m, [](std::vector<char>*) {}));
  }
  if (ref.body == BodyKind::kPlate) {
    // The plate point's patch: within load_radius of it, on the face nearest it along the plate
    // normal (the top, where the payload sits).
    const Eigen::Vector3d p = X_SBody * Eigen::Vector3d::Zero();
    const Eigen::Vector3d n = X_SBody.linear() * Eigen::Vector3d::UnitZ();
    const auto& x = m.mesh.nodes_S_m;
    m.seats.push_back(make_seat(m.mesh, on_boundary, "load patch", -1, p, Eigen::Vector3d::Zero(), spec.load_radius_m,
                                [&](std::vector<char>* in) {
                                  double top = -std::numeric_limits<double>::infinity();
                                  for (std::size_t i = 0; i < x.size(); ++i)
                                    if ((*in)[i]) top = std::max(top, n.dot(x[i] - p));
                                  for (std::size_t i = 0; i < x.size(); ++i)
                                    if ((*in)[i] && n.dot(x[i] - p) < top - 1e-5) (*in)[i] = 0;
                                }));
  }
  for (const Seat& s : m.seats) {
    if (s.nodes.size() < 3) {
      throw geometry::MeshingError(fmt::format("{}: the seat of {} has {} nodes on the mesh (make mesh_size_mm smaller)",
                                               ref.label, s.name, s.nodes.size()));
    }
  }
  return m;
}

Eigen::Vector3d add_distributing_coupling(const geometry::TetMesh& mesh, const Seat& seat, const Eigen::Vector3d& r0,
                                          const Eigen::Vector3d& F, const Eigen::Vector3d& M,
                                          std::vector<Eigen::Vector3d>* nodal) {
  double W = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < seat.nodes.size(); ++k) W += seat.weights[k], c += seat.weights[k] * mesh.nodes_S_m[seat.nodes[k]];
  c /= W;
  Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < seat.nodes.size(); ++k) {
    const Eigen::Vector3d d = mesh.nodes_S_m[seat.nodes[k]] - c;
    T += seat.weights[k] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  const Eigen::Vector3d Mc = M + (r0 - c).cross(F);
  // A seat on a line has no polar inertia about it: that part of the moment is not carried.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(T);
  Eigen::Vector3d theta = Eigen::Vector3d::Zero(), lost = Eigen::Vector3d::Zero();
  const double scale = eig.eigenvalues().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = eig.eigenvectors().col(i);
    if (eig.eigenvalues()[i] > 1e-9 * scale) theta += v * (v.dot(Mc) / eig.eigenvalues()[i]);
    else lost += v * v.dot(Mc);
  }
  for (std::size_t k = 0; k < seat.nodes.size(); ++k) {
    const Eigen::Vector3d d = mesh.nodes_S_m[seat.nodes[k]] - c;
    (*nodal)[seat.nodes[k]] += seat.weights[k] * (F / W + theta.cross(d));
  }
  return lost;
}

std::vector<Eigen::Vector3d> mechanism_nodal_loads(const dynamics::Robot& robot, const PartModel& model,
                                                   const MechanismLoad& load, std::vector<SeatLoad>* seat_loads) {
  const PartRef& ref = model.ref;
  const Eigen::Isometry3d X_B_body = load.poses.of(ref.body, ref.leg);
  const Eigen::Isometry3d X_BS = X_B_body * model.X_BodyS;
  const Eigen::Matrix3d R_SB = X_BS.linear().transpose();
  std::vector<Eigen::Vector3d> nodal(model.mesh.nodes_S_m.size(), Eigen::Vector3d::Zero());
  seat_loads->clear();
  auto record = [&](const Seat& s, const Eigen::Vector3d& F, const Eigen::Vector3d& M) {
    SeatLoad l;
    l.seat = s.name;
    l.force_S_N = F;
    l.moment_S_Nm = M;
    l.nodes = static_cast<int>(s.nodes.size());
    l.area_m2 = s.area_m2;
    seat_loads->push_back(l);
  };
  // The joints' reactions.
  const auto joints = joints_of(ref);
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const auto it = std::find_if(load.joints.begin(), load.joints.end(),
                                 [&](const dynamics::JointReaction& r) { return r.id == joints[k].id; });
    if (it == load.joints.end()) throw std::runtime_error(fmt::format("no reaction for {}", dynamics::joint_name(joints[k].id)));
    const double sign = joints[k].child ? 1.0 : -1.0;
    const Eigen::Vector3d F = sign * (R_SB * it->force_B_N);
    const Eigen::Vector3d M = sign * (R_SB * it->moment_B_Nm);
    const Seat& seat = model.seats[k];
    // The reaction acts at the joint point the solve used; in S that is where the seat's
    // joint point is (the body's own geometry).
    add_distributing_coupling(model.mesh, seat, seat.p_S, F, M, &nodal);
    record(seat, F, M);
  }
  // The part's own inertia and weight: the body force field, in S (linear in position).
  const Eigen::Vector3d f0_S = R_SB * load.field_B(X_BS.translation());  // at S's origin
  const Eigen::Matrix3d A_S = R_SB * load.gradient_B_per_s2 * X_BS.linear();
  auto field_S = [&](const Eigen::Vector3d& x_S) -> Eigen::Vector3d { return f0_S + A_S * x_S; };
  const auto field = body_field_nodal_loads(model.mesh, model.material.rho_kgpm3, f0_S, A_S, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < nodal.size(); ++i) nodal[i] += field[i];
  // The body's other parts (a rod's ball): their weight at their centre of mass, onto the seat
  // nearest it.
  const geometry::Body& body = body_of(robot, ref.body);
  const Eigen::Isometry3d X_SBody = model.X_BodyS.inverse();
  for (std::size_t i = 0; i < body.parts.size(); ++i) {
    if (static_cast<int>(i) == ref.part) continue;
    const geometry::MassProperties mp = geometry::part_mass_properties(body.parts[i]);
    if (mp.mass_kg <= 0) continue;
    const Eigen::Vector3d c_S = X_SBody * mp.p_BoBcm_B;
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < joints.size(); ++k) {
      if ((model.seats[k].p_S - c_S).norm() < (model.seats[nearest].p_S - c_S).norm()) nearest = k;
    }
    const Eigen::Vector3d F = mp.mass_kg * field_S(c_S);
    add_distributing_coupling(model.mesh, model.seats[nearest], c_S, F, Eigen::Vector3d::Zero(), &nodal);
    record(model.seats[nearest], F, (c_S - model.seats[nearest].p_S).cross(F));
    seat_loads->back().seat += " (" + body.parts[i].name + "'s weight)";
  }
  // The plate's payload and plate force, over the load patch.
  if (ref.body == BodyKind::kPlate) {
    const Seat& patch = model.seats.back();
    const Eigen::Vector3d p0 = X_SBody * Eigen::Vector3d::Zero();
    Eigen::Vector3d F = R_SB * load.plate_force_B_N;
    Eigen::Vector3d M = Eigen::Vector3d::Zero();
    if (load.payload.mass_kg > 0) {
      const Eigen::Vector3d c_S = X_SBody * load.payload.p_PQ_P;
      const Eigen::Vector3d W = load.payload.mass_kg * field_S(c_S);
      M += (c_S - p0).cross(W) + R_SB * load.payload_moment_B_Nm;
      F += W;
    }
    if (F.squaredNorm() > 0 || M.squaredNorm() > 0) {
      add_distributing_coupling(model.mesh, patch, p0, F, M, &nodal);
      record(patch, F, M);
    }
  }
  return nodal;
}

void set_rigid_body_field(const Eigen::Vector3d& f_base, const Eigen::Vector3d& w_base, const Eigen::Vector3d& wdot_base,
                          const Eigen::Vector3d& p_O, const Eigen::Vector3d& v_O, const Eigen::Vector3d& a_O,
                          const Eigen::Vector3d& w, const Eigen::Vector3d& alpha, MechanismLoad* load) {
  // g - a_abs for a point x = p_O + r of the body (B turns at w_base about its origin):
  //   a_abs = a_base + wdot_base x x + w_base x (w_base x x) + 2 w_base x v_rel + a_rel,
  //   v_rel = v_O + w x r,  a_rel = a_O + alpha x r + w x (w x r),  f_base = a_base - g.
  using geometry::skew;
  const Eigen::Matrix3d Wb = skew(w_base), W = skew(w);
  load->at_B_m = p_O;
  load->gravity_B_mps2 = -f_base - wdot_base.cross(p_O) - w_base.cross(w_base.cross(p_O)) - 2.0 * w_base.cross(v_O) - a_O;
  load->gradient_B_per_s2 = -(skew(wdot_base) + Wb * Wb + 2.0 * Wb * W + skew(alpha) + W * W);
}

std::vector<std::string> hold_ball_seats(const PartModel& model, std::vector<Support>* supports) {
  std::vector<std::string> held;
  for (const Seat& seat : model.seats) {
    if (seat.joint_id < 0 || dynamics::joint_type(seat.joint_id) != JointType::kBall) continue;
    for (int n : seat.nodes) supports->push_back({n, {true, true, true}});
    held.push_back(seat.name);
  }
  return held;
}

std::vector<Support> three_two_one(const geometry::TetMesh& mesh) {
  const auto& x = mesh.nodes_S_m;
  std::vector<int> corners;
  {
    std::vector<char> c(x.size(), 0);
    for (const auto& t : mesh.tets)
      for (int k = 0; k < 4; ++k) c[t[k]] = 1;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c[i]) corners.push_back(static_cast<int>(i));
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : corners) centroid += x[i];
  centroid /= static_cast<double>(corners.size());
  auto farthest = [&](auto distance) {
    int best = corners.front();
    double d = -1;
    for (int i : corners) {
      const double di = distance(x[i]);
      if (di > d) d = di, best = i;
    }
    return best;
  };
  const int a = farthest([&](const Eigen::Vector3d& p) { return (p - centroid).norm(); });
  const int b = farthest([&](const Eigen::Vector3d& p) { return (p - x[a]).norm(); });
  const Eigen::Vector3d ab = (x[b] - x[a]).normalized();
  const int c = farthest([&](const Eigen::Vector3d& p) { return ((p - x[a]) - ab * ab.dot(p - x[a])).norm(); });
  // A: all three; B: the two directions across AB; C: the one across the plane ABC.
  int along;
  ab.cwiseAbs().maxCoeff(&along);
  std::array<bool, 3> at_b = {true, true, true};
  at_b[along] = false;
  const Eigen::Vector3d normal = (x[b] - x[a]).cross(x[c] - x[a]);
  int across;
  normal.cwiseAbs().maxCoeff(&across);
  std::array<bool, 3> at_c = {false, false, false};
  at_c[across] = true;
  return {{a, {true, true, true}}, {b, at_b}, {c, at_c}};
}

}  // namespace stewie::loads::fe
