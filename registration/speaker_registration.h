// The whole registration of the generic template to one speaker (`orosim register`):
//   0. checks of the speaker's surfaces (registration/surface_check.h) against the template's
//      components: closed where the template's is closed (small holes filled with a warning),
//      manifold, consistently oriented, of the template's size (a wrong unit is an error);
//   1. a similarity pre-alignment of the template on the complete surfaces together;
//   2. correspondences (E1) per component: ICP + ASAP for complete surfaces (the FE tongue's
//      boundary, palate, airway), CPD bone completion for partial segmentations (mandible,
//      hyoid);
//   3. anatomy transfer (E2, registration/anatomy_transfer.h) per subgroup: every template
//      vertex of the subgroup's components, followers included (pharyngeal wall, maxilla,
//      TMJ eminences), moves by one structure-preserving deformation constrained to the
//      correspondences; FE interior nodes follow through the element edges;
//   4. FE mesh repair of the moved tongue (registration/mesh_repair.h), surface nodes held
//      within `repair.surfaceTolerance` of the speaker's surface;
//   5. functionality transfer (registration/functionality_transfer.h).
// The result is a complete model (core::LoadedModel, SI) and a report: per component the
// symmetric surface distance to the speaker's surface (mean +- std, mm, like the first seed's
// Table 2), element quality before and after (its Figure 3), iterations and timings.
// Internally everything is in mm (the speaker's unit); the model is SI.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "registration/anatomy_transfer.h"
#include "registration/bone_completion.h"
#include "registration/functionality_transfer.h"
#include "registration/icp_asap.h"
#include "registration/mesh_repair.h"
#include "registration/surface_check.h"
#include "registration/volume_transfer.h"
#include "src/core/dataset.h"
#include "src/core/model_loader.h"

