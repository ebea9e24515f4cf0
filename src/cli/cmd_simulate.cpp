// orosim simulate: forward simulation of the coupled tongue + jaw + hyoid (one implicit step
// over FE nodes and body mobilities). Exciter activations from a CSV (piecewise linear in
// time) or constant values ramped in; a ParaView series of the tongue and the bodies,
// trajectories, muscle forces and a run summary out. Formats: docs/file-formats.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "src/cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/io_vtk.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/core/progress.h"
#include "src/model/contact.h"
#include "src/model/coupled_model.h"
#include "src/model/model_airway.h"

namespace orosim::cli {

namespace {

// "GGP=0.3,STY=0.2" -> exciter name / activation pairs.
std::vector<std::pair<std::string, double>> parseActivations(const std::string& text) {
  std::vector<std::pair<std::string, double>> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("--activate: '" + item + "': expected EXCITER=VALUE");
    double a;
    try {
      std::size_t used;
      a = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError("--activate: '" + item + "': expected a number after '='");
    }
    if (!(a >= 0 && a <= 1)) throw InputError("--activate: '" + item + "': activation must be in [0, 1]");
    out.emplace_back(item.substr(0, eq), a);
  }
  return out;
}

// Exciter activations over time: a CSV with a time column (time_s) and one column per
// exciter (unnamed exciters stay 0), values in [0, 1], time strictly increasing.
struct Schedule {
  std::vector<double> t;
  std::vector<std::vector<double>> a;  // per row, one per exciter of the model
  std::vector<double> at(double time) const {
    if (time <= t.front()) return a.front();
    if (time >= t.back()) return a.back();
    const std::size_t k = std::upper_bound(t.begin(), t.end(), time) - t.begin();
    const double w = (time - t[k - 1]) / (t[k] - t[k - 1]);
    std::vector<double> out(a[k].size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = (1 - w) * a[k - 1][i] + w * a[k][i];
    return out;
  }
};

Schedule readExcitations(const std::string& path, const muscles::ExciterSet& ex) {
  const core::CsvTable t = core::readCsv(path);
  const int tc = t.findColumn("time_s");
  if (tc < 0) throw InputError(path + ": no column 'time_s' (the time of each row, in seconds)");
  std::vector<int> map(t.numColumns(), -1);
  for (std::size_t c = 0; c < t.numColumns(); ++c) {
    if (static_cast<int>(c) == tc) continue;
    map[c] = ex.index(t.columns[c]);
    if (map[c] < 0) {
      std::string names;
      for (const auto& e : ex.exciters()) names += (names.empty() ? "" : " ") + e.name;
      throw InputError(path + ": column '" + t.columns[c] + "' is not an exciter of the model (exciters: " + names + ")");
    }
  }
  if (t.numRows() == 0) throw InputError(path + ": no rows (expected at least one time with activations)");
  Schedule s;
  for (std::size_t r = 0; r < t.numRows(); ++r) {
    const std::string where = path + ":" + std::to_string(t.rowLines.at(r));
    const double time = t.rows[r][tc];
    if (!s.t.empty() && !(time > s.t.back()))
      throw InputError(where + ": time " + std::to_string(time) + " s does not increase (previous row: " +
                       std::to_string(s.t.back()) + " s)");
    std::vector<double> a(ex.size(), 0.0);
    for (std::size_t c = 0; c < t.numColumns(); ++c) {
      if (map[c] < 0) continue;
      const double v = t.rows[r][c];
      if (!(v >= 0 && v <= 1))
        throw InputError(where + ": column '" + t.columns[c] + "': activation " + std::to_string(v) + " outside [0, 1]");
      a[map[c]] = v;
    }
    s.t.push_back(time);
    s.a.push_back(a);
  }
  return s;
}

core::TriMesh transformed(const core::TriMesh& rest, const core::Vec3& restOrigin, const SimTK::Transform& X) {
  core::TriMesh m = rest;
  for (core::Vec3& v : m.vertices) {
    const SimTK::Vec3 p = X * SimTK::Vec3(v[0] - restOrigin[0], v[1] - restOrigin[1], v[2] - restOrigin[2]);
    v = core::Vec3(p[0], p[1], p[2]) * 1e3;
  }
  return m;
}

}  // namespace

Command addSimulateCommand(CLI::App& app) {
  struct Opts {
    std::string model, out, activate, excitations, gravity = "upright";
    double duration = 0.3, step = 0.01, ramp = 0.1;
    int every = 1;
    bool contact = false, trapezoidal = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("simulate", "Forward simulation of the coupled tongue, jaw and hyoid: exciter "
                                                 "activations in; VTU/PVD series, trajectories, muscle forces and a summary out");
  sub->add_option("model,--model", o->model, "Model file (model.json)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--excitations", o->excitations, "CSV of exciter activations over time (time_s, EXCITER...)")
      ->check(CLI::ExistingFile);
  sub->add_option("--activate", o->activate, "Constant activations ramped in, e.g. GGP=0.3,AD=0.1");
  sub->add_option("--duration", o->duration, "Simulated time, s")->check(CLI::PositiveNumber);
  sub->add_option("--step", o->step, "Time step, s")->check(CLI::PositiveNumber);
  sub->add_option("--ramp", o->ramp, "Ramp time of --activate, s")->check(CLI::NonNegativeNumber);
  sub->add_option("--every", o->every, "Write the 3D series every N steps")->check(CLI::PositiveNumber);
  sub->add_option("--gravity", o->gravity, "upright (-z), supine (MRI: -x, the head lying on its back) or off")
      ->check(CLI::IsMember({"upright", "supine", "off"}));
  sub->add_flag("--contact", o->contact, "Tongue-palate contact (penalty inside the step)");
  sub->add_flag("--trapezoidal", o->trapezoidal, "Trapezoidal rule instead of backward Euler");
  return {sub, [o]() {
            if (!o->excitations.empty() && !o->activate.empty())
              throw InputError("simulate: give --excitations or --activate, not both");
            const core::LoadedModel L = core::loadModel(o->model);
            model::CoupledOptions opt;
            opt.gravity = model::gravityForPosture(o->gravity, L.spec.gravity);
            opt.contact = o->contact;
            if (o->trapezoidal) opt.solver.integrator = fem::Integrator::Trapezoidal;
            model::CoupledModel m(L, opt);
            m.initialize();
            const muscles::ExciterSet& ex = m.exciters();
            Schedule sched;
            if (!o->excitations.empty()) {
              sched = readExcitations(o->excitations, ex);
            } else {
              std::vector<double> a(ex.size(), 0.0);
              for (const auto& [name, v] : parseActivations(o->activate)) {
                const int k = ex.index(name);
                if (k < 0) throw InputError("--activate: '" + name + "' is not an exciter of " + o->model);
                a[k] = v;
              }
              const std::vector<double> zero(ex.size(), 0.0);
              if (o->ramp > 0) {
                sched.t = {0.0, o->ramp};
                sched.a = {zero, a};
              } else {
                sched.t = {0.0};
                sched.a = {a};
              }
            }
            namespace fs = std::filesystem;
            // Everything is written into a fresh temporary directory renamed into place at the
            // end: a failed run leaves no half-written output that looks whole.
            core::StagedDirectory staged(o->out, "summary.json", "simulate");  // written as OUT.partial, renamed at the end
            const fs::path tmp(staged.path());
            const int steps = static_cast<int>(std::lround(o->duration / o->step));
            std::vector<core::PvdEntry> series;
            core::VolumeMesh frame = L.components.at(m.tongueName());
            const fem::Vector x0 = m.tongue().restPositions();
            std::vector<std::pair<std::string, const core::TriMesh*>> bodyMeshes;
            for (const core::BodySpec& b : L.spec.bodies)
              if (!b.fixed && L.bodySurfaces.count(b.name)) bodyMeshes.emplace_back(b.name, &L.bodySurfaces.at(b.name));
            // The skinned airway (when the model has one): follows the tongue nodes and the
            // body frames; its area function at 20 centreline planes, lips first, every step.
            model::ModelAirway airwaySkin(L, m);
            core::CsvTable areas;
            if (airwaySkin.enabled()) areas = airwaySkin.table();
            auto updateSkin = [&]() {
              if (!airwaySkin.enabled()) return;
              std::vector<double> row{m.time()};
              for (double a : airwaySkin.update(m)) row.push_back(a);
              areas.rows.push_back(row);
            };
            auto writeFrame = [&](int i) {
              core::Field disp{3, {}};
              for (int n = 0; n < m.tongue().numNodes(); ++n) {
                frame.nodes[n] = m.solver().position(n) * 1e3;
                for (int c = 0; c < 3; ++c) disp.values.push_back((m.solver().position(n)[c] - x0[3 * n + c]) * 1e3);
              }
              frame.pointData["displacement_mm"] = disp;
              const std::string name = "tongue_" + std::to_string(i) + ".vtu";
              core::writeVtu((tmp / name).string(), frame, "mm");
              series.push_back({m.time(), name, 0});
              int part = 1;
              if (airwaySkin.enabled()) {
                core::TriMesh air = airwaySkin.surface();
                for (core::Vec3& v : air.vertices) v *= 1e3;
                const std::string file = "airway_" + std::to_string(i) + ".vtp";
                core::writeVtp((tmp / file).string(), air, "mm");
                series.push_back({m.time(), file, part++});
              }
              for (const auto& [bn, mesh] : bodyMeshes) {
                const std::string file = bn + "_" + std::to_string(i) + ".vtp";
                core::writeVtp((tmp / file).string(), transformed(*mesh, L.spec.body(bn)->com, m.bodyPose(bn)), "mm");
                series.push_back({m.time(), file, part++});
              }
            };
            // Trajectory tables (mm, mm/s, N).
            core::CsvTable markers, poses, forces, acts;
            for (auto* t : {&markers, &poses, &forces, &acts}) t->columns.push_back("time_s");
            for (auto* t : {&markers, &poses}) t->comments.push_back("unit: mm");
            forces.comments.push_back("unit: N (tension) and activation 0..1");
            for (const auto& [name, mk] : m.rigid().markers())
              for (const char* q : {"x", "y", "z", "vx", "vy", "vz"}) markers.columns.push_back(name + "_" + q);
            for (const auto& [bn, mesh] : bodyMeshes)
              for (const char* q : {"x", "y", "z", "rx", "ry", "rz"}) poses.columns.push_back(bn + "_" + q);
            poses.comments.push_back("body frame origin (mm) and body-fixed XYZ rotation angles (rad) from the rest pose");
            for (const auto& mu : m.muscles()) {
              forces.columns.push_back(mu->params().name + "_tension");
              forces.columns.push_back(mu->params().name + "_activation");
            }
            for (const auto& e : ex.exciters()) acts.columns.push_back(e.name);
            auto record = [&]() {
              m.rigid().system.realize(m.state(), SimTK::Stage::Dynamics);
              std::vector<double> r{m.time()}, p{m.time()}, f{m.time()}, a{m.time()};
              for (const auto& [name, mk] : m.rigid().markers()) {
                const SimTK::Vec3 x = m.markerPosition(name), v = m.markerVelocity(name);
                for (int c = 0; c < 3; ++c) r.push_back(x[c] * 1e3);
                for (int c = 0; c < 3; ++c) r.push_back(v[c] * 1e3);
              }
              for (const auto& [bn, mesh] : bodyMeshes) {
                const SimTK::Transform X = m.bodyPose(bn);
                const SimTK::Vec3 ang = X.R().convertRotationToBodyFixedXYZ();
                for (int c = 0; c < 3; ++c) p.push_back(X.p()[c] * 1e3);
                for (int c = 0; c < 3; ++c) p.push_back(ang[c]);
              }
              for (const auto& mu : m.muscles()) {
                f.push_back(mu->getTension(m.state()));
                f.push_back(mu->getActivation(m.state()));
              }
              for (double v : m.activations()) a.push_back(v);
              markers.rows.push_back(r);
              poses.rows.push_back(p);
              forces.rows.push_back(f);
              acts.rows.push_back(a);
            };
            m.setActivations(sched.at(0.0));
            updateSkin();
            writeFrame(0);
            record();
            const double E0 = m.energy();
            core::Progress bar("simulate", steps);
            model::StepStats total;
            double wall = 0, maxPen = 0;
            int contactNodes = 0;
            for (int i = 1; i <= steps; ++i) {
              const model::StepStats s = m.step(o->step, sched.at(i * o->step));
              total.newtonIterations += s.newtonIterations;
              total.factorizations += s.factorizations;
              total.retries += s.retries;
              total.volumeError = std::max(total.volumeError, s.volumeError);
              total.constraintError = std::max(total.constraintError, s.constraintError);
              wall += s.wallSeconds;
              if (m.contact()) {
                maxPen = std::max(maxPen, m.contact()->lastReport().maxPenetration);
                contactNodes = std::max(contactNodes, m.contact()->lastReport().activeNodes);
              }
              updateSkin();
              if (i % o->every == 0 || i == steps) writeFrame(i);
              record();
              bar.update(i);
            }
            bar.finish();
            core::writePvd((tmp / "model.pvd").string(), series);
            core::writeCsv((tmp / "markers.csv").string(), markers);
            core::writeCsv((tmp / "bodies.csv").string(), poses);
            core::writeCsv((tmp / "muscles.csv").string(), forces);
            core::writeCsv((tmp / "activations.csv").string(), acts);
            if (airwaySkin.enabled()) core::writeCsv((tmp / "area_function.csv").string(), areas);
            double maxDisp = 0;
            for (int n = 0; n < m.tongue().numNodes(); ++n)
              maxDisp = std::max(maxDisp, (m.solver().position(n) - x0.segment<3>(3 * n)).norm());
            nlohmann::ordered_json j{{"model", o->model},
                                     {"steps", steps},
                                     {"step_s", o->step},
                                     {"integrator", o->trapezoidal ? "trapezoidal" : "backward-euler"},
                                     {"gravity", o->gravity},
                                     {"newton_iterations_per_step", double(total.newtonIterations) / steps},
                                     {"factorisations_per_step", double(total.factorizations) / steps},
                                     {"step_retries", total.retries},
                                     {"wall_time_s", wall},
                                     {"max_element_volume_error", total.volumeError},
                                     {"max_constraint_error_m", total.constraintError},
                                     {"energy_start_J", E0},
                                     {"energy_end_J", m.energy()},
                                     {"max_tongue_displacement_mm", maxDisp * 1e3}};
            if (m.contact()) {
              j["contact_max_penetration_mm"] = maxPen * 1e3;
              j["contact_max_active_nodes"] = contactNodes;
            }
            core::writeFileAtomic((tmp / "summary.json").string(), j.dump(2) + "\n");
            staged.commit();
            core::logInfo() << "simulated " << o->duration << " s in " << wall << " s wall: max tongue displacement "
                            << maxDisp * 1e3 << " mm; " << o->out << "/model.pvd";
            return 0;
          }};
}

}  // namespace orosim::cli
