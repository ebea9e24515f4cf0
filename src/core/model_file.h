// The orosim model file: one JSON document naming every component, body, joint, muscle,
// exciter, attachment and surface of a model. All numbers in the document are SI (m, kg, s,
// N, Pa); every referenced mesh or table file states its own length unit. See
// docs/model-file.md. Reading validates every key: an error names the file, the JSON path of
// the offending key (e.g. /muscles/3/max_force) and what was expected.
#pragma once
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace orosim::core {

using Vec3 = Eigen::Vector3d;

struct FileRef {
  std::string file;         // relative to the model file's directory
  std::string unit = "m";   // length unit of the coordinates in the file: m, mm, cm
};

struct MaterialSpec {
  std::string type = "mooney-rivlin";  // linear, neo-hookean, mooney-rivlin
  std::map<std::string, double> params;  // C10, C01, C20, density, bulk_modulus, E, nu ...
  std::string incompressibility = "element";  // element (mixed pressure), soft, none
};

struct MuscleMaterialSpec {
  std::string type = "blemker";
  std::map<std::string, double> params;  // sigma_max, lambda_opt, lambda_max, P1, P2, stiffening
};

struct BundleSpec {
  std::string name;
  std::string elementSet;
  std::string fibreField;  // cell-data field (3 components) with unit fibre directions
  std::string side;        // left, right, midline
};

struct FeComponentSpec {
  std::string name;
  FileRef mesh;  // VTU volume mesh
  MaterialSpec material;
  MuscleMaterialSpec muscleMaterial;
  double massDamping = 0;       // Rayleigh alpha, 1/s
  double stiffnessDamping = 0;  // Rayleigh beta, s
  std::vector<BundleSpec> bundles;
};

struct MarkerSpec {
  std::string name;
  Vec3 position = Vec3::Zero();  // world coordinates in the rest posture
};

struct BodySpec {
  std::string name;
  bool fixed = false;
  double mass = 0;
  Vec3 com = Vec3::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, world axes
  std::optional<FileRef> surface;
  std::vector<MarkerSpec> markers;
  std::map<std::string, Vec3> landmarks;
};

struct JointSpec {
  std::string name;
  // tmj: the condyle point slides on the articular eminence plane (bilateral: a constraint;
  //      unilateral: it may drop away from the eminence, a penalty wall).
  // bite: unilateral plane contacts (occlusion) for `points` of the body, each held on the
  //      `normal` side of the plane through its rest position.
  std::string type = "tmj";
  std::string body;          // the moving body
  std::string parent = "ground";
  Vec3 condyle = Vec3::Zero();          // condyle point, world, rest posture
  Vec3 eminenceNormal = Vec3::UnitZ();  // unit normal of the inclined eminence plane
  double eminenceAngleDeg = 40;         // inclination to the occlusal plane
  std::string surface = "plane";        // plane or curved (bodies/curved_eminence.h)
  double eminenceRadius = 0.02;         // m, curved: radius of the condylar path at rest
  bool unilateral = false;
  std::vector<Vec3> points;             // bite: contact points, world, rest posture
  Vec3 normal = -Vec3::UnitZ();         // bite: unit normal towards the allowed side
  double stiffness = 1e6;               // N/m, penalty walls (bite, unilateral tmj)
  double damping = 0;                   // N s/m, penalty walls
};

struct MuscleEndpoint {
  std::string body = "ground";  // a body, ground, or (origin or insertion only) an FE component
  Vec3 point = Vec3::Zero();    // world coordinates in the rest posture
  // On an FE component: the node the muscle pulls on. Given in the file, or found by the
  // loader as the node at `point` (within 1 mm), which then sets `point` to that node; -1
  // with a point farther from every node: the end is embedded in the element holding it
  // (its pull spread over the element's nodes by the shape functions).
  int node = -1;
};

struct PointMuscleSpec {
  std::string name;
  std::string type = "peck";  // peck, thelen
  MuscleEndpoint origin, insertion;
  std::vector<MuscleEndpoint> via;
  double maxForce = 0;      // N
  double optLength = 0;     // m
  double maxLength = 0;     // m
  double tendonRatio = 0;   // 0..1
  double damping = 0;       // N s/m
  double passiveFraction = 0.015;
  bool enabled = true;
};

struct ExciterSpec {
  std::string name;
  std::vector<std::string> targets;  // bundle names (component/bundle) or point-muscle names
};

struct AttachmentSpec {
  std::string name;
  std::string component;  // FE component
  std::string nodeSet;
  std::string body;
};

struct SurfaceSpec {
  std::string name;
  std::string role;  // contact, airway-wall, reference
  std::string body;  // body it moves with ("ground" when fixed)
  FileRef file;
};

struct AirwaySpec {
  FileRef surface;
  FileRef centreline;  // CSV x,y,z, lips first
};

struct ModelSpec {
  std::string name;
  std::string generator;  // who wrote it and with what parameters, for provenance
  Vec3 gravity = Vec3(0, 0, -9.81);
  std::vector<FeComponentSpec> components;
  std::vector<BodySpec> bodies;
  std::vector<JointSpec> joints;
  std::vector<PointMuscleSpec> muscles;
  std::vector<ExciterSpec> exciters;
  std::vector<AttachmentSpec> attachments;
  std::vector<SurfaceSpec> surfaces;
  std::map<std::string, std::vector<Vec3>> pointSets;  // e.g. styloid processes
  std::optional<AirwaySpec> airway;

  const BodySpec* body(const std::string& n) const;
  const FeComponentSpec* component(const std::string& n) const;
};

// Reads and validates (InputError naming file, JSON path and expectation).
ModelSpec readModelFile(const std::string& path);
ModelSpec parseModelJson(const std::string& text, const std::string& sourceName);
// Writes atomically, numbers with 17 significant digits.
void writeModelFile(const std::string& path, const ModelSpec& m);
std::string modelToJson(const ModelSpec& m);
// Cross-reference checks that need no meshes: names unique, exciter targets exist,
// attachments and muscles name existing bodies/components.
void validateModel(const ModelSpec& m, const std::string& sourceName);
// Length unit name to metres; InputError for unknown units.
double unitToMetres(const std::string& unit, const std::string& where);

}  // namespace orosim::core
