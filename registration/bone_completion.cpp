#include "registration/bone_completion.h"

#include <cmath>

#include "src/core/error.h"

namespace orosim::registration {

std::vector<core::Vec3> BoneCompletionResult::apply(const std::vector<core::Vec3>& pts) const {
  if (pts.empty()) return {};
  PointSet p = rigid.apply(toPointSet(pts));
  if (affine) p = affine->apply(p);
  return toVec3List(nonRigid.field.apply(p));
}

BoneCompletionResult completePartialBone(const core::TriMesh& templ, const std::map<std::string, core::Vec3>& landmarks,
                                         const std::vector<core::Vec3>& partial, const BoneCompletionOptions& o) {
  templ.validate("completePartialBone: template surface");
  for (const auto& [name, p] : landmarks)
    if (!p.allFinite()) throw InputError("completePartialBone: landmark '" + name + "' has a non-finite coordinate");
  if (o.maxTemplatePoints < 4 || o.maxDataPoints < 4)
    throw InputError("completePartialBone: maxTemplatePoints and maxDataPoints must be >= 4");
  const PointSet Xall = toPointSet(partial);
  validatePointSet(Xall, "completePartialBone: partial segmentation", 4);

  BoneCompletionResult r;
  const PointSet V = toPointSet(templ.vertices);
  r.templateSample = farthestPointSample(V, o.maxTemplatePoints);
  const PointSet Y = selectRows(V, r.templateSample);
  const PointSet X = selectRows(Xall, strideSample(static_cast<int>(Xall.rows()), o.maxDataPoints));

  // Each later stage starts from the variance the previous one ended with (unless the options
  // set one): restarting from the data's spread would let the affine and non-rigid stages
  // squash the template onto the visible part before the variance comes down again.
  r.rigid = cpdRigid(X, Y, o.rigid);
  PointSet Y2 = r.rigid.moved;
  double sigma2 = r.rigid.stats.sigma2;
  if (o.affine) {
    AffineOptions ao = o.affineStage;
    if (ao.sigma2 == 0) ao.sigma2 = sigma2 * o.restartFactor;
    r.affine = cpdAffine(X, Y2, ao);
    Y2 = r.affine->moved;
    sigma2 = r.affine->stats.sigma2;
  }
  NonRigidOptions no = o.nonRigid;
  if (no.sigma2 == 0) no.sigma2 = sigma2 * o.restartFactor;
  r.nonRigid = cpdNonRigid(X, Y2, no);

  r.surface.faces = templ.faces;
  r.surface.vertices = r.apply(templ.vertices);
  std::vector<core::Vec3> lm;
  for (const auto& kv : landmarks) lm.push_back(kv.second);
  const std::vector<core::Vec3> moved = r.apply(lm);
  std::size_t i = 0;
  for (const auto& kv : landmarks) r.landmarks[kv.first] = moved[i++];
  return r;
}

}  // namespace orosim::registration
