#include "src/core/element_shape.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace orosim::core {

namespace {

void hex8(const Vec3& x, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  static const int s[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                              {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  N.resize(8);
  dN.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    double a = 1 + s[i][0] * x[0], b = 1 + s[i][1] * x[1], c = 1 + s[i][2] * x[2];
    N[i] = 0.125 * a * b * c;
    dN(i, 0) = 0.125 * s[i][0] * b * c;
    dN(i, 1) = 0.125 * a * s[i][1] * c;
    dN(i, 2) = 0.125 * a * b * s[i][2];
  }
}

void tet4(const Vec3& x, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  N.resize(4);
  dN.setZero(4, 3);
  N << 1 - x[0] - x[1] - x[2], x[0], x[1], x[2];
  dN.row(0) << -1, -1, -1;
  dN(1, 0) = dN(2, 1) = dN(3, 2) = 1;
}

void tet10(const Vec3& x, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  const double L[4] = {1 - x[0] - x[1] - x[2], x[0], x[1], x[2]};
  // dL/dxi
  const double dL[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  static const int edge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  N.resize(10);
  dN.resize(10, 3);
  for (int i = 0; i < 4; ++i) {
    N[i] = L[i] * (2 * L[i] - 1);
    for (int k = 0; k < 3; ++k) dN(i, k) = (4 * L[i] - 1) * dL[i][k];
  }
  for (int e = 0; e < 6; ++e) {
    int a = edge[e][0], b = edge[e][1];
    N[4 + e] = 4 * L[a] * L[b];
    for (int k = 0; k < 3; ++k) dN(4 + e, k) = 4 * (dL[a][k] * L[b] + L[a] * dL[b][k]);
  }
}

void wedge6(const Vec3& x, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  const double r = x[0], s = x[1], t = x[2], u = 1 - r - s;
  N.resize(6);
  dN.resize(6, 3);
  N << u * (1 - t), r * (1 - t), s * (1 - t), u * t, r * t, s * t;
  dN.row(0) << -(1 - t), -(1 - t), -u;
  dN.row(1) << (1 - t), 0, -r;
  dN.row(2) << 0, (1 - t), -s;
  dN.row(3) << -t, -t, u;
  dN.row(4) << t, 0, r;
  dN.row(5) << 0, t, s;
}

void pyramid5(const Vec3& x, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  const double r = x[0], s = x[1], t = x[2];
  N.resize(5);
  dN.resize(5, 3);
  N << (1 - r) * (1 - s) * (1 - t), r * (1 - s) * (1 - t), r * s * (1 - t), (1 - r) * s * (1 - t), t;
  dN.row(0) << -(1 - s) * (1 - t), -(1 - r) * (1 - t), -(1 - r) * (1 - s);
  dN.row(1) << (1 - s) * (1 - t), -r * (1 - t), -r * (1 - s);
  dN.row(2) << s * (1 - t), r * (1 - t), -r * s;
  dN.row(3) << -s * (1 - t), (1 - r) * (1 - t), -(1 - r) * s;
  dN.row(4) << 0, 0, 1;
}

std::vector<QuadPoint> gauss2Hex() {
  const double g = 1.0 / std::sqrt(3.0);
  std::vector<QuadPoint> q;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) q.push_back({Vec3(i ? g : -g, j ? g : -g, k ? g : -g), 1.0});
  return q;
}

std::vector<QuadPoint> wedgeRule() {
  // 3-point triangle rule (degree 2) x 2-point Gauss on [0,1].
  const double a = 1.0 / 6, b = 2.0 / 3, g0 = 0.5 - 0.5 / std::sqrt(3.0), g1 = 0.5 + 0.5 / std::sqrt(3.0);
  std::vector<QuadPoint> q;
  for (double t : {g0, g1}) {
    q.push_back({Vec3(a, a, t), 1.0 / 12});
    q.push_back({Vec3(b, a, t), 1.0 / 12});
    q.push_back({Vec3(a, b, t), 1.0 / 12});
  }
  return q;
}

std::vector<QuadPoint> pyramidRule() {
  // 2x2x2 Gauss on the unit cube; the map is polynomial of degree <= 3 in each variable.
  const double g0 = 0.5 - 0.5 / std::sqrt(3.0), g1 = 0.5 + 0.5 / std::sqrt(3.0);
  std::vector<QuadPoint> q;
  for (double t : {g0, g1})
    for (double s : {g0, g1})
      for (double r : {g0, g1}) q.push_back({Vec3(r, s, t), 0.125});
  return q;
}

std::vector<QuadPoint> tet4Rule() {
  const double a = 0.1381966011250105, b = 0.5854101966249685;
  return {{Vec3(a, a, a), 1.0 / 24}, {Vec3(b, a, a), 1.0 / 24}, {Vec3(a, b, a), 1.0 / 24}, {Vec3(a, a, b), 1.0 / 24}};
}

}  // namespace

void shapeFunctions(CellType t, const Vec3& xi, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  switch (t) {
    case CellType::Hex8: return hex8(xi, N, dN);
    case CellType::Tet4: return tet4(xi, N, dN);
    case CellType::Tet10: return tet10(xi, N, dN);
    case CellType::Wedge6: return wedge6(xi, N, dN);
    case CellType::Pyramid5: return pyramid5(xi, N, dN);
  }
}

const Eigen::MatrixXd& referenceNodes(CellType t) {
  static const Eigen::MatrixXd hex = [] {
    Eigen::MatrixXd m(8, 3);
    m << -1, -1, -1, 1, -1, -1, 1, 1, -1, -1, 1, -1, -1, -1, 1, 1, -1, 1, 1, 1, 1, -1, 1, 1;
    return m;
  }();
  static const Eigen::MatrixXd tet = [] {
    Eigen::MatrixXd m(4, 3);
    m << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    return m;
  }();
  static const Eigen::MatrixXd tet10m = [] {
    Eigen::MatrixXd m(10, 3);
    m << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, .5, 0, 0, .5, .5, 0, 0, .5, 0, 0, 0, .5, .5, 0, .5, 0, .5, .5;
    return m;
  }();
  static const Eigen::MatrixXd wedge = [] {
    Eigen::MatrixXd m(6, 3);
    m << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1;
    return m;
  }();
  static const Eigen::MatrixXd pyr = [] {
    Eigen::MatrixXd m(5, 3);
    m << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1;
    return m;
  }();
  switch (t) {
    case CellType::Hex8: return hex;
    case CellType::Tet4: return tet;
    case CellType::Tet10: return tet10m;
    case CellType::Wedge6: return wedge;
    case CellType::Pyramid5: return pyr;
  }
  return hex;
}

const std::vector<QuadPoint>& quadrature(CellType t) {
  static const std::vector<QuadPoint> hex = gauss2Hex(), wedge = wedgeRule(), pyr = pyramidRule(),
                                      tet1 = {{Vec3(0.25, 0.25, 0.25), 1.0 / 6}}, tet4q = tet4Rule();
  switch (t) {
    case CellType::Hex8: return hex;
    case CellType::Tet4: return tet1;
    case CellType::Tet10: return tet4q;
    case CellType::Wedge6: return wedge;
    case CellType::Pyramid5: return pyr;
  }
  return hex;
}

const std::vector<QuadPoint>& reducedQuadrature(CellType t) {
  static const std::vector<QuadPoint> hex = {{Vec3::Zero(), 8.0}},
                                      tet = {{Vec3(0.25, 0.25, 0.25), 1.0 / 6}},
                                      wedge = {{Vec3(1.0 / 3, 1.0 / 3, 0.5), 0.5}},
                                      pyr = {{Vec3(0.5, 0.5, 0.25), 1.0}};
  return byCellType(t, tet, hex, wedge, pyr);
}

Vec3 cellCentreXi(CellType t) {
  switch (t) {
    case CellType::Hex8: return Vec3::Zero();
    case CellType::Tet4:
    case CellType::Tet10: return Vec3(0.25, 0.25, 0.25);
    case CellType::Wedge6: return Vec3(1.0 / 3, 1.0 / 3, 0.5);
    case CellType::Pyramid5: return Vec3(0.5, 0.5, 0.2);
  }
  return Vec3::Zero();
}

Vec3 mapToPhysical(const VolumeMesh& mesh, int cell, const Vec3& xi) {
  const Cell& c = mesh.cells[cell];
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  shapeFunctions(c.type, xi, N, dN);
  Vec3 x = Vec3::Zero();
  for (int i = 0; i < c.size(); ++i) x += N[i] * mesh.nodes[c.v[i]];
  return x;
}

Eigen::Matrix3d jacobian(const VolumeMesh& mesh, int cell, const Vec3& xi) {
  const Cell& c = mesh.cells[cell];
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  shapeFunctions(c.type, xi, N, dN);
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (int i = 0; i < c.size(); ++i) J += mesh.nodes[c.v[i]] * dN.row(i);
  return J;
}

bool mapToNatural(const VolumeMesh& mesh, int cell, const Vec3& x, Vec3& xi, double tol) {
  xi = cellCentreXi(mesh.cells[cell].type);
  for (int it = 0; it < 50; ++it) {
    Vec3 r = mapToPhysical(mesh, cell, xi) - x;
    Eigen::Matrix3d J = jacobian(mesh, cell, xi);
    double det = J.determinant();
    if (!(std::abs(det) > 0)) return false;
    Vec3 d = J.inverse() * r;
    xi -= d;
    if (!xi.allFinite()) return false;
    if (d.norm() < tol) return true;
  }
  return false;
}

bool insideReference(CellType t, const Vec3& p, double eps) {
  switch (t) {
    case CellType::Hex8: return (p.array().abs() <= 1 + eps).all();
    case CellType::Tet4:
    case CellType::Tet10: return (p.array() >= -eps).all() && p.sum() <= 1 + eps;
    case CellType::Wedge6:
      return p[0] >= -eps && p[1] >= -eps && p[0] + p[1] <= 1 + eps && p[2] >= -eps && p[2] <= 1 + eps;
    case CellType::Pyramid5: return (p.array() >= -eps).all() && (p.array() <= 1 + eps).all();
  }
  return false;
}

double cellVolume(const VolumeMesh& mesh, int cell) {
  double v = 0;
  for (const QuadPoint& q : quadrature(mesh.cells[cell].type))
    v += q.weight * jacobian(mesh, cell, q.xi).determinant();
  return v;
}

Vec3 cellCentroid(const VolumeMesh& mesh, int cell) {
  const Cell& c = mesh.cells[cell];
  Vec3 s = Vec3::Zero();
  for (int i = 0; i < c.size(); ++i) s += mesh.nodes[c.v[i]];
  return s / c.size();
}

std::optional<MaterialPoint> locatePoint(const VolumeMesh& mesh, const Vec3& X, double tol) {
  int best = -1;
  double bestOut = 1e300;
  Vec3 bestXi;
  for (int e = 0; e < static_cast<int>(mesh.cells.size()); ++e) {
    // Cheap reject by the cell's bounding box.
    const Cell& c = mesh.cells[e];
    Eigen::AlignedBox3d box;
    for (int a = 0; a < c.size(); ++a) box.extend(mesh.nodes[c.v[a]]);
    if (box.exteriorDistance(X) > tol * (1 + box.diagonal().norm())) continue;
    Vec3 xi;
    if (!mapToNatural(mesh, e, X, xi)) continue;
    if (insideReference(c.type, xi, 1e-9)) return MaterialPoint{e, xi};
    const Vec3 r = referenceNodes(c.type).colwise().mean().transpose();
    const double out = (xi - r).norm();
    if (out < bestOut && insideReference(c.type, xi, 1e-6)) {
      bestOut = out;
      best = e;
      bestXi = xi;
    }
  }
  if (best >= 0) return MaterialPoint{best, bestXi};
  return std::nullopt;
}

Vec3 materialPosition(const VolumeMesh& mesh, const std::vector<Vec3>& nodes, const MaterialPoint& p) {
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  const Cell& c = mesh.cells.at(p.element);
  shapeFunctions(c.type, p.xi, N, dN);
  Vec3 x = Vec3::Zero();
  for (int a = 0; a < c.size(); ++a) x += N[a] * nodes[c.v[a]];
  return x;
}

}  // namespace orosim::core
