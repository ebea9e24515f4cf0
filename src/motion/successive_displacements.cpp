#include "src/motion/successive_displacements.h"

namespace orosim::motion {

DisplacementField composeDisplacements(const DisplacementField& a, const DisplacementField& b, std::string name) {
  DisplacementField c = DisplacementField::zeros(a.dims(), a.image().affine, std::move(name));
  c.setOutsidePolicy(a.outsidePolicy());
  forEachVoxel(a.dims(), [&](int i, int j, int k) {
    const Vec3 ua = a.voxel(i, j, k);
    c.setVoxel(i, j, k, ua + b(a.worldOf(i, j, k) + ua));
  });
  return c;
}

std::vector<DisplacementField> successiveDisplacements(const std::vector<DisplacementField>& fromTf1,
                                                       const InversionOptions& options,
                                                       std::vector<InversionReport>* reports) {
  std::vector<DisplacementField> steps;
  if (reports) reports->clear();
  if (fromTf1.empty()) return steps;
  steps.push_back(fromTf1[0]);
  for (std::size_t i = 1; i < fromTf1.size(); ++i) {
    InversionReport rep;
    const DisplacementField back = invertField(fromTf1[i - 1], options, &rep);  // u_{i+1 -> 1}
    if (reports) reports->push_back(rep);
    steps.push_back(composeDisplacements(back, fromTf1[i],
                                         "u(TF" + std::to_string(i + 1) + "->TF" + std::to_string(i + 2) + ")"));
  }
  return steps;
}

}  // namespace orosim::motion
