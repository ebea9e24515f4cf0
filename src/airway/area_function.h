// Cross-sectional areas of an airway surface: planes orthogonal to its centreline, evenly
// spaced from the lips (plane 1) to the other end, each cut with the closed surface; the
// areas of the closed contours around the centreline point are summed.
//
// Contours are oriented by the surface (outward, or inward: the orientation is read from
// the sign of the enclosed volume), split where they cross themselves, and only their
// positively oriented pieces count: where skinned walls have passed through each other (a
// closed airway) the inverted lobe counts zero, so an area is never negative, and a
// self-crossing contour never adds its inverted part.
#pragma once
#include <vector>

#include "src/core/mesh.h"

namespace orosim::airway {

struct Plane {
  core::Vec3 point, normal;  // unit normal along the centreline
};

enum class SectionStatus {
  Ok,      // contours around the plane point with positive area
  Closed,  // contours around the point, but all of it inverted (walls passed through each other): area 0
  Missed,  // no closed contour around or near the point (the plane misses the airway there): area 0
};
const char* sectionStatusName(SectionStatus s);

struct CrossSection {
  double area = 0;                          // m^2, >= 0
  core::Vec3 centroid = core::Vec3::Zero(); // area centroid of what counts (the plane point when area is 0)
  int contours = 0;                         // closed contours around the point (before splitting)
  int pieces = 0;                           // positive simple loops counted (after splitting)
  int openChains = 0;                       // chains that do not close (the surface has a hole there)
  bool pointInside = false;                 // a counted contour winds around the plane point (else the
                                            // nearest contour within its own size was taken)
  SectionStatus status = SectionStatus::Missed;
};

// The cut of a closed surface by the plane over the contours around `plane.point`
// (contours elsewhere in the plane, e.g. a far part of a curved tract, are left out); when
// no contour winds around the point (walls moved past the centreline), the contour nearest
// to it, if nearer than its own bounding-box diagonal.
// `orientation` is +1 for an outward surface, -1 for an inward one, 0 to read it from the
// sign of the enclosed volume.
CrossSection crossSection(const core::TriMesh& surface, const Plane& plane, int orientation = 0);
// Its area (m^2); 0 when the plane misses the surface.
double crossSectionArea(const core::TriMesh& surface, const Plane& plane);

// n planes evenly spaced by arc length along the centreline (lips first), the first and
// last half a spacing inside the ends; normals are the centreline tangents.
std::vector<Plane> centrelinePlanes(const std::vector<core::Vec3>& centreline, int n = 20);

// Sections at the given planes; a plane that misses the airway (or whose contour is open)
// logs a warning naming the plane (1-based) and reports area 0.
std::vector<CrossSection> crossSections(const core::TriMesh& surface, const std::vector<Plane>& planes);
std::vector<CrossSection> crossSections(const core::TriMesh& surface, const std::vector<core::Vec3>& centreline, int n = 20);

// Areas at the n planes (lips first), as crossSections.
std::vector<double> areaFunction(const core::TriMesh& surface, const std::vector<core::Vec3>& centreline, int n = 20);

}  // namespace orosim::airway
