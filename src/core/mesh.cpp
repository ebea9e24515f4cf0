#include "src/core/mesh.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "src/core/element_shape.h"
#include "src/core/error.h"

namespace orosim::core {

int cellNodeCount(CellType t) {
  switch (t) {
    case CellType::Tet4: return 4;
    case CellType::Hex8: return 8;
    case CellType::Wedge6: return 6;
    case CellType::Pyramid5: return 5;
    case CellType::Tet10: return 10;
  }
  return 0;
}

int vtkCellType(CellType t) {
  switch (t) {
    case CellType::Tet4: return 10;
    case CellType::Hex8: return 12;
    case CellType::Wedge6: return 13;
    case CellType::Pyramid5: return 14;
    case CellType::Tet10: return 24;
  }
  return 0;
}

CellType cellTypeFromVtk(int vtk, const std::string& where) {
  switch (vtk) {
    case 10: return CellType::Tet4;
    case 12: return CellType::Hex8;
    case 13: return CellType::Wedge6;
    case 14: return CellType::Pyramid5;
    case 24: return CellType::Tet10;
  }
  throw InputError(where + ": unsupported VTK cell type " + std::to_string(vtk) +
                   " (expected 10 tetra, 12 hexahedron, 13 wedge, 14 pyramid or 24 quadratic tetra)");
}

const char* cellTypeName(CellType t) {
  switch (t) {
    case CellType::Tet4: return "tet4";
    case CellType::Hex8: return "hex8";
    case CellType::Wedge6: return "wedge6";
    case CellType::Pyramid5: return "pyramid5";
    case CellType::Tet10: return "tet10";
  }
  return "?";
}

static std::string idList(const std::vector<int>& ids) {
  std::ostringstream s;
  for (std::size_t i = 0; i < ids.size() && i < 20; ++i) s << (i ? " " : "") << ids[i];
  if (ids.size() > 20) s << " ... (" << ids.size() << " in all)";
  return s.str();
}

void TriMesh::validate(const std::string& what) const {
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite())
      throw InputError(what + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
  const int n = static_cast<int>(vertices.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (faces[f][k] < 0 || faces[f][k] >= n)
        throw InputError(what + ": face " + std::to_string(f) + " uses vertex " + std::to_string(faces[f][k]) +
                         ", expected 0.." + std::to_string(n - 1));
}

void TriMesh::scale(double s) {
  for (Vec3& v : vertices) v *= s;
}

void TriMesh::translate(const Vec3& t) {
  for (Vec3& v : vertices) v += t;
}

int VolumeMesh::addCell(CellType t, std::initializer_list<int> ids) {
  Cell c;
  c.type = t;
  int k = 0;
  for (int id : ids) c.v[k++] = id;
  cells.push_back(c);
  return static_cast<int>(cells.size()) - 1;
}

void VolumeMesh::validate(const std::string& what) const {
  const int n = static_cast<int>(nodes.size());
  for (int i = 0; i < n; ++i)
    if (!nodes[i].allFinite()) throw InputError(what + ": node " + std::to_string(i) + " has a non-finite coordinate");
  for (std::size_t e = 0; e < cells.size(); ++e)
    for (int k = 0; k < cells[e].size(); ++k)
      if (cells[e].v[k] < 0 || cells[e].v[k] >= n)
        throw InputError(what + ": element " + std::to_string(e) + " uses node " + std::to_string(cells[e].v[k]) +
                         ", expected 0.." + std::to_string(n - 1));
  for (const auto& [name, ids] : nodeSets)
    for (int id : ids)
      if (id < 0 || id >= n)
        throw InputError(what + ": node set '" + name + "' holds node " + std::to_string(id) + ", expected 0.." +
                         std::to_string(n - 1));
  const int ne = static_cast<int>(cells.size());
  for (const auto& [name, ids] : elementSets)
    for (int id : ids)
      if (id < 0 || id >= ne)
        throw InputError(what + ": element set '" + name + "' holds element " + std::to_string(id) +
                         ", expected 0.." + std::to_string(ne - 1));
  for (const auto& [name, f] : pointData)
    if (f.ncomp < 1 || f.values.size() != nodes.size() * f.ncomp)
      throw InputError(what + ": point field '" + name + "' has " + std::to_string(f.values.size()) +
                       " values, expected " + std::to_string(nodes.size() * f.ncomp));
  for (const auto& [name, f] : cellData)
    if (f.ncomp < 1 || f.values.size() != cells.size() * f.ncomp)
      throw InputError(what + ": cell field '" + name + "' has " + std::to_string(f.values.size()) +
                       " values, expected " + std::to_string(cells.size() * f.ncomp));
  // Inverted or degenerate elements: det J at the quadrature points and the corners.
  std::vector<int> bad;
  for (int e = 0; e < ne; ++e) {
    const CellType t = cells[e].type;
    const Eigen::MatrixXd& ref = referenceNodes(t);
    const int corners = (t == CellType::Tet10) ? 4 : cells[e].size();
    double scale = 0;
    for (int k = 1; k < cells[e].size(); ++k) scale = std::max(scale, (nodes[cells[e].v[k]] - nodes[cells[e].v[0]]).norm());
    const double floor = 1e-12 * scale * scale * scale;
    bool ok = scale > 0;
    for (const QuadPoint& q : quadrature(t)) ok = ok && jacobian(*this, e, q.xi).determinant() > floor;
    // Apex of a pyramid is singular by construction; check base corners only.
    const int nc = (t == CellType::Pyramid5) ? 4 : corners;
    for (int k = 0; k < nc && ok; ++k) ok = jacobian(*this, e, ref.row(k).transpose()).determinant() > floor;
    if (!ok) bad.push_back(e);
  }
  if (!bad.empty())
    throw InputError(what + ": " + std::to_string(bad.size()) + " inverted or degenerate element(s): " + idList(bad));
}

void VolumeMesh::scale(double s) {
  for (Vec3& v : nodes) v *= s;
}

namespace {
// Outward faces of each linear cell type in its local node numbering (-1 ends a triangle).
struct FaceDef {
  int n;
  int v[4];
};
const std::vector<FaceDef>& faceDefs(CellType t) {
  static const std::vector<FaceDef> hex = {{4, {0, 3, 2, 1}}, {4, {4, 5, 6, 7}}, {4, {0, 1, 5, 4}},
                                           {4, {1, 2, 6, 5}}, {4, {2, 3, 7, 6}}, {4, {3, 0, 4, 7}}};
  static const std::vector<FaceDef> tet = {{3, {0, 2, 1}}, {3, {0, 1, 3}}, {3, {1, 2, 3}}, {3, {0, 3, 2}}};
  static const std::vector<FaceDef> wedge = {
      {3, {0, 2, 1}}, {3, {3, 4, 5}}, {4, {0, 1, 4, 3}}, {4, {1, 2, 5, 4}}, {4, {0, 3, 5, 2}}};
  static const std::vector<FaceDef> pyr = {
      {4, {0, 3, 2, 1}}, {3, {0, 1, 4}}, {3, {1, 2, 4}}, {3, {2, 3, 4}}, {3, {3, 0, 4}}};
  return byCellType(t, tet, hex, wedge, pyr);
}
}  // namespace

TriMesh VolumeMesh::boundarySurface() const {
  struct Face {
    std::array<int, 4> v;
    int n;
  };
  std::map<std::array<int, 4>, std::pair<Face, int>> seen;  // sorted key -> (face, count)
  for (const Cell& c : cells)
    for (const FaceDef& fd : faceDefs(c.type)) {
      Face f{{-1, -1, -1, -1}, fd.n};
      for (int k = 0; k < fd.n; ++k) f.v[k] = c.v[fd.v[k]];
      std::array<int, 4> key = f.v;
      // Insertion sort of the fd.n <= 4 ids (std::sort here trips GCC 12's -Warray-bounds
      // on its never-taken 16-element branch).
      for (int a = 1; a < fd.n; ++a)
        for (int b = a; b > 0 && key[b - 1] > key[b]; --b) std::swap(key[b - 1], key[b]);
      auto it = seen.find(key);
      if (it == seen.end())
        seen.emplace(key, std::make_pair(f, 1));
      else
        ++it->second.second;
    }
  // Keep used nodes only, in original order.
  TriMesh out;
  std::vector<int> remap(nodes.size(), -1);
  auto vid = [&](int n) {
    if (remap[n] < 0) {
      remap[n] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(nodes[n]);
    }
    return remap[n];
  };
  for (const auto& [key, fc] : seen) {
    if (fc.second != 1) continue;
    const Face& f = fc.first;
    if (f.n == 3) {
      out.faces.push_back({vid(f.v[0]), vid(f.v[1]), vid(f.v[2])});
    } else {
      const double d02 = (nodes[f.v[0]] - nodes[f.v[2]]).squaredNorm();
      const double d13 = (nodes[f.v[1]] - nodes[f.v[3]]).squaredNorm();
      if (d02 <= d13) {
        out.faces.push_back({vid(f.v[0]), vid(f.v[1]), vid(f.v[2])});
        out.faces.push_back({vid(f.v[0]), vid(f.v[2]), vid(f.v[3])});
      } else {
        out.faces.push_back({vid(f.v[0]), vid(f.v[1]), vid(f.v[3])});
        out.faces.push_back({vid(f.v[1]), vid(f.v[2]), vid(f.v[3])});
      }
    }
  }
  return out;
}

}  // namespace orosim::core
