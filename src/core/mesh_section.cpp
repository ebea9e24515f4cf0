#include "src/core/mesh_section.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace orosim::core {

std::vector<std::array<double, 4>> planeSectionSegments(const TriMesh& surface, const Vec3& point, const Vec3& normal,
                                                        const Vec3& u, const Vec3& v) {
  std::vector<double> d(surface.vertices.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = (surface.vertices[i] - point).dot(normal);
  std::vector<std::array<double, 4>> out;
  for (const auto& f : surface.faces) {
    std::array<Vec3, 2> ends;
    int n = 0;
    for (int e = 0; e < 3 && n < 2; ++e) {
      // The edge in index order, so both triangles sharing it compute the same point.
      const int a = std::min(f[e], f[(e + 1) % 3]), b = std::max(f[e], f[(e + 1) % 3]);
      const double da = d[a], db = d[b];
      // Each edge crossing the plane once; a vertex exactly on it counts for the edge leaving it.
      if ((da < 0 && db >= 0) || (da >= 0 && db < 0)) {
        const double t = da / (da - db);
        ends[n++] = surface.vertices[a] + t * (surface.vertices[b] - surface.vertices[a]);
      }
    }
    if (n < 2) continue;
    const Vec3 p = ends[0] - point, q = ends[1] - point;
    out.push_back({p.dot(u), p.dot(v), q.dot(u), q.dot(v)});
  }
  return out;
}

std::vector<std::vector<std::array<double, 2>>> joinSegments(const std::vector<std::array<double, 4>>& segments,
                                                             double tolerance) {
  // Ends snapped to a grid of the tolerance, so matching ends share a key.
  auto key = [tolerance](double x, double y) {
    return std::make_pair(static_cast<long long>(std::llround(x / tolerance)), static_cast<long long>(std::llround(y / tolerance)));
  };
  std::multimap<std::pair<long long, long long>, std::pair<std::size_t, int>> ends;  // key -> (segment, end)
  for (std::size_t s = 0; s < segments.size(); ++s) {
    ends.insert({key(segments[s][0], segments[s][1]), {s, 0}});
    ends.insert({key(segments[s][2], segments[s][3]), {s, 1}});
  }
  std::vector<bool> used(segments.size(), false);
  auto take = [&](double x, double y, std::size_t self) -> std::pair<long, int> {
    auto range = ends.equal_range(key(x, y));
    for (auto it = range.first; it != range.second; ++it)
      if (!used[it->second.first] && it->second.first != self) return {static_cast<long>(it->second.first), it->second.second};
    return {-1, 0};
  };
  std::vector<std::vector<std::array<double, 2>>> lines;
  for (std::size_t s0 = 0; s0 < segments.size(); ++s0) {
    if (used[s0]) continue;
    used[s0] = true;
    std::vector<std::array<double, 2>> line = {{segments[s0][0], segments[s0][1]}, {segments[s0][2], segments[s0][3]}};
    for (int dir = 0; dir < 2; ++dir) {  // grow forward from the last point, then backward from the first
      for (;;) {
        const std::array<double, 2> tip = dir == 0 ? line.back() : line.front();
        const auto [s, end] = take(tip[0], tip[1], s0);
        if (s < 0) break;
        used[s] = true;
        const std::array<double, 2> other = end == 0 ? std::array<double, 2>{segments[s][2], segments[s][3]}
                                                     : std::array<double, 2>{segments[s][0], segments[s][1]};
        if (dir == 0) line.push_back(other);
        else line.insert(line.begin(), other);
      }
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace orosim::core
