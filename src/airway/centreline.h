// Re-estimating an airway centreline from its cross-sections: cut the surface with planes
// orthogonal to the current centreline, take the area centroids of the contours around it,
// run the new centreline through them (ends kept), smooth lightly, resample, re-plane, and
// iterate until the points stop moving.
#pragma once
#include <vector>

#include "src/airway/area_function.h"
#include "src/core/mesh.h"

namespace orosim::airway {

struct CentrelineOptions {
  int planes = 40;          // planes of each fit (centroid samples)
  int iterations = 8;       // at most
  double tolerance = 1e-6;  // m: stop when no point moves farther
  int smoothing = 1;        // Taubin (lambda/mu) passes over the centroid polyline
  int points = 0;           // points of the result, evenly spaced (0: as many as the input)
  bool keepEnds = true;     // ends stay where given (lips, below the epiglottis); else extrapolated
};

struct CentrelineFit {
  std::vector<core::Vec3> centreline;
  int iterations = 0;
  std::vector<double> change;  // largest point move of each iteration, m
  int planesUsed = 0;          // planes with a section (status ok) in the last iteration
  bool converged = false;
};

CentrelineFit reestimateCentreline(const core::TriMesh& surface, const std::vector<core::Vec3>& initial,
                                   const CentrelineOptions& options = {});

// n points evenly spaced by arc length along the polyline (ends included), n >= 2.
std::vector<core::Vec3> resamplePolyline(const std::vector<core::Vec3>& polyline, int n);

}  // namespace orosim::airway
