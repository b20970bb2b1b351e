#include "studies/robot_file.h"

#include <filesystem>
#include <fmt/format.h>

#include "geometry/materials.h"
#include "geometry/units.h"
#include "studies/config.h"

#ifndef STEWIE_SOURCE_DIR
#error "STEWIE_SOURCE_DIR must be defined by the build"
#endif

namespace stewie::studies {
namespace {
using Eigen::Vector3d;
using units::deg_to_rad;
using units::mm_to_m;

int read_axis(const ConfigNode& n) {
  const std::string a = n.choice("axis", {"x", "y", "z"}, "z");
  return a == "x" ? 0 : a == "y" ? 1 : 2;
}

geometry::Shape read_shape(const ConfigNode& part) {
  const ConfigNode s = part.map("shape");
  const std::vector<std::string> kinds = {"box", "cylinder", "tube", "sphere"};
  int found = 0;
  for (const auto& k : kinds) found += s.has(k) ? 1 : 0;
  if (found != 1) s.fail("", "exactly one of: box, cylinder, tube, sphere");
  geometry::Shape shape;
  if (s.has("box")) {
    const ConfigNode b = s.map("box");
    const Vector3d size = b.vec3("size_mm");
    if (size.minCoeff() <= 0.0) b.fail("size_mm", "three positive lengths");
    shape = geometry::Box{size * 1e-3};
    b.finish();
  } else if (s.has("cylinder")) {
    const ConfigNode c = s.map("cylinder");
    shape = geometry::Cylinder{mm_to_m(c.number_in("radius_mm", 1e-6, 1e4)),
                               mm_to_m(c.number_in("length_mm", 1e-6, 1e4)), read_axis(c)};
    c.finish();
  } else if (s.has("tube")) {
    const ConfigNode t = s.map("tube");
    const double ro = t.number_in("outer_radius_mm", 1e-6, 1e4);
    const double ri = t.number_in("inner_radius_mm", 0.0, 1e4);
    if (ri >= ro) t.fail("inner_radius_mm", fmt::format("a radius below outer_radius_mm ({})", ro));
    shape = geometry::Tube{mm_to_m(ro), mm_to_m(ri), mm_to_m(t.number_in("length_mm", 1e-6, 1e4)),
                           read_axis(t)};
    t.finish();
  } else {
    const ConfigNode sp = s.map("sphere");
    shape = geometry::Sphere{mm_to_m(sp.number_in("radius_mm", 1e-6, 1e4))};
    sp.finish();
  }
  s.finish();
  return shape;
}

geometry::Body read_body(const ConfigNode& bodies, const std::string& name) {
  const ConfigNode b = bodies.map(name);
  geometry::Body body;
  body.name = name;
  for (const ConfigNode& p : b.list("parts")) {
    geometry::Part part;
    part.name = p.string("name");
    part.shape = read_shape(p);
    const Vector3d pos = p.vec3("position_mm", Vector3d::Zero());
    const Vector3d rpy = p.vec3("rotation_deg", Vector3d::Zero());
    part.X_BS = Eigen::Isometry3d::Identity();
    part.X_BS.translate(pos * 1e-3);
    part.X_BS.rotate(Eigen::AngleAxisd(deg_to_rad(rpy.z()), Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(deg_to_rad(rpy.y()), Vector3d::UnitY()) *
                     Eigen::AngleAxisd(deg_to_rad(rpy.x()), Vector3d::UnitX()));
    part.material = p.string("material");
    const auto material = geometry::find_material(part.material);
    if (!material) {
      p.fail("material", fmt::format("a material from the table ({})", geometry::material_names()));
    }
    part.density_kgpm3 = material->density_kgpm3;
    if (p.has("mass_g")) part.declared_mass_kg = units::g_to_kg(p.number_in("mass_g", 1e-6, 1e6));
    else p.number("mass_g", 0.0);  // mark as known for the unknown-key check
    p.finish();
    body.parts.push_back(std::move(part));
  }
  b.finish();
  return body;
}
}  // namespace

std::string reference_robot_path() { return std::string(STEWIE_SOURCE_DIR) + "/studies/robots/stewie.yaml"; }

std::string resolve_robot(const std::string& name_or_path, const std::string& relative_to_dir) {
  if (name_or_path == "stewie") return reference_robot_path();
  const std::filesystem::path p(name_or_path);
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(relative_to_dir) / p).lexically_normal().string();
}

dynamics::Robot load_robot(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  dynamics::Robot robot;
  robot.source_file = path;
  robot.name = root.string("name");
  robot.capacity_N = units::kgf_to_N(root.number_in("capacity_kgf", 1e-6, 1e6));
  robot.ground_to_base_m = mm_to_m(root.number_in("ground_to_servo_axis_mm", -1e4, 1e4, 0.0));

  const ConfigNode layout = root.map("layout");
  const std::vector<double> azimuth_deg = layout.numbers("leg_azimuth_deg", dynamics::kNumLegs);
  const double servo_radius = mm_to_m(layout.number_in("servo_axis_radius_mm", 0.0, 1e4));
  const double ball_radius = mm_to_m(layout.number_in("ball_radius_mm", 0.0, 1e4));
  const double ball_below = mm_to_m(layout.number_in("ball_below_plate_mm", -1e4, 1e4));
  robot.crank_length_m = mm_to_m(layout.number_in("crank_length_mm", 1e-3, 1e4));
  robot.rod_length_m = mm_to_m(layout.number_in("rod_length_mm", 1e-3, 1e4));
  layout.finish();
  for (int i = 0; i < dynamics::kNumLegs; ++i) {
    // Leg i lies in the vertical plane at azimuth psi_i. The crank points outward at angle 0,
    // and the servo axis is -tangent so that a positive angle lifts the crank tip.
    const double psi = deg_to_rad(azimuth_deg[i]);
    const Vector3d radial(std::cos(psi), std::sin(psi), 0.0);
    const Vector3d tangent(-std::sin(psi), std::cos(psi), 0.0);
    dynamics::Leg& leg = robot.legs[i];
    leg.name = fmt::format("leg{}", i + 1);
    leg.p_BS_B = servo_radius * radial;
    leg.axis_B = -tangent;
    leg.crank_zero_B = radial;
    leg.p_PBall_P = ball_radius * radial - Vector3d(0, 0, ball_below);
  }

  const ConfigNode servo = root.map("servo");
  robot.servo.model = servo.string("model");
  robot.servo.stall_torque_Nm = units::kgcm_to_Nm(servo.number_in("stall_torque_kgcm", 1e-6, 1e4));
  const double s_per_60 = servo.number_in("speed_s_per_60deg", 1e-4, 100.0);
  robot.servo.no_load_speed_radps = deg_to_rad(60.0) / s_per_60;
  const std::vector<double> travel = servo.numbers("travel_deg", 2);
  if (!(travel[0] < travel[1]) || travel[0] < -180.0 || travel[1] > 180.0) {
    servo.fail("travel_deg", "[min, max] with -180 <= min < max <= 180");
  }
  robot.servo.min_angle_rad = deg_to_rad(travel[0]);
  robot.servo.max_angle_rad = deg_to_rad(travel[1]);
  const ConfigNode pwm = servo.map("pwm_us");
  robot.servo.pwm_min_us = pwm.number_in("min", 100.0, 5000.0);
  robot.servo.pwm_neutral_us = pwm.number_in("neutral", 100.0, 5000.0);
  robot.servo.pwm_max_us = pwm.number_in("max", 100.0, 5000.0);
  if (!(robot.servo.pwm_min_us < robot.servo.pwm_neutral_us &&
        robot.servo.pwm_neutral_us < robot.servo.pwm_max_us)) {
    servo.fail("pwm_us", "min < neutral < max");
  }
  pwm.finish();
  robot.servo.mass_kg = units::g_to_kg(servo.number_in("mass_g", 0.0, 1e6, 0.0));
  servo.finish();

  const ConfigNode bodies = root.map("bodies");
  robot.base = read_body(bodies, "base");
  robot.crank = read_body(bodies, "crank");
  robot.rod = read_body(bodies, "rod");
  robot.plate = read_body(bodies, "plate");
  bodies.finish();
  root.finish();
  return robot;
}

}  // namespace stewie::studies
