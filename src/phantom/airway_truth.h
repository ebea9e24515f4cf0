// The phantom's cine airway: the air of the vocal tract at every TF, and its area functions.
//
// Built independently of the model's skinned airway (src/airway/skinning.h), as a
// segmentation of cine MRI would see it: an implicit function on a grid, meshed by marching
// tetrahedra. A point x is air at a TF when it is outside the truth tongue at that TF (the
// refined FE mesh: inside test by element location, distance to its boundary) and its
// pull-back x - w u lies in the rest tube (the template's airway: elliptic sections along
// its centreline, fixed to the skull), where u is the displacement of the nearest point of
// the tongue's boundary (interpolated on its face) and w = max(0, 1 - d / motionReach)
// falls off with the distance d from the tongue: air next to the tongue moves with it,
// air a tube's height away (palate, pharyngeal wall, lips) stays. So the floor of the tract
// follows the tongue down and up. The fixed walls bound the air wherever the tongue goes
// (the rest tube on the side away from the tongue, the tube's width on its side), so where
// the tongue reaches them the tract closes (the tongue is carved out, areas reach 0). Nothing of the skin code path (masters,
// weights, element embedding, blending, the skin's triangles) is used, so comparing the
// model's skinned area function with this one is not an inverse crime. Lips and jaw: the
// lips stay with the skull (as the template's automatic skin weights mostly have them).
//
// The airway-side effect for the diagnosis: a narrowing (lips, velum or any plane) scales
// the air region radially about the rest centreline by sqrt(scale) under a raised-cosine
// window one plane spacing wide on either side of the plane, so the area at that plane is
// multiplied by `scale`. It ramps in (raised cosine) from none at TF 1 to full at
// `fullFrame` and stays: TF 1, the segmentation the model is built from, has none.
//
// The area function of each TF comes from the surface alone (src/airway/segmented_airway.h):
// its own centreline, 20 planes from the lips.
#pragma once
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "src/airway/segmented_airway.h"
#include "src/core/atomic_file.h"
#include "src/core/dataset.h"
#include "src/core/mesh.h"
#include "src/phantom/utterance.h"
#include "src/template/generator.h"

namespace orosim::phantom {

struct AirwayNarrowing {
  int plane = 1;       // 1-based, plane 1 at the lips (of 20)
  double scale = 1;    // area factor at that plane, in (0, 1]
};
constexpr int kLipsPlane = 1;
constexpr int kVelumPlane = 12;  // the soft palate's plane in the second seed (Figure 4, /i/)

// "P:S,P:S,..." (plane:scale); InputError naming `what` for a bad item.
std::vector<AirwayNarrowing> parseAirwayNarrowing(const std::string& spec, const std::string& what = "--airway-narrowing");
void validateAirwayNarrowing(const std::vector<AirwayNarrowing>& n, int planes = 20);

struct AirwayTruthOptions {
  double spacing = 1.0;           // mm, marching-tetrahedra grid
  double motionReach = 8;         // mm: the tongue's motion reaches this far into the air (about a tube's height)
  double maxDisplacement = 30;    // mm: the largest tongue displacement the builder is set up for
  double tongueNear = 6;          // mm: a ring whose wall is this close to the rest tongue has a tongue side
  int planes = 20;
  std::vector<AirwayNarrowing> narrowing;
};

// The air of the tract for one tongue configuration. Units mm.
class AirwayTruthBuilder {
 public:
  // `rest`: the speaker's rest airway (mm), the tube of elliptic rings the template generator
  // makes (24 vertices a ring, then the two cap centres; checked), possibly warped;
  // `tongue`: the truth tongue mesh (node positions are given per TF); `restTongueNodes`:
  // the tongue nodes (mm) in the posture of `rest`.
  AirwayTruthBuilder(const core::TriMesh& rest, const core::VolumeMesh& tongue, const std::vector<core::Vec3>& restTongueNodes,
                     const AirwayTruthOptions& options);
  // The closed, outward air surface (mm) with the tongue at `nodes` (mm) and the narrowing at
  // `level` (0 none, 1 full).
  // Marched at `spacing` mm (0: the options' grid).
  core::TriMesh surface(const std::vector<core::Vec3>& nodes, double level, double spacing = 0) const;
  // The rest tube's implicit value (mm, < 0 inside), no tongue, no narrowing.
  double envelope(const core::Vec3& x) const;
  // Area factor of the narrowing at rest-centreline arc length s (mm) and level.
  double narrowingFactor(double s, double level) const;
  double restLength() const { return s_.back(); }  // mm