namespace orosim::registration {

// One segmented surface of the speaker, mm.
struct SpeakerSurface {
  std::string component;  // the template entity it matches (FE component, body, surface, "airway")
  std::string file;       // for messages
  core::TriMesh mesh;
  bool partial = false;   // seen only in part (CPD completion)
};

// Reads the TF1 surfaces of a dataset (core::readDataset), in mm.
std::vector<SpeakerSurface> readSpeakerSurfaces(const core::SpeakerDataset& d);

struct Subgroup {
  std::string name;
  std::vector<std::string> members;  // template entity names; missing ones are ignored
};

struct SpeakerRegistrationOptions {
  IcpAsapOptions icp;
  BoneCompletionOptions bone;
  AnatomyTransferOptions transfer;
  MeshRepairOptions repair = [] {
    MeshRepairOptions r;
    r.surfaceTolerance = 0.3;  // mm: polishing may move surface nodes this far off the speaker's surface (snapped back after)
    r.polishSweeps = 6;
    return r;
  }();
  // After repair, FE boundary nodes are put back onto the speaker's surface wherever every
  // element around them still passes the floors, and the mesh is polished again with surface
  // nodes held within this distance of the surface (mm; < 0: no snap).
  double snapTolerance = 0.05;
  // In anatomy transfer the FE boundary nodes slide on the speaker's surface (their targets
  // re-projected every iteration) instead of staying at the first step's positions. Off: on
  // the known-warp test it lowered the transferred mesh's mean shape (0.783 -> 0.780).
  bool slideFe = false;
  SurfaceCheckOptions check;
  FunctionalityTransferOptions functionality;
  // Components that move together. Template entities not listed join the subgroup whose
  // template vertices are nearest.
  std::vector<Subgroup> subgroups = {{"soft tissue and airway", {"tongue", "palate", "airway", "pharynx_wall", "maxilla"}},
                                     {"jaw", {"mandible", "eminence_L", "eminence_R"}},
                                     {"hyoid", {"hyoid"}}};
  // CPD of partial bones starts at 4 x the median squared distance of the data to the
  // pre-aligned template (mm^2, at least 0.25) instead of CPD's wide default.
  bool localBoneStart = true;
  // Partial segmentations: a CPD-completed vertex at distance d from the data weighs
  // exp(-d^2 / 2 r^2) in anatomy transfer, r = partialSupport (mm; 0: weight 1 everywhere).
  double partialSupport = 2.0;
  bool preAlign = true;  // similarity pre-alignment (from the identity: the speaker in the template's frame roughly)
  // The pre-alignment searches over orientations: the principal axes' four starts and the 24
  // axis-aligned rotations (a speaker whose MRI axes differ from the template's by quarter or
  // half turns), screened on point samples, the best refined (SimilarityIcpOptions::
  // axisRotations). Off: from the identity only. Either way the model's gravity turns with
  // the quarter and half turns of the pre-alignment's rotation (nearestAxisRotation).
  bool orientationSearch = true;
  double histogramBin = 0.05;  // element-quality histogram bin width
};

struct DistanceSummary {
  double mean = 0, std = 0, max = 0;  // mm
  int samples = 0;
};

struct ComponentReport {
  std::string name, file, method;  // method: "icp-asap" or "cpd"
  bool partial = false;
  int templateVertices = 0, targetVertices = 0;
  DistanceSummary before;          // the template as given
  DistanceSummary correspondence;  // after step 2 (E1 / CPD)
  DistanceSummary transferred;     // after step 3 (anatomy transfer), before FE repair
  DistanceSummary after;           // the registered model's surface
  int iterations = 0;              // ICP iterations, or CPD iterations of all stages
  std::string detail;
};

struct QualityHistogram {
  std::string stage;            // template, transferred, repaired
  std::vector<int> counts;      // bins of `bin` width over [0, 1]
  double bin = 0.05;
  double mean = 0, min = 0;     // shape measure (tet mean ratio, hex Knupp shape)
  int inverted = 0, failing = 0, elements = 0;
};

struct SubgroupReport {
  std::string name;
  std::vector<std::string> members;
  int vertices = 0, correspondences = 0, links = 0, iterations = 0;
  double correspondenceRms = 0;  // mm
  double energyFirst = 0, energyLast = 0;
};

struct RegistrationReport {
  std::string templatePath, speaker;
  std::vector<ComponentReport> components;
  std::vector<SubgroupReport> subgroups;
  std::map<std::string, std::vector<QualityHistogram>> quality;  // per FE component
  std::map<std::string, MeshRepairReport> repair;
  FunctionalityTransferReport functionality;
  Similarity preAlignment;
  Similarity preAlignmentStart;         // the orientation the search chose, before ICP
  int preAlignmentCandidates = 0;       // starts tried (0: no pre-alignment)
  std::vector<std::string> warnings;
  std::map<std::string, double> seconds;  // wall time per stage
};

struct SpeakerRegistrationResult {
  core::LoadedModel model;  // SI
  RegistrationReport report;
};

// InputError (naming the file and entity) for a surface that fails its check, an FE
// component of the template without a speaker surface, a speaker surface that matches no
// template entity is a warning. NumericalError when the FE mesh cannot be repaired.
SpeakerRegistrationResult registerSpeaker(const core::LoadedModel& templ, const std::vector<SpeakerSurface>& speaker,
                                          const SpeakerRegistrationOptions& options = {});

// Distances of a registered surface `model` to the speaker's `target` (mm): both ways pooled,
// or, for a partial target, only from the target's face vertices to the model.
DistanceSummary surfaceError(const core::TriMesh& model, const core::TriMesh& target, bool partial);

// The shape measure of each element binned over [0, 1] (inverted elements in the first bin).
QualityHistogram qualityHistogram(const core::VolumeMesh& mesh, const std::string& stage, double bin,
                                  const MeshRepairOptions& floors);

// DIR/registration.json, DIR/registration_errors.csv, DIR/element_quality.csv and
// DIR/element_quality.svg (atomic each).
void writeRegistrationReport(const RegistrationReport& r, const std::string& dir);
std::string registrationReportJson(const RegistrationReport& r);

// The first seed's Table 2 (mean +- std, mm) for comparison in reports and tests.
struct SeedError {
  std::string speaker, structure;
  double mean, std;
};
const std::vector<SeedError>& seedTable2();

}  // namespace orosim::registration
