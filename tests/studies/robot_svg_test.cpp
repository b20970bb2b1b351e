// The robot drawing for the reports: one self-contained <svg>, every part once per view, the
// mark where the point is (x right and z up in the front view, y right and z up in the side
// view, one scale), parts in painter's order, the label escaped, and small enough to inline.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "dynamics/kinematics.h"
#include "geometry/shapes.h"
#include "geometry/units.h"
#include "studies/report/robot_svg.h"
#include "tests/test_support.h"

namespace stewie::studies {
namespace {

const dynamics::Robot& robot() { return testing::reference_robot(); }

dynamics::Configuration home_config() {
  const dynamics::KinematicsResult r = dynamics::Kinematics(robot()).inverse(0.0, 0.0, 0.0);
  EXPECT_TRUE(r.ok) << r.error;
  return r.config;
}

Eigen::Vector3d ball_B(int leg, const dynamics::Configuration& config) {
  return dynamics::Kinematics(robot()).ball_point_B(leg, config.plate);
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

struct Polygon {
  std::string kind, title;
  std::vector<std::pair<double, double>> points;  // px
  double mean_y() const {
    double sum = 0;
    for (const auto& p : points) sum += p.second;
    return sum / points.size();
  }
};

// One view of the drawing, parsed back from its <g class="front"> or <g class="side">.
struct View {
  std::vector<Polygon> polygons;
  double mark_cx = 0, mark_cy = 0;
  double px_per_m = 0;  // from the scale bar
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x, max_x = -min_x, max_y = -min_x;
};

View parse_view(const std::string& svg, const std::string& name) {
  const std::size_t begin = svg.find("<g class=\"" + name + "\">");
  EXPECT_NE(begin, std::string::npos) << name;
  const std::size_t other = svg.find("<g class=\"" + std::string(name == "front" ? "side" : "front") + "\">");
  const std::size_t end = other > begin ? other : svg.size();
  const std::string g = svg.substr(begin, end - begin);
  View v;
  const std::regex polygon(R"re(<polygon class="(\w+)" points="([^"]*)"[^>]*><title>([^<]*)</title></polygon>)re");
  const std::regex point(R"re((-?[\d.]+),(-?[\d.]+))re");
  for (std::sregex_iterator it(g.begin(), g.end(), polygon), stop; it != stop; ++it) {
    Polygon p{(*it)[1], (*it)[3], {}};
    const std::string pts = (*it)[2];
    for (std::sregex_iterator jt(pts.begin(), pts.end(), point); jt != stop; ++jt) {
      const double x = std::stod((*jt)[1]), y = std::stod((*jt)[2]);
      p.points.emplace_back(x, y);
      v.min_x = std::min(v.min_x, x), v.max_x = std::max(v.max_x, x);
      v.min_y = std::min(v.min_y, y), v.max_y = std::max(v.max_y, y);
    }
    v.polygons.push_back(p);
  }
  std::smatch m;
  EXPECT_TRUE(std::regex_search(g, m, std::regex(R"re(<circle class="mark" cx="(-?[\d.]+)" cy="(-?[\d.]+)")re"))) << name;
  if (!m.empty()) v.mark_cx = std::stod(m[1]), v.mark_cy = std::stod(m[2]);
  EXPECT_TRUE(std::regex_search(
      g, m, std::regex(R"re(<line class="scale" x1="(-?[\d.]+)" x2="(-?[\d.]+)"[^>]*/><path[^>]*/><text[^>]*>([\d.]+) mm</text>)re")))
      << name;
  if (!m.empty()) v.px_per_m = (std::stod(m[2]) - std::stod(m[1])) / units::mm_to_m(std::stod(m[3]));
  return v;
}

// What the drawing should show, computed here from the same placed parts: the bounding box of
// every vertex in B, and each part's mean vertex (its depth for the painter's order).
struct Scene {
  Eigen::Vector3d lo_B_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi_B_m = -lo_B_m;
  std::map<std::string, Eigen::Vector3d> mean_B_m;
  std::vector<std::string> names;
};

Scene scene_of(const dynamics::Configuration& config) {
  Scene sc;
  for (const auto& pp : dynamics::place_parts(robot(), dynamics::Kinematics(robot()).body_poses(config))) {
    const geometry::TriangleMesh mesh = geometry::tessellate(pp.part->shape);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& v : mesh.vertices) {
      const Eigen::Vector3d p = pp.X_BS * v;
      sum += p;
      sc.lo_B_m = sc.lo_B_m.cwiseMin(p), sc.hi_B_m = sc.hi_B_m.cwiseMax(p);
    }
    sc.mean_B_m[pp.name] = sum / mesh.vertices.size();
    sc.names.push_back(pp.name);
  }
  return sc;
}

TEST(RobotSvg, IsOneSelfContainedSvgElement) {
  const std::string svg = robot_svg(robot(), home_config(), {ball_B(0, home_config()), "leg1.ball"}, 480);
  ASSERT_GE(svg.size(), 100u);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"480\" ", 0), 0u) << svg.substr(0, 120);
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  EXPECT_EQ(count(svg, "<svg"), 1u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
  EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
  EXPECT_EQ(count(svg, "<polygon"), count(svg, "</polygon>"));
  EXPECT_EQ(count(svg, "<title>"), count(svg, "</title>"));
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
  EXPECT_EQ(count(svg, "<"), count(svg, ">"));
  EXPECT_EQ(count(svg, "<circle class=\"mark\""), 2u);
  EXPECT_EQ(count(svg, "<line class=\"scale\""), 2u);
  EXPECT_NE(svg.find(">front (x-z)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">side (y-z)</text>"), std::string::npos);
  for (const char* banned : {"<script", "href", "url(", "<image", "<style", "<foreignObject", "nan", "inf"})
    EXPECT_EQ(svg.find(banned), std::string::npos) << banned;
}

TEST(RobotSvg, DrawsEveryPlacedPartOnceInEachView) {
  const dynamics::Configuration config = home_config();
  const std::string svg = robot_svg(robot(), config, {ball_B(0, config), "leg1.ball"});
  const Scene scene = scene_of(config);
  ASSERT_GE(scene.names.size(), 7u);  // at least a part per body
  EXPECT_EQ(count(svg, "<polygon"), 2 * scene.names.size());
  for (const char* name : {"front", "side"}) {
    const View v = parse_view(svg, name);
    ASSERT_EQ(v.polygons.size(), scene.names.size()) << name;
    std::vector<std::string> titles, expected = scene.names;
    std::map<std::string, int> kinds;
    for (const Polygon& p : v.polygons) {
      titles.push_back(p.title);
      ++kinds[p.kind];
      EXPECT_GE(p.points.size(), 3u) << name << " " << p.title;
    }
    std::sort(titles.begin(), titles.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(titles, expected) << name;
    for (const char* kind : {"base", "plate", "crank", "rod"}) EXPECT_GE(kinds[kind], 1) << name << " " << kind;
    EXPECT_EQ(kinds["crank"] % 3, 0) << "the crank parts once per leg";
    EXPECT_EQ(kinds["rod"] % 3, 0) << "the rod parts once per leg";
  }
}

// The ring maps back to the point through the drawing's own scale (read off its scale bar) and
// its own extent (the outermost polygon points are the robot's extreme vertices): x and z in the
// front view, y and z in the side view, within half a pixel. A mirrored or flipped axis, a
// different scale per view or a wrong offset all fail here.
TEST(RobotSvg, TheMarkMapsBackToThePointInBothViews) {
  const dynamics::Configuration config = dynamics::Kinematics(robot()).inverse(0.08, -0.05, 0.004).config;
  const Scene scene = scene_of(config);
  for (int leg = 0; leg < 3; ++leg) {
    const Eigen::Vector3d p = ball_B(leg, config);
    const std::string svg = robot_svg(robot(), config, {p, "ball"});
    const View front = parse_view(svg, "front"), side = parse_view(svg, "side");
    ASSERT_GT(front.px_per_m, 0.0);
    EXPECT_NEAR(side.px_per_m, front.px_per_m, 1e-6 * front.px_per_m) << "one scale for both views";
    const double s = front.px_per_m;
    EXPECT_NEAR(front.mark_cx - front.min_x, s * (p.x() - scene.lo_B_m.x()), 0.5) << "leg " << leg;
    EXPECT_NEAR(front.max_x - front.mark_cx, s * (scene.hi_B_m.x() - p.x()), 0.5) << "leg " << leg;
    EXPECT_NEAR(front.mark_cy - front.min_y, s * (scene.hi_B_m.z() - p.z()), 0.5) << "leg " << leg;
    EXPECT_NEAR(front.max_y - front.mark_cy, s * (p.z() - scene.lo_B_m.z()), 0.5) << "leg " << leg;
    EXPECT_NEAR(side.mark_cx - side.min_x, s * (p.y() - scene.lo_B_m.y()), 0.5) << "leg " << leg;
    EXPECT_NEAR(side.max_x - side.mark_cx, s * (scene.hi_B_m.y() - p.y()), 0.5) << "leg " << leg;
    EXPECT_NEAR(side.mark_cy, front.mark_cy, 0.01) << "z is drawn at the same height in both views";
    // The whole robot fits its half of the picture.
    EXPECT_GT(front.min_x, 0.0);
    EXPECT_LT(front.max_x, 260.0);
    EXPECT_GT(side.min_x, 260.0);
    EXPECT_LT(side.max_x, 520.0);
  }
}

// Legs at 90, 210 and 330 deg: leg3's ball is at +x, leg2's at -x, leg1's at +y. Seen from the
// front (looking along +y) +x is on the right; seen from the side (looking along -x) +y is.
TEST(RobotSvg, PlusXIsRightInTheFrontViewAndPlusYIsRightInTheSideView) {
  const dynamics::Configuration config = home_config();
  const Eigen::Vector3d b1 = ball_B(0, config), b2 = ball_B(1, config), b3 = ball_B(2, config);
  ASSERT_GT(b3.x(), 0.02);
  ASSERT_LT(b2.x(), -0.02);
  ASSERT_GT(b1.y(), 0.02);
  ASSERT_LT(b2.y(), 0.0);
  const View f3 = parse_view(robot_svg(robot(), config, {b3, "leg3"}), "front");
  const View f2 = parse_view(robot_svg(robot(), config, {b2, "leg2"}), "front");
  const View s1 = parse_view(robot_svg(robot(), config, {b1, "leg1"}), "side");
  const View s2 = parse_view(robot_svg(robot(), config, {b2, "leg2"}), "side");
  const double front_centre = 0.5 * (f3.min_x + f3.max_x), side_centre = 0.5 * (s1.min_x + s1.max_x);
  EXPECT_GT(f3.mark_cx, front_centre + 0.02 * f3.px_per_m);
  EXPECT_LT(f2.mark_cx, front_centre - 0.02 * f2.px_per_m);
  EXPECT_GT(s1.mark_cx, side_centre + 0.02 * s1.px_per_m);
  EXPECT_LT(s2.mark_cx, side_centre);
}

// "Up" is up: the plate is drawn above (smaller SVG y) the base in both views, and a mark on the
// plate above one on the base.
TEST(RobotSvg, ThePlateIsDrawnAboveTheBase) {
  const dynamics::Configuration config = home_config();
  const Eigen::Vector3d p_plate = config.plate.p_BP_B, p_base = Eigen::Vector3d::Zero();
  ASSERT_GT(p_plate.z(), 0.03);
  const std::string svg = robot_svg(robot(), config, {p_plate, "plate"});
  for (const char* name : {"front", "side"}) {
    const View v = parse_view(svg, name);
    double plate_y = 0, base_y = 0;
    int plates = 0, bases = 0;
    for (const Polygon& p : v.polygons) {
      if (p.kind == "plate") plate_y += p.mean_y(), ++plates;
      if (p.kind == "base") base_y += p.mean_y(), ++bases;
    }
    ASSERT_GT(plates, 0);
    ASSERT_GT(bases, 0);
    EXPECT_LT(plate_y / plates + 0.02 * v.px_per_m, base_y / bases) << name;
    EXPECT_LT(v.mark_cy, base_y / bases) << name;
    const View low = parse_view(robot_svg(robot(), config, {p_base, "base"}), name);
    EXPECT_NEAR(low.mark_cy - v.mark_cy, v.px_per_m * p_plate.z(), 0.5) << name;
  }
}

// Painter's order: in the front view (looking along +y) the parts come farthest first, by
// falling mean y; in the side view (looking along -x) by rising mean x.
TEST(RobotSvg, DrawsFartherPartsFirst) {
  const dynamics::Configuration config = dynamics::Kinematics(robot()).inverse(-0.06, 0.07, 0.0).config;
  const Scene scene = scene_of(config);
  const std::string svg = robot_svg(robot(), config, {Eigen::Vector3d::Zero(), "origin"});
  const View front = parse_view(svg, "front"), side = parse_view(svg, "side");
  ASSERT_EQ(front.polygons.size(), scene.names.size());
  ASSERT_EQ(side.polygons.size(), scene.names.size());
  for (std::size_t i = 1; i < front.polygons.size(); ++i) {
    EXPECT_GE(scene.mean_B_m.at(front.polygons[i - 1].title).y(), scene.mean_B_m.at(front.polygons[i].title).y())
        << front.polygons[i - 1].title << " then " << front.polygons[i].title;
    EXPECT_LE(scene.mean_B_m.at(side.polygons[i - 1].title).x(), scene.mean_B_m.at(side.polygons[i].title).x())
        << side.polygons[i - 1].title << " then " << side.polygons[i].title;
  }
}

TEST(RobotSvg, EscapesTheLabel) {
  const dynamics::Configuration config = home_config();
  const std::string svg = robot_svg(robot(), config, {ball_B(1, config), "leg2.ball <41.3 N> & \"max\""});
  EXPECT_EQ(count(svg, ">leg2.ball &lt;41.3 N&gt; &amp; &quot;max&quot;</text>"), 2u);
  EXPECT_EQ(svg.find("<41.3"), std::string::npos);
  EXPECT_EQ(svg.find("& \""), std::string::npos);
  EXPECT_EQ(count(svg, "<"), count(svg, ">"));
}

// Inline in every report: the reference robot (CAD meshes of thousands of triangles) stays under
// 60 kB at home and tilted, because each part is one outline per view, not its triangles.
TEST(RobotSvg, StaysSmallForTheReferenceRobot) {
  const dynamics::Kinematics kin(robot());
  for (const auto& [roll, pitch] : {std::pair{0.0, 0.0}, std::pair{0.12, -0.1}}) {
    const dynamics::KinematicsResult r = kin.inverse(roll, pitch, 0.0);
    ASSERT_TRUE(r.ok) << r.error;
    const std::string svg = robot_svg(robot(), r.config, {ball_B(0, r.config), "leg1.ball 41.3 N"});
    EXPECT_LT(svg.size(), 60000u) << "roll " << roll << " pitch " << pitch;
    EXPECT_GT(svg.size(), 2000u);
  }
}

}  // namespace
}  // namespace stewie::studies