 private:
  struct Local {
    int seg = 0;
    double u = 0, s = 0;
    core::Vec3 c, t, n;
    double a = 0, b = 0, along = 0;  // offsets along n, y and the tangent (beyond the ends)
  };
  bool project(const core::Vec3& x, Local& L) const;
  double envelopeAt(const Local& L) const;
  double wallAt(const Local& L) const;
  AirwayTruthOptions o_;
  const core::VolumeMesh& tongue_;
  std::vector<core::Vec3> c_, t_, n_, l_;
  std::vector<double> h_, w_, s_, side_;
  std::vector<core::Vec3> restNodes_;
  Eigen::AlignedBox3d box_;
  // Buckets of centreline segments over a coarse grid.
  Eigen::AlignedBox3d bbox_;
  double cell_ = 5, reach_ = 0;
  Eigen::Vector3i dims_;
  std::vector<std::vector<int>> buckets_;
};

// Level of the narrowing at each TF (1-based index tf - 1): 0 at TF 1, raised-cosine ramp to
// 1 at `fullFrame`, 1 after.
std::vector<double> narrowingLevels(int frames, int fullFrame);

struct AirwayTruthFrame {
  core::TriMesh surface;                  // mm
  airway::SegmentedAreaFunction areas;    // SI (from the surface in m)
};

// The area function (SI) of a surface in mm, with its own centreline.
airway::SegmentedAreaFunction areaFunctionOfMm(const core::TriMesh& surfaceMm, int planes = 20);

// The time-varying area-function CSV (docs/acoustics.md: time_s, area_1_mm2 .. area_N_mm2,
// section_length_mm per row, lips first) of the given frames.
std::string areaFunctionCsv(const std::vector<double>& times, const std::vector<airway::SegmentedAreaFunction>& frames,
                            const std::string& what);

// What the phantom writes for the airway, given the truth run: per TF the clean truth
// surface truth/airway_NN.ply (mm), its area function truth/area_function.csv and centreline
// truth/airway_centrelines.csv; the "segmented" dataset copies (Gaussian noise `surfaceNoise`
// mm along the normals) airway/airway_NN.ply and airway/area_function.csv, listed in the
// manifest (d.airwaySurfaces, d.airwayAreaFunction), and surfaces/airway.ply = the TF 1
// segmentation. Returns the summary for truth/phantom.json.
struct AirwayTruthRun {
  const tmpl::Template& truthTemplate;              // its params give the airway geometry
  const core::VolumeMesh& tongue;                   // the truth tongue mesh
  const std::vector<std::vector<core::Vec3>>& frames;  // tongue nodes per TF, mm
  const Utterance& utterance;
  std::vector<AirwayNarrowing> narrowing;
  double surfaceNoise = 0.2;                        // mm
  unsigned seed = 1;
  AirwayTruthOptions options = {};
  // > 0: the dataset's TF1 segmentation (surfaces/airway.ply) is marched on this coarser grid
  // (a compact dataset: the cine's 1.875 mm voxels instead of the truth's 1 mm, a quarter of
  // the bytes). The area functions always come from the truth grid.
  double segmentationSpacing = 0;
};
nlohmann::json writeAirwayTruth(const AirwayTruthRun& run, const core::StagedDirectory& out, core::SpeakerDataset& d);

}  // namespace orosim::phantom
