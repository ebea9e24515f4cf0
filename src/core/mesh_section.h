// The cut of a triangle surface by a plane, as line segments in the plane's 2D coordinates
// (for section drawings such as the midsagittal view of the report).
#pragma once
#include <array>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::core {

// Segments where the triangles of `surface` cross the plane through `point` with unit
// normal `normal`; each end is given as (p - point).dot(u), (p - point).dot(v) for the
// in-plane axes u, v. Triangles lying in the plane contribute nothing.
std::vector<std::array<double, 4>> planeSectionSegments(const TriMesh& surface, const Vec3& point, const Vec3& normal,
                                                        const Vec3& u, const Vec3& v);

// The segments joined end to end (ends closer than `tolerance`) into polylines, each a list
// of 2D points; a closed loop repeats its first point at the end.
std::vector<std::vector<std::array<double, 2>>> joinSegments(const std::vector<std::array<double, 4>>& segments,
                                                             double tolerance);

}  // namespace orosim::core
