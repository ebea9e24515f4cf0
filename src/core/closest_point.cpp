#include "src/core/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace orosim::core {

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi regions of the vertices, edges and face, in barycentric terms.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;  // degenerate triangle
  return a + ab * (vb / denom) + ac * (vc / denom);
}

TriangleTree::TriangleTree(const TriMesh& s) : vertices_(s.vertices), faces_(s.faces), faceId_(s.faces.size()) {
  if (faces_.empty()) return;
  std::iota(faceId_.begin(), faceId_.end(), 0);
  std::vector<Vec3> centroids(faces_.size());
  for (std::size_t f = 0; f < faces_.size(); ++f)
    centroids[f] = (vertices_[faces_[f][0]] + vertices_[faces_[f][1]] + vertices_[faces_[f][2]]) / 3.0;
  nodes_.reserve(2 * faces_.size() / 4 + 2);
  build(0, static_cast<int>(faces_.size()), centroids);
}

int TriangleTree::build(int begin, int end, std::vector<Vec3>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Eigen::AlignedBox3d box, cbox;
  for (int f = begin; f < end; ++f) {
    for (int k = 0; k < 3; ++k) box.extend(vertices_[faces_[f][k]]);
    cbox.extend(centroids[f]);
  }
  nodes_[id].box = box;
  if (end - begin <= 4) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis;
  cbox.diagonal().maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  // Partition faces and their centroids together about the median on the longest axis.
  std::vector<int> order(end - begin);
  std::iota(order.begin(), order.end(), begin);
  std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(),
                   [&](int i, int j) { return centroids[i][axis] < centroids[j][axis]; });
  std::vector<std::array<int, 3>> f2(order.size());
  std::vector<Vec3> c2(order.size());
  std::vector<int> id2(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    f2[i] = faces_[order[i]];
    c2[i] = centroids[order[i]];
    id2[i] = faceId_[order[i]];
  }
  std::copy(f2.begin(), f2.end(), faces_.begin() + begin);
  std::copy(c2.begin(), c2.end(), centroids.begin() + begin);
  std::copy(id2.begin(), id2.end(), faceId_.begin() + begin);
  const int l = build(begin, mid, centroids);
  const int r = build(mid, end, centroids);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

double TriangleTree::distance(const Vec3& p, Vec3* nearest) const {
  const Hit h = this->nearest(p);
  if (nearest) *nearest = h.point;
  return h.distance;
}

TriangleTree::Hit TriangleTree::nearest(const Vec3& p) const {
  Hit hit;
  hit.distance = std::numeric_limits<double>::infinity();
  if (faces_.empty()) return hit;
  double best2 = std::numeric_limits<double>::infinity();
  Vec3 bestPoint = Vec3::Zero();
  int bestFace = -1;
  // Depth-first, nearer child first, pruned by box distance.
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    stack.pop_back();
    if (n.box.squaredExteriorDistance(p) >= best2) continue;
    if (n.left < 0) {
      for (int f = n.begin; f < n.end; ++f) {
        const Vec3 q = closestPointOnTriangle(p, vertices_[faces_[f][0]], vertices_[faces_[f][1]], vertices_[faces_[f][2]]);
        const double d2 = (q - p).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          bestPoint = q;
          bestFace = faceId_[f];
        }
      }
      continue;
    }
    const double dl = nodes_[n.left].box.squaredExteriorDistance(p), dr = nodes_[n.right].box.squaredExteriorDistance(p);
    if (dl < dr) {
      stack.push_back(n.right);
      stack.push_back(n.left);
    } else {
      stack.push_back(n.left);
      stack.push_back(n.right);
    }
  }
  hit.point = bestPoint;
  hit.face = bestFace;
  hit.distance = std::sqrt(best2);
  return hit;
}

}  // namespace orosim::core
