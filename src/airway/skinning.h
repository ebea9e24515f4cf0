// A skin mesh (the airway surface) whose vertices follow their masters:
//   p = sum_k w_k f_k(p0),   sum_k w_k = 1,
// over FE masters (f = the point's FE attachment, see fe_attachment.h), rigid frame masters
// (f = T_k T_k0^-1 p0 blended linearly, or all frames of a vertex blended together as dual
// quaternions, weighted by their total weight) and fixed masters (f = p0: maxilla, pharyngeal
// wall, "ground"). Weights are computed from rest distances (inverse distance or Gaussian,
// with cut-off and nearest-k) and can be overridden per vertex, in code or from a CSV file
// "vertex,master,weight" (docs/airway.md). Forces on skin vertices go back to the masters by
// virtual work: nodal forces on FE nodes, force + moment about the frame origin on frames.
// Plain Eigen interfaces; no Simbody.
#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "src/airway/fe_attachment.h"
#include "src/core/closest_point.h"
#include "src/core/mesh.h"

namespace orosim::airway {

enum class MasterKind { Fe, Frame, Fixed };
enum class FrameBlending { Linear, DualQuaternion };
enum class WeightFunction { InverseDistance, Gaussian };

struct WeightOptions {
  WeightFunction function = WeightFunction::InverseDistance;
  double power = 2;             // inverse distance: w_k ~ (d_min / d_k)^power (ArtiSynth's inverse square)
  double sigma = 0.005;         // Gaussian: w_k ~ exp(-(d_k^2 - d_min^2) / (2 sigma^2)), m
  double distanceFloor = 1e-5;  // m; distances below count as this (a vertex on two masters shares)
  double cutoff = 1e300;        // m; masters farther than d_min + cutoff get no weight
  int nearest = 0;              // keep the k nearest masters only (0: all)
  double minWeight = 1e-4;      // weights below are dropped and the rest renormalised
  // Prefer masters behind the wall: a master whose nearest point lies at angle a from the
  // vertex's outward normal counts at distance d (1 + normalBias (1 - cos a) / 2). 0: off.
  double normalBias = 0;
};

struct VertexWeight {
  int master;
  double weight;
};

// What the skin's vertex forces amount to on one master.
struct MasterLoad {
  std::vector<Vec3> nodeForces;  // FE master: one per node (N), else empty
  Vec3 force = Vec3::Zero();     // frame: resultant; fixed: reaction taken by the ground
  Vec3 moment = Vec3::Zero();    // frame: moment about the current frame origin (N m)
};

// Copyable: copies share the immutable rest geometry (FE embeddings, surface trees) and
// own their weights and master state.
class SkinMesh {
 public:
  // The rest skin; master 0 is the built-in fixed master "ground" (no geometry: it gets
  // weight only by override).
  explicit SkinMesh(core::TriMesh rest);

  // Masters (names unique). Geometry drives the automatic weights: the FE rest mesh, the
  // frame's rest body surface (empty: distance to the frame origin), the fixed surface.
  int addFeMaster(const std::string& name, core::VolumeMesh restMesh, FeRotation rotation = FeRotation::AtPoint);
  int addFrameMaster(const std::string& name, const Eigen::Isometry3d& restPose, const core::TriMesh& restSurface = {});
  int addFixedMaster(const std::string& name, const core::TriMesh& restSurface = {});
  int numMasters() const { return static_cast<int>(masters_.size()); }
  const std::string& masterName(int m) const { return masters_.at(m).name; }
  MasterKind masterKind(int m) const { return masters_.at(m).kind; }
  int findMaster(const std::string& name) const;  // -1 when absent
  int master(const std::string& name) const;      // throws InputError when absent

  void setBlending(FrameBlending b) { blending_ = b; }
  FrameBlending blending() const { return blending_; }

