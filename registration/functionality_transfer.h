// Functionality transfer (the first seed's last step): the template's function carried to the
// registered anatomy automatically. Given the template model and the same model's geometry
// after anatomy transfer (same meshes, same vertex order, moved), it writes the speaker's
// model specification:
//   - FE components: the moved mesh; every element set, node set and field is kept; every
//     fibre field a bundle names is pushed forward by the element's deformation gradient F
//     (f' = F f / |F f|, zero vectors stay zero); bundles, materials, exciters unchanged;
//   - bodies: markers and landmarks moved with the body's own surface deformation; mass,
//     centre of mass and inertia from the moved closed surface at the template's density;
//   - joints: TMJ condyle points with their body, eminence normals with the skull's local
//     deformation (n' ~ A^-T n), the eminence angle re-measured from the new normal; bite
//     points and normal likewise;
//   - point-to-point muscles: origin, insertion and via points with their bodies ("ground"
//     points with the nearest subgroup); optimal and maximal lengths scaled by the ratio of
//     the new path length to the template's (the Peck lengths are fractions of the rest path);
//   - attachments: the node sets are the template's (same mesh), checked to exist;
//   - surfaces, the airway and its centreline, named point sets: moved.
// A point moves by the moving-least-squares affine map (registration/anatomy_transfer.h) of
// the deformation of its body's surface, or, for skull ("ground") points, of the subgroup
// whose template vertices are nearest. Everything here is SI (m), like core::LoadedModel.
#pragma once
#include <string>
#include <vector>

#include "src/core/model_loader.h"

namespace orosim::registration {

struct FunctionalityTransferOptions {
  double h = 0.003;  // m, smoothing length of the point transfer
};

struct FunctionalityTransferReport {
  int bundles = 0, fibreFields = 0, fibreElements = 0;
  int muscles = 0, viaPoints = 0, markers = 0, landmarks = 0, joints = 0, attachments = 0, exciters = 0;
  int pointSetPoints = 0, centrelinePoints = 0, surfaces = 0;
  double maxMuscleLengthChange = 0;  // largest |new / old path length - 1|
};

// `moved` holds the registered geometry in `templ`'s layout (components, bodySurfaces,
// surfaces, airway with the template's vertex order); its spec is ignored. `groups` lists
// the subgroups as entity keys ("component:NAME", "body:NAME", "surface:NAME", "airway").
// InputError when a mesh of `moved` does not match the template's (naming it), a fibre
// field or node set is missing, or an entity key is unknown.
core::LoadedModel transferFunctionality(const core::LoadedModel& templ, const core::LoadedModel& moved,
                                        const std::vector<std::vector<std::string>>& groups,
                                        FunctionalityTransferReport* report = nullptr,
                                        const FunctionalityTransferOptions& options = {});

// Writes the model directory: every mesh and table in the unit its file reference states,
// then model.json (last). `dir` must exist.
void writeModelDirectory(const core::LoadedModel& m, const std::string& dir);

}  // namespace orosim::registration
