#include "studies/report/robot_svg.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <vector>

#include "geometry/shapes.h"
#include "geometry/units.h"
#include "studies/report/svg_plot.h"

namespace stewie::studies {
namespace {

struct Point2 {
  double x, y;
  bool operator<(const Point2& o) const { return x < o.x || (x == o.x && y < o.y); }
  bool operator==(const Point2& o) const { return x == o.x && y == o.y; }
};

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Convex hull by Andrew's monotone chain, without collinear points. Fewer than three distinct
// points come back as they are.
std::vector<Point2> convex_hull(std::vector<Point2> pts) {
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Point2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Point2& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

double distance_to_line(const Point2& p, const Point2& a, const Point2& b) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  if (len == 0.0) return std::hypot(p.x - a.x, p.y - a.y);
  return std::abs(cross(a, b, p)) / len;
}

// Drops hull vertices that lie within tol_px of the chord that replaces them (a tessellated
// circle has many), but keeps every vertex on the hull's extreme left, right, top or bottom so
// the drawn extent is exact.
std::vector<Point2> simplify(const std::vector<Point2>& hull, double tol_px) {
  const std::size_t n = hull.size();
  if (n <= 4) return hull;
  double x0 = hull[0].x, x1 = x0, y0 = hull[0].y, y1 = y0;
  for (const Point2& p : hull) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  auto extreme = [&](const Point2& p) { return p.x == x0 || p.x == x1 || p.y == y0 || p.y == y1; };
  std::vector<Point2> out{hull[0]};
  std::size_t kept = 0;
  for (std::size_t j = 1; j < n; ++j) {
    const std::size_t next = (j + 1) % n;
    bool drop = !extreme(hull[j]);
    for (std::size_t i = kept + 1; drop && i <= j; ++i) drop = distance_to_line(hull[i], hull[kept], hull[next]) <= tol_px;
    if (!drop) out.push_back(hull[j]), kept = j;
  }
  return out;
}

// One part, placed and projected: its vertices in B and their mean (for the painter's order).
struct PartCloud {
  dynamics::BodyKind body;
  std::string name;
  std::vector<Eigen::Vector3d> p_B_m;
  Eigen::Vector3d mean_B_m = Eigen::Vector3d::Zero();
};

struct Style {
  const char* fill;
  const char* stroke;
};
Style style_of(dynamics::BodyKind body) {
  switch (body) {
    case dynamics::BodyKind::kBase: return {"#b9bcc4", "#6d717c"};
    case dynamics::BodyKind::kPlate: return {"#f2a65a", "#b0601a"};
    case dynamics::BodyKind::kCrank: return {"#e8893a", "#a4531a"};
    case dynamics::BodyKind::kRod: return {"#f6c27a", "#b37226"};
  }
  return {"#cccccc", "#777777"};
}

const char* class_of(dynamics::BodyKind body) {
  switch (body) {
    case dynamics::BodyKind::kBase: return "base";
    case dynamics::BodyKind::kPlate: return "plate";
    case dynamics::BodyKind::kCrank: return "crank";
    case dynamics::BodyKind::kRod: return "rod";
  }
  return "part";
}

// A round scale-bar length in m: 1, 2 or 5 times a power of ten, at most `target_m`.
double bar_length_m(double target_m) {
  const double mag = std::pow(10.0, std::floor(std::log10(target_m)));
  const double r = target_m / mag;
  return (r >= 5.0 ? 5.0 : r >= 2.0 ? 2.0 : 1.0) * mag;
}

}  // namespace

std::string robot_svg(const dynamics::Robot& robot, const dynamics::Configuration& config, const RobotSvgMark& mark,
                      int width_px) {
  const dynamics::Kinematics kin(robot);
  const auto placed = dynamics::place_parts(robot, kin.body_poses(config));

  // Every part's vertices in B, and the bounding box of the whole robot and the mark.
  std::vector<PartCloud> clouds;
  clouds.reserve(placed.size());
  Eigen::Vector3d lo_B_m = mark.p_B_m, hi_B_m = mark.p_B_m;
  for (const auto& pp : placed) {
    const geometry::TriangleMesh mesh = geometry::tessellate(pp.part->shape);
    PartCloud c{pp.body, pp.name, {}, Eigen::Vector3d::Zero()};
    c.p_B_m.reserve(mesh.vertices.size());
    for (const Eigen::Vector3d& v_S : mesh.vertices) {
      const Eigen::Vector3d p = pp.X_BS * v_S;
      c.p_B_m.push_back(p);
      c.mean_B_m += p;
      lo_B_m = lo_B_m.cwiseMin(p), hi_B_m = hi_B_m.cwiseMax(p);
    }
    if (!c.p_B_m.empty()) c.mean_B_m /= static_cast<double>(c.p_B_m.size());
    clouds.push_back(std::move(c));
  }

  // One scale for both views: the wider of the x and y extents fills a half, the height follows,
  // capped at 0.6 of the width so a tall robot does not make a tall picture.
  const double half_px = width_px / 2.0, margin_px = 14.0, top_px = 26.0, bottom_px = 34.0;
  const Eigen::Vector3d span_m = (hi_B_m - lo_B_m).cwiseMax(1e-6);
  const double px_per_m = std::min((half_px - 2.0 * margin_px) / std::max(span_m.x(), span_m.y()),
                                   std::max(40.0, 0.6 * width_px - top_px - bottom_px) / span_m.z());
  const double height_px = std::ceil(top_px + span_m.z() * px_per_m + bottom_px);
  const Eigen::Vector3d centre_B_m = 0.5 * (lo_B_m + hi_B_m);

  // View 0, front: looking along +y, x to the right. View 1, side: looking along -x, y to the
  // right. z is up in both.
  auto horizontal_px = [&](int view, const Eigen::Vector3d& p_B) {
    return view == 0 ? 0.5 * half_px + (p_B.x() - centre_B_m.x()) * px_per_m
                     : 1.5 * half_px + (p_B.y() - centre_B_m.y()) * px_per_m;
  };
  auto vertical_px = [&](const Eigen::Vector3d& p_B) { return top_px + (hi_B_m.z() - p_B.z()) * px_per_m; };
  // Distance from the viewer along the view direction: larger is farther, drawn first.
  auto depth_m = [](int view, const Eigen::Vector3d& p_B) { return view == 0 ? p_B.y() : -p_B.x(); };

  std::string s = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" font-family="sans-serif" font-size="11">)",
      width_px, height_px);
  s += fmt::format(R"(<line x1="{0}" x2="{0}" y1="4" y2="{1}" stroke="#ddd"/>)", half_px, height_px - 4);
  const std::array<const char*, 2> view_class = {"front", "side"};
  const std::array<const char*, 2> caption = {"front (x-z)", "side (y-z)"};
  const std::string label = escape_html(mark.label);
  for (int view = 0; view < 2; ++view) {
    const double left_px = view * half_px;
    s += fmt::format(R"(<g class="{}">)", view_class[view]);
    s += fmt::format(R"(<text x="{:.1f}" y="15" text-anchor="middle" fill="#444">{}</text>)", left_px + 0.5 * half_px,
                     caption[view]);
    std::vector<std::size_t> order(clouds.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return depth_m(view, clouds[a].mean_B_m) > depth_m(view, clouds[b].mean_B_m);
    });
    s += R"(<g fill-opacity="0.55" stroke-width="0.6" stroke-linejoin="round">)";
    std::vector<Point2> pts;
    for (std::size_t i : order) {
      const PartCloud& c = clouds[i];
      pts.clear();
      pts.reserve(c.p_B_m.size());
      // Rounded to the 0.1 px the points are written with, so near-duplicates merge first.
      for (const Eigen::Vector3d& p : c.p_B_m)
        pts.push_back({std::round(horizontal_px(view, p) * 10.0) / 10.0, std::round(vertical_px(p) * 10.0) / 10.0});
      const std::vector<Point2> outline = simplify(convex_hull(pts), 0.3);
      std::string points;
      for (const Point2& p : outline) points += fmt::format("{}{:.1f},{:.1f}", points.empty() ? "" : " ", p.x, p.y);
      const Style st = style_of(c.body);
      s += fmt::format(R"(<polygon class="{}" points="{}" fill="{}" stroke="{}"><title>{}</title></polygon>)",
                       class_of(c.body), points, st.fill, st.stroke, escape_html(c.name));
    }
    s += "</g>";

    // Scale bar, bottom left of the view.
    const double bar_m = bar_length_m(0.25 * std::max(span_m.x(), span_m.y()));
    const double bar_x0 = left_px + margin_px, bar_x1 = bar_x0 + bar_m * px_per_m, bar_y = height_px - 10.0;
    s += fmt::format(R"(<line class="scale" x1="{0:.3f}" x2="{1:.3f}" y1="{2:.1f}" y2="{2:.1f}" stroke="#333" stroke-width="1.5"/>)",
                     bar_x0, bar_x1, bar_y);
    s += fmt::format(R"(<path d="M{0:.1f},{2:.1f}v-4M{1:.1f},{2:.1f}v-4" stroke="#333"/>)", bar_x0, bar_x1, bar_y);
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" fill="#333">{:g} mm</text>)", bar_x1 + 5.0, bar_y + 3.0, units::m_to_mm(bar_m));

    // The mark: a red ring, its label beside it on the side with more room in this half.
    const double mx = horizontal_px(view, mark.p_B_m), my = vertical_px(mark.p_B_m);
    s += fmt::format(R"(<circle class="mark" cx="{:.2f}" cy="{:.2f}" r="6" fill="none" stroke="#d0021b" stroke-width="1.6"/>)",
                     mx, my);
    const bool right_side = mx < left_px + 0.5 * half_px;
    s += fmt::format(R"(<text class="mark-label" x="{:.1f}" y="{:.1f}" text-anchor="{}" fill="#d0021b" stroke="#fff" stroke-width="3" paint-order="stroke">{}</text>)",
                     right_side ? mx + 9.0 : mx - 9.0, my - 7.0, right_side ? "start" : "end", label);
    s += "</g>";
  }
  return s + "</svg>";
}

}  // namespace stewie::studies
