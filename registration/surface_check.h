// Checks of a speaker's segmented surface before registration, with the one repair that is
// safe to make: small holes in a surface that must be closed are filled (a fan around the
// hole's centroid, oriented like the faces around it) and reported as a warning. Everything
// else is an InputError naming the file, the component and what was expected: non-manifold
// edges, inconsistent orientation, an open surface whose holes are not small, a size far from
// the template's (a wrong unit: "1000x the template's: micrometres?"), an inward-oriented
// closed surface is turned outward with a warning. Unit: mm (MRI-facing).
#pragma once
#include <string>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::registration {

struct SurfaceCheckOptions {
  bool mustBeClosed = true;
  int maxHoleEdges = 24;           // a hole with at most this many boundary edges is small ...
  double maxHoleFraction = 0.15;   // ... and a perimeter at most this fraction of the bounding-box diagonal
  double minSizeRatio = 0.4;       // bounding-box diagonal relative to the template component's
  double maxSizeRatio = 2.5;
};

struct SurfaceCheckResult {
  core::TriMesh surface;               // repaired (holes filled, turned outward) when needed
  std::vector<std::string> warnings;   // one line per repair
  int holesFilled = 0;
  bool flipped = false;
};

// `referenceDiagonal` is the template component's bounding-box diagonal in the same unit (0:
// no size check). The surface's unreferenced vertices (outliers of a partial segmentation) are
// kept; topology is judged on the faces.
SurfaceCheckResult checkSpeakerSurface(const core::TriMesh& surface, const std::string& file, const std::string& component,
                                       double referenceDiagonal, const SurfaceCheckOptions& options = {});

// Boundary loops (vertex ids in order, following the faces' orientation) of a surface.
std::vector<std::vector<int>> boundaryLoops(const core::TriMesh& m);

// Fills the loops by fans around their centroids (new vertices appended). Returns the count.
int fillHoles(core::TriMesh& m, const std::vector<std::vector<int>>& loops);

}  // namespace orosim::registration
