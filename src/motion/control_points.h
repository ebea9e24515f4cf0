// Control points for tracking: about 40 tongue points (first seed; 21 on the left half in
// the second) and about 20 lower-lip/chin points for the jaw's rigid motion, spread by
// farthest-point sampling.
//
// Tongue points are element centroids of the tongue volume mesh (one point per element at
// most, always inside the tongue), chosen greedily: the first is the centroid nearest the
// mean of the candidates, each next one the candidate farthest from those already chosen.
// Jaw points are vertices of the mandible surface near its anterior end (the chin), chosen
// the same way. Coordinates are whatever the mesh uses (the template writes mm); spacings
// are in the same unit. Template axes (docs/template.md): x anterior, y left, z superior,
// y = 0 the midsagittal plane, so the left half is y > 0.
#pragma once
#include <string>
#include <vector>

#include "src/core/mesh.h"
#include "src/motion/displacement_field.h"

namespace orosim::motion {

struct ControlPoint {
  std::string name;
  Vec3 position = Vec3::Zero();
  int element = -1;  // tongue element the point is the centroid of; -1 for surface points
};

// Indices of `count` candidates by farthest-point sampling (deterministic: ties go to the
// lower index). InputError naming `what` when there are fewer candidates than `count`, or
// when the count-th point would be closer than `minSpacing` (and never 0) to another.
std::vector<int> farthestPointSample(const std::vector<Vec3>& candidates, int count, double minSpacing,
                                     const std::string& what);

// Smallest distance between two of the points (inf for fewer than two).
double minPairDistance(const std::vector<ControlPoint>& points);

enum class TongueSide { Both, Left, Right };

struct TongueControlPointOptions {
  int count = 40;
  TongueSide side = TongueSide::Both;  // Left: centroid coordinate on lateralAxis > 0
  int lateralAxis = 1;                 // template: y is left
  double minSpacing = 0;
  std::string prefix = "tongue";  // names prefix + two digits: tongue01, tongue02, ...
};

std::vector<ControlPoint> selectTongueControlPoints(const core::VolumeMesh& tongue, const TongueControlPointOptions& options,
                                                    const std::string& what);

struct JawControlPointOptions {
  int count = 20;
  int anteriorAxis = 0;        // template: x anterior
  double anteriorDepth = 15;   // candidates: vertices within this distance of the most anterior one
  double minSpacing = 0;
  std::string prefix = "jaw";
};

std::vector<ControlPoint> selectJawControlPoints(const core::TriMesh& mandible, const JawControlPointOptions& options,
                                                 const std::string& what);

}  // namespace orosim::motion