  // ---- weights
  // Rest distance (m) from X to each master's geometry (+inf for geometry-less fixed ones).
  std::vector<double> masterDistances(const Vec3& X) const;
  // Weights of every vertex from rest distances.
  void computeWeights(const WeightOptions& options = {});
  // Replaces a vertex's weights; they are normalised to sum 1 (InputError when negative,
  // non-finite, all zero, or naming an unknown master).
  void setVertexWeights(int vertex, const std::vector<VertexWeight>& weights);
  const std::vector<VertexWeight>& vertexWeights(int vertex) const;
  // Overrides from CSV text "vertex,master,weight" (one row per pair, '#' comments, vertex
  // 0-based, master by name). All rows of a vertex replace its weights. Returns the number
  // of vertices overridden. Errors name the file and line.
  int applyWeightOverrides(const std::string& text, const std::string& name);
  int applyWeightOverridesFile(const std::string& path);
  // The current weights in the same format (round-trips exactly).
  std::string formatWeights() const;

  // ---- master state (current configuration)
  void setFeNodes(int master, const std::vector<Vec3>& x);
  void setFeNodes(int master, const Eigen::VectorXd& x3n);  // x0 y0 z0 x1 ...
  void setFramePose(int master, const Eigen::Isometry3d& pose);
  const std::vector<Vec3>& feNodes(int master) const;
  const Eigen::Isometry3d& framePose(int master) const;
  const Eigen::Isometry3d& frameRestPose(int master) const;
  void resetToRest();
  // Recomputes the current skin from the master state.
  void update();

  std::size_t numVertices() const { return rest_.vertices.size(); }
  const core::TriMesh& restSurface() const { return rest_; }
  const core::TriMesh& surface() const { return current_; }  // as of the last update()
  // Position of one vertex for the current master state (without update()).
  Vec3 vertexPosition(int vertex) const;

  // ---- two-way coupling
  // Generalised forces on the masters equivalent by virtual work to vertexForces (one per
  // vertex, current configuration), at the current master state. With rotationTerm the FE
  // offset's rotation is included (exact to first order); without, only N^T f.
  std::vector<MasterLoad> masterLoads(const std::vector<Vec3>& vertexForces, bool rotationTerm = true) const;

 private:
  struct Master {
    std::string name;
    MasterKind kind;
    std::shared_ptr<const FeEmbedding> fe;  // Fe (shared by copies: immutable)
    std::vector<Vec3> nodes;            // Fe: current node positions
    Eigen::Isometry3d rest = Eigen::Isometry3d::Identity(), pose = Eigen::Isometry3d::Identity();  // Frame
    Vec3 origin = Vec3::Zero();         // Frame: rest origin, for geometry-less frames
    std::shared_ptr<const core::TriangleTree> tree;  // Frame / Fixed geometry (shared by copies)
    bool hasGeometry = false;
  };
  struct Influence {
    int master;
    double weight;
    std::shared_ptr<const FeAttachment> attachment;  // FE masters
  };
  using Attachments = std::vector<std::shared_ptr<const FeAttachment>>;  // per master, may be null
  int addMaster(Master m);
  std::vector<double> distances(const Vec3& X, Attachments* att, std::vector<Vec3>* nearest = nullptr) const;
  void setInfluences(int vertex, std::vector<VertexWeight> weights, const Attachments* att = nullptr);
  Eigen::Isometry3d relative(const Master& m) const { return m.pose * m.rest.inverse(); }

  core::TriMesh rest_, current_;
  std::vector<Master> masters_;
  std::vector<std::vector<Influence>> influences_;
  std::vector<std::vector<VertexWeight>> weights_;
  FrameBlending blending_ = FrameBlending::Linear;
};

// Lumped pressure forces on a closed outward surface: each vertex gets pressure * (area
// vector of its faces) / 3 (N for Pa and m); positive pressure pushes outward.
std::vector<Vec3> pressureForces(const core::TriMesh& surface, double pressure);

}  // namespace orosim::airway
