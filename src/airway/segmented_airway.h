// The ground-truth path of the second seed's Figure 4: the area function of a segmented
// airway surface (e.g. from a cine-MRI time frame), with a centreline estimated from that
// surface alone. Nothing of a model is used: no template centreline, no skin.
//
// The centreline: the two ends of the tube are the ends of a geodesic diameter of the
// surface (double Dijkstra sweep over its edges); every vertex gets the normalised geodesic
// coordinate t = d_a / (d_a + d_b) between them; the area-weighted centroids of the vertices
// binned by t over the middle 80 % give the first centreline, ended where its end tangents
// leave the surface. It is refined by re-estimation from plane-section centroids
// (centreline.h); its middle 60 % is kept and followed section by section to each cap
// (planes a third of the local radius apart, until one no longer cuts a section around its
// point or loses half its area: a cut into the cap), and a last re-estimation with those
// ends fixed smooths the whole. The lips end is the end farther along `lipsDirection`.
// A surface in several pieces (an airway closed by the tongue, or a stray bubble of the
// segmentation) is bridged, for the geodesics only, by one edge from each piece to the
// nearest vertex of the others, so a closure shows up as planes with zero area (status
// Missed or Closed), not as a failure.
#pragma once
#include <vector>

#include "src/airway/area_function.h"
#include "src/airway/centreline.h"
#include "src/core/mesh.h"

namespace orosim::airway {

struct SegmentedAirwayOptions {
  int planes = 20;                          // area-function planes, plane 1 at the lips
  core::Vec3 lipsDirection = core::Vec3::UnitX();  // the lips end is the end farther along this
  int rings = 40;                           // geodesic bins of the first centreline
  int points = 61;                          // points of the centreline
  CentrelineOptions refine = defaultRefine();
  static CentrelineOptions defaultRefine();  // 40 planes, 8 iterations, 1 um, ends kept
};

struct SegmentedAreaFunction {
  std::vector<core::Vec3> centreline;  // lips first, m
  std::vector<Plane> planes;           // lips first
  std::vector<CrossSection> sections;  // one per plane
  double length = 0;                   // centreline arc length, m
  int components = 0;                  // connected pieces of the surface (1 for an open tract)
  CentrelineFit fit;                   // the refinement's record
  double sectionLength() const { return sections.empty() ? 0.0 : length / static_cast<double>(sections.size()); }
  std::vector<double> areas() const;   // m^2, lips first
};

// The first (unrefined) centreline from the surface's geodesics: ends and bin centroids,
// lips first. Throws InputError for a surface without faces.
std::vector<core::Vec3> geodesicCentreline(const core::TriMesh& surface, const SegmentedAirwayOptions& options = {},
                                           int* components = nullptr);

// Centreline (geodesic, then refined), planes and sections of a closed airway surface (m).
SegmentedAreaFunction segmentedAreaFunction(const core::TriMesh& surface, const SegmentedAirwayOptions& options = {});

}  // namespace orosim::airway
