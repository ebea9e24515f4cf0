// Shared pieces of the closed-loop tests: a truth from a forward simulation of the template
// with known smooth activations (never from the inverse), 40 tongue material points spread
// over the tongue (element centroids, not nodes) and the mandible markers as targets, and a
// run of the inverse controller from rest on those targets.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "inverse/controller.h"
#include "src/core/model_loader.h"
#include "src/model/contact.h"

namespace closedloop {

using namespace orosim;

inline const core::LoadedModel& templateModel() {
  static const core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  return L;
}

// 40 element centroids spread over the tongue (every k-th element).
inline std::vector<inverse::Vec3> tonguePoints(const core::VolumeMesh& mesh, int count = 40) {
  std::vector<inverse::Vec3> out;
  const int n = static_cast<int>(mesh.cells.size());
  for (int k = 0; k < count; ++k) {
    const core::Cell& c = mesh.cells[(static_cast<long>(k) * n) / count + (n / count) / 2];
    inverse::Vec3 x = inverse::Vec3::Zero();
    for (int i = 0; i < c.size(); ++i) x += mesh.nodes[c[i]];
    out.push_back(x / c.size());
  }
  return out;
}

inline std::vector<std::string> jawMarkers() { return {"lower_incisor", "menton", "chin", "gonion_L", "gonion_R"}; }

inline std::vector<inverse::Target> makeTargets(const core::VolumeMesh& mesh, const std::vector<inverse::Vec3>& points,
                                                const std::vector<std::string>& markers) {
  std::vector<inverse::Target> t;
  for (std::size_t k = 0; k < points.size(); ++k) {
    inverse::Target g;
    g.name = "p" + std::to_string(k);
    g.point = std::make_unique<fem::EmbeddedPoint>(fem::EmbeddedPoint::atReferencePosition(mesh, points[k], 1e-6));
    t.push_back(std::move(g));
  }
  for (const std::string& m : markers) {
    inverse::Target g;
    g.name = "marker:" + m;
    g.kind = inverse::Target::Kind::Marker;
    g.marker = m;
    t.push_back(std::move(g));
  }
  return t;
}

using Profile = std::function<std::vector<double>(const model::CoupledModel&, double)>;

struct Truth {
  inverse::Trajectories traj;                // target positions at every step (t = 0, h, 2h, ...)
  std::vector<std::vector<double>> acts;     // the activations of step i (0-based), applied over (i h, (i+1) h]
  int contactNodes = 0;                      // the most palate-contact nodes seen (contact on)
};

// Forward simulation with known activations; the targets' positions after every step.
inline Truth simulateTruth(const Profile& profile, int steps, double h, const std::vector<inverse::Vec3>& points,
                           const std::vector<std::string>& markers, model::CoupledOptions opt = {},
                           const core::LoadedModel* model = nullptr) {
  const core::LoadedModel& L = model ? *model : templateModel();
  const core::VolumeMesh& mesh = L.components.at("tongue");
  model::CoupledModel m(L, opt);
  m.initialize();
  std::vector<fem::EmbeddedPoint> pts;
  for (const auto& p : points) pts.push_back(fem::EmbeddedPoint::atReferencePosition(mesh, p, 1e-6));
  Truth t;
  auto sample = [&]() {
    std::vector<inverse::Vec3> row;
    for (const auto& p : pts) row.push_back(p.position(m.solver().positions()));
    for (const std::string& mk : markers) {
      const SimTK::Vec3 x = m.markerPosition(mk);
      row.emplace_back(x[0], x[1], x[2]);
    }
    t.traj.times.push_back(m.time());
    t.traj.positions.push_back(row);
  };
  sample();
  for (int i = 0; i < steps; ++i) {
    t.acts.push_back(profile(m, (i + 1) * h));
    m.step(h, t.acts.back());
    if (m.contact()) t.contactNodes = std::max(t.contactNodes, m.contact()->lastReport().activeNodes);
    sample();
  }
  return t;
}

// Smooth bump 0 -> peak -> 0 over [start, start + width] (raised cosine), 0 outside.
inline double bump(double t, double start, double width, double peak) {
  if (t <= start || t >= start + width) return 0;
  return peak * 0.5 * (1 - std::cos(2 * M_PI * (t - start) / width));
}

struct InverseRun {
  std::vector<inverse::ControllerStep> steps;
  std::vector<std::vector<inverse::Vec3>> positions;  // the targets after each step
  std::vector<std::string> exciters;
  Eigen::MatrixXd firstResponse;  // A = J H of the first step's linearisation (targets x exciters)
};

inline InverseRun runInverse(const inverse::Trajectories& traj, int steps, double h, const std::vector<inverse::Vec3>& points,
                      const std::vector<std::string>& markers, inverse::ControllerSettings cs, model::CoupledOptions opt = {},
                      const core::LoadedModel* model = nullptr) {
  const core::LoadedModel& L = model ? *model : templateModel();
  model::CoupledModel m(L, opt);
  m.initialize();
  inverse::InverseController c(m, makeTargets(L.components.at("tongue"), points, markers), traj, cs);
  InverseRun r;
  for (const auto& e : m.exciters().exciters()) r.exciters.push_back(e.name);
  for (int i = 0; i < steps; ++i) {
    r.steps.push_back(c.step(h));
    r.positions.push_back(c.targetPositions());
    if (i == 0) r.firstResponse = c.targetJacobian() * m.excitationResponse();
  }
  return r;
}

// Mean over steps and targets of the distance to the reference positions ref[step + 1].
// `every` > 1: only the steps that end on every every-th sample time (steps every-1,
// 2 every-1, ...).
inline double meanError(const InverseRun& r, const inverse::Trajectories& ref, std::size_t every = 1) {
  double s = 0;
  int n = 0;
  for (std::size_t i = every - 1; i < r.positions.size(); i += every)
    for (std::size_t k = 0; k < r.positions[i].size(); ++k) {
      s += (r.positions[i][k] - ref.positions[i + 1][k]).norm();
      ++n;
    }
  return s / n;
}

// Total variation of the activations: sum over exciters and steps of |a_i - a_{i-1}| (from 0).
inline double totalVariation(const InverseRun& r) {
  double tv = 0;
  std::vector<double> prev(r.exciters.size(), 0.0);
  for (const auto& s : r.steps) {
    for (std::size_t k = 0; k < prev.size(); ++k) tv += std::abs(s.activations[k] - prev[k]);
    prev = s.activations;
  }
  return tv;
}

inline double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace closedloop
