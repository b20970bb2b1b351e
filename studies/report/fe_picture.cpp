#include "studies/report/fe_picture.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace stewie::studies {

Eigen::Vector3d field_rgb(double value, double lo, double hi) {
  const double t = hi > lo ? std::clamp((value - lo) / (hi - lo), 0.0, 1.0) : 0.0;
  // blue (0) - cyan - green - yellow - red (1)
  static const Eigen::Vector3d stops[5] = {{0.19, 0.31, 0.78}, {0.16, 0.71, 0.85}, {0.30, 0.76, 0.35}, {0.98, 0.83, 0.20},
                                           {0.85, 0.19, 0.15}};
  const double x = t * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  return stops[i] + (x - i) * (stops[i + 1] - stops[i]);
}

std::string svg_surface_field(const loads::fe::Surface& surface, const std::vector<double>& value, double scale,
                              const std::string& unit, const std::vector<Eigen::Vector3d>* moved) {
  const auto& p = moved ? *moved : surface.vertices_S_m;
  const double lo = value.empty() ? 0.0 : *std::min_element(value.begin(), value.end());
  const double hi = value.empty() ? 1.0 : *std::max_element(value.begin(), value.end());
  const double w = 200, h = 200, bar = 46;
  std::string s = fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="10">)",
                              2 * w + 10 + bar, h + 14);
  // Views: (horizontal axis, vertical axis, depth axis, depth sign): top looks down -z, side along +y.
  struct View {
    int u, v, d;
    double sign;  // the viewer is on this side of the depth axis
    const char* name;
  };
  const View views[2] = {{0, 1, 2, 1.0, "top (x-y)"}, {0, 2, 1, -1.0, "side (x-z)"}};
  // Triangles facing away from the viewer are hidden behind the ones facing it (the surface is
  // closed and wound outward): only the facing half is drawn.
  for (int k = 0; k < 2; ++k) {
    const View& vw = views[k];
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    for (const auto& x : p) umin = std::min(umin, x[vw.u]), umax = std::max(umax, x[vw.u]), vmin = std::min(vmin, x[vw.v]),
                            vmax = std::max(vmax, x[vw.v]);
    const double span = std::max(umax - umin, vmax - vmin) * 1.08 + 1e-12;
    const double sc = w / span, x0 = k * (w + 10);
    auto X = [&](const Eigen::Vector3d& q) { return x0 + w / 2 + (q[vw.u] - 0.5 * (umin + umax)) * sc; };
    auto Y = [&](const Eigen::Vector3d& q) { return h / 2 - (q[vw.v] - 0.5 * (vmin + vmax)) * sc; };
    s += fmt::format(R"(<rect x="{}" y="0" width="{}" height="{}" fill="#fafafa" stroke="#ddd"/>)", x0, w, h);
    // Painter's order: farthest first.
    std::vector<std::size_t> order;
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const auto& tri = surface.triangles[t];
      const Eigen::Vector3d n = (p[tri[1]] - p[tri[0]]).cross(p[tri[2]] - p[tri[0]]);
      if (vw.sign * n[vw.d] > 0) order.push_back(t);
    }
    auto depth = [&](std::size_t t) {
      const auto& tri = surface.triangles[t];
      return vw.sign * (p[tri[0]][vw.d] + p[tri[1]][vw.d] + p[tri[2]][vw.d]);
    };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth(a) < depth(b); });
    for (std::size_t t : order) {
      const auto& tri = surface.triangles[t];
      const double mean = value.empty() ? 0.0 : (value[tri[0]] + value[tri[1]] + value[tri[2]]) / 3.0;
      const Eigen::Vector3d c = field_rgb(mean, lo, hi) * 255.0;
      const std::string fill = fmt::format("#{:02x}{:02x}{:02x}", int(c.x()), int(c.y()), int(c.z()));
      s += fmt::format(R"(<polygon points="{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}" fill="{}" stroke="{}" stroke-width="0.2"/>)",
                       X(p[tri[0]]), Y(p[tri[0]]), X(p[tri[1]]), Y(p[tri[1]]), X(p[tri[2]]), Y(p[tri[2]]), fill, fill);
    }
    s += fmt::format(R"(<text x="{}" y="{}">{}</text>)", x0 + 4, h + 11, vw.name);
  }
  // The colour bar.
  const double bx = 2 * w + 16;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d c = field_rgb(1.0 - i / 19.0, 0.0, 1.0) * 255.0;
    s += fmt::format(R"(<rect x="{}" y="{:.1f}" width="10" height="{:.1f}" fill="#{:02x}{:02x}{:02x}"/>)", bx,
                     10 + i * (h - 20) / 20.0, (h - 20) / 20.0 + 0.5, int(c.x()), int(c.y()), int(c.z()));
  }
  s += fmt::format(R"(<text x="{}" y="10">{:.3g}</text><text x="{}" y="{}">{:.3g}</text><text x="{}" y="{}">{}</text>)", bx + 12,
                   hi * scale, bx + 12, h - 8, lo * scale, bx - 2, h + 11, unit);
  return s + "</svg>";
}

}  // namespace stewie::studies
