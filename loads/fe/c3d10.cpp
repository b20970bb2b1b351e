#include "loads/fe/c3d10.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace stewie::loads::fe {
namespace {

constexpr int kEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};

struct QuadraturePoint {
  std::array<double, 4> L;
  double w;  // weight, the reference tetrahedron's volume (1/6) included
};

// The four-point rule, degree 2: a = (5 + 3 sqrt 5) / 20, b = (5 - sqrt 5) / 20.
std::vector<QuadraturePoint> four_point_rule() {
  const double a = (5.0 + 3.0 * std::sqrt(5.0)) / 20.0, b = (5.0 - std::sqrt(5.0)) / 20.0;
  std::vector<QuadraturePoint> r;
  for (int k = 0; k < 4; ++k) {
    std::array<double, 4> L = {b, b, b, b};
    L[k] = a;
    r.push_back({L, 1.0 / 24.0});
  }
  return r;
}

// Gauss-Legendre on [0, 1] with 4 points (exact to degree 7), then the collapsed map of the
// cube onto the tetrahedron: xi1 = s, xi2 = t (1 - s), xi3 = u (1 - s)(1 - t), Jacobian
// (1 - s)^2 (1 - t). A degree-4 integrand becomes degree 6 in s: exact.
std::vector<QuadraturePoint> collapsed_rule() {
  const double r1 = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double r2 = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double w1 = (18.0 + std::sqrt(30.0)) / 36.0, w2 = (18.0 - std::sqrt(30.0)) / 36.0;
  const double x[4] = {0.5 * (1 - r2), 0.5 * (1 - r1), 0.5 * (1 + r1), 0.5 * (1 + r2)};
  const double w[4] = {0.5 * w2, 0.5 * w1, 0.5 * w1, 0.5 * w2};
  std::vector<QuadraturePoint> r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const double s = x[i], t = x[j], u = x[k];
        const double xi1 = s, xi2 = t * (1 - s), xi3 = u * (1 - s) * (1 - t);
        r.push_back({{1 - xi1 - xi2 - xi3, xi1, xi2, xi3}, w[i] * w[j] * w[k] * (1 - s) * (1 - s) * (1 - t)});
      }
  return r;
}

}  // namespace

C3D10Shape c3d10_shape(const std::array<double, 4>& L) {
  C3D10Shape s;
  // dL_k/dxi_j: L0 -> -1 for all j; L_k (k > 0) -> delta(k, j+1).
  auto dL = [](int k, int j) { return k == 0 ? -1.0 : (k == j + 1 ? 1.0 : 0.0); };
  for (int k = 0; k < 4; ++k) {
    s.N[k] = L[k] * (2 * L[k] - 1);
    for (int j = 0; j < 3; ++j) s.dN_dxi(k, j) = (4 * L[k] - 1) * dL(k, j);
  }
  for (int e = 0; e < 6; ++e) {
    const int a = kEdge[e][0], b = kEdge[e][1];
    s.N[4 + e] = 4 * L[a] * L[b];
    for (int j = 0; j < 3; ++j) s.dN_dxi(4 + e, j) = 4 * (dL(a, j) * L[b] + L[a] * dL(b, j));
  }
  return s;
}

StiffnessMass assemble_c3d10(const geometry::TetMesh& mesh, const Material& mat) {
  const int n = static_cast<int>(mesh.nodes_S_m.size());
  // Isotropic elasticity in Voigt order xx yy zz xy yz zx, engineering shear strains.
  const double E = mat.E_Pa, nu = mat.nu;
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>().setConstant(lambda);
  D.topLeftCorner<3, 3>().diagonal().array() += 2 * mu;
  D.bottomRightCorner<3, 3>().diagonal().setConstant(mu);
  std::vector<C3D10Shape> k_shapes, m_shapes;
  const auto k_rule = four_point_rule(), m_rule = collapsed_rule();
  for (const auto& q : k_rule) k_shapes.push_back(c3d10_shape(q.L));
  for (const auto& q : m_rule) m_shapes.push_back(c3d10_shape(q.L));
  std::vector<Eigen::Triplet<double>> kt, mt;
  kt.reserve(mesh.tets.size() * 900);
  mt.reserve(mesh.tets.size() * 300);
  for (const auto& t : mesh.tets) {
    Eigen::Matrix<double, 30, 30> Ke = Eigen::Matrix<double, 30, 30>::Zero();
    Eigen::Matrix<double, 10, 10> Me = Eigen::Matrix<double, 10, 10>::Zero();
    auto jacobian = [&](const C3D10Shape& s) {
      Eigen::Matrix3d J = Eigen::Matrix3d::Zero();  // dx/dxi
      for (int i = 0; i < 10; ++i) J += mesh.nodes_S_m[t[i]] * s.dN_dxi.row(i);
      return J;
    };
    for (std::size_t p = 0; p < k_rule.size(); ++p) {
      const C3D10Shape& s = k_shapes[p];
      const Eigen::Matrix3d J = jacobian(s);
      const Eigen::Matrix<double, 10, 3> dN = s.dN_dxi * J.inverse();  // dN/dx
      Eigen::Matrix<double, 6, 30> B = Eigen::Matrix<double, 6, 30>::Zero();
      for (int i = 0; i < 10; ++i) {
        const double x = dN(i, 0), y = dN(i, 1), z = dN(i, 2);
        B(0, 3 * i) = x, B(1, 3 * i + 1) = y, B(2, 3 * i + 2) = z;
        B(3, 3 * i) = y, B(3, 3 * i + 1) = x;
        B(4, 3 * i + 1) = z, B(4, 3 * i + 2) = y;
        B(5, 3 * i) = z, B(5, 3 * i + 2) = x;
      }
      Ke += (k_rule[p].w * J.determinant()) * (B.transpose() * D * B);
    }
    for (std::size_t p = 0; p < m_rule.size(); ++p) {
      const C3D10Shape& s = m_shapes[p];
      const Eigen::Map<const Eigen::Matrix<double, 10, 1>> N(s.N.data());
      Me += (m_rule[p].w * jacobian(s).determinant() * mat.rho_kgpm3) * (N * N.transpose());
    }
    for (int a = 0; a < 10; ++a)
      for (int b = 0; b < 10; ++b) {
        for (int i = 0; i < 3; ++i) {
          mt.emplace_back(3 * t[a] + i, 3 * t[b] + i, Me(a, b));
          for (int j = 0; j < 3; ++j) kt.emplace_back(3 * t[a] + i, 3 * t[b] + j, Ke(3 * a + i, 3 * b + j));
        }
      }
  }
  StiffnessMass out;
  out.K.resize(3 * n, 3 * n);
  out.M.resize(3 * n, 3 * n);
  out.K.setFromTriplets(kt.begin(), kt.end());
  out.M.setFromTriplets(mt.begin(), mt.end());
  return out;
}

}  // namespace stewie::loads::fe
