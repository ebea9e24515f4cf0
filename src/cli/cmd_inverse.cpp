// orosim inverse: the activations that make the model's tissue points and body markers
// follow measured trajectories (inverse/controller.h), with the tracking error per target
// and per frame. Formats: docs/inverse.md.
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "inverse/controller.h"
#include "src/cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/io_vtk.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/core/progress.h"

namespace orosim::cli {

namespace {

struct TargetFile {
  std::vector<inverse::Target> targets;
  inverse::Trajectories trajectories;
};

// Columns time_s, then NAME_x, NAME_y, NAME_z per target (mm). NAME "marker:M" tracks the
// body marker M; any other NAME is a tongue material point whose first-row position is its
// reference (rest-model) position.
TargetFile readTargets(const std::string& path, const core::LoadedModel& L, const std::string& tongue) {
  const core::CsvTable t = core::readCsv(path);
  const std::string unit = t.metadata("unit");
  const double s = unit.empty() ? 1e-3 : core::unitToMetres(unit, path);
  const int tc = t.findColumn("time_s");
  if (tc < 0) throw InputError(path + ": no column 'time_s'");
  if (t.numRows() < 2) throw InputError(path + ": at least two rows (times) of target positions are needed");
  TargetFile out;
  std::vector<std::array<int, 3>> cols;
  for (std::size_t c = 0; c < t.numColumns(); ++c) {
    if (static_cast<int>(c) == tc) continue;
    const std::string& name = t.columns[c];
    if (name.size() < 3 || name.compare(name.size() - 2, 2, "_x") != 0) {
      if (name.size() >= 3 && (name.compare(name.size() - 2, 2, "_y") == 0 || name.compare(name.size() - 2, 2, "_z") == 0))
        continue;
      throw InputError(path + ": column '" + name + "': expected time_s or NAME_x, NAME_y, NAME_z per target");
    }
    const std::string base = name.substr(0, name.size() - 2);
    const int cy = t.findColumn(base + "_y"), cz = t.findColumn(base + "_z");
    if (cy < 0 || cz < 0) throw InputError(path + ": target '" + base + "' needs columns " + base + "_y and " + base + "_z");
    cols.push_back({static_cast<int>(c), cy, cz});
    inverse::Target g;
    g.name = base;
    if (base.rfind("marker:", 0) == 0) {
      g.kind = inverse::Target::Kind::Marker;
      g.marker = base.substr(7);
    } else {
      const core::Vec3 X(t.rows[0][c] * s, t.rows[0][cy] * s, t.rows[0][cz] * s);
      try {
        g.point = std::make_unique<fem::EmbeddedPoint>(
            fem::EmbeddedPoint::atReferencePosition(L.components.at(tongue), X, 1e-3));
      } catch (const InputError&) {
        throw InputError(path + ":" + std::to_string(t.rowLines.at(0)) + ": target '" + base +
                         "': its first position is not inside the model's tongue (reference positions are the first row)");
      }
    }
    out.targets.push_back(std::move(g));
  }
  if (out.targets.empty()) throw InputError(path + ": no target columns");
  for (std::size_t r = 0; r < t.numRows(); ++r) {
    const double time = t.rows[r][tc];
    if (!out.trajectories.times.empty() && !(time > out.trajectories.times.back()))
      throw InputError(path + ":" + std::to_string(t.rowLines.at(r)) + ": time does not increase");
    std::vector<inverse::Vec3> row;
    for (const auto& c : cols) row.emplace_back(t.rows[r][c[0]] * s, t.rows[r][c[1]] * s, t.rows[r][c[2]] * s);
    out.trajectories.times.push_back(time);
    out.trajectories.positions.push_back(row);
  }
  return out;
}

}  // namespace

Command addInverseCommand(CLI::App& app) {
  struct Opts {
    std::string model, targets, out, qp = "ipopt", gravity = "upright";
    double step = 0.01, duration = 0, wa = -1, wd = -1;
    int every = 1;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("inverse", "Inverse simulation: exciter activations that make the model's tissue points "
                                                "and markers follow measured trajectories");
  sub->add_option("model,--model", o->model, "Model file (model.json)")->required()->check(CLI::ExistingFile);
  sub->add_option("--targets", o->targets, "CSV of target positions over time (docs/inverse.md)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--step", o->step, "Time step, s")->check(CLI::PositiveNumber);
  sub->add_option("--duration", o->duration, "Simulated time, s (default: the targets' time span)")->check(CLI::NonNegativeNumber);
  sub->add_option("--qp", o->qp, "QP solver")->check(CLI::IsMember({"ipopt", "boxqp"}));
  sub->add_option("--activation-weight", o->wa, "wa (default 1e-4)");
  sub->add_option("--damping-weight", o->wd, "wd, s^2 (default 1e-7)");
  sub->add_option("--every", o->every, "Write the tongue VTU series every N steps")->check(CLI::PositiveNumber);
  sub->add_option("--gravity", o->gravity, "upright (the model file's), supine (MRI: -x) or off")
      ->check(CLI::IsMember({"upright", "supine", "off"}));
  return {sub, [o]() {
            const core::LoadedModel L = core::loadModel(o->model);
            model::CoupledOptions opt;
            opt.gravity = model::gravityForPosture(o->gravity, L.spec.gravity);
            model::CoupledModel m(L, opt);
            m.initialize();
            TargetFile tf = readTargets(o->targets, L, m.tongueName());
            const double span = tf.trajectories.times.back() - tf.trajectories.times.front();
            const double T = o->duration > 0 ? o->duration : span;
            const int steps = static_cast<int>(std::lround(T / o->step));
            if (steps < 1) throw InputError(o->targets + ": the targets span less than one step");
            inverse::ControllerSettings cs;
            cs.solver = o->qp == "boxqp" ? inverse::QpSolver::BoxQp : inverse::QpSolver::Ipopt;
            if (o->wa >= 0) cs.activationWeight = o->wa;
            if (o->wd >= 0) cs.dampingWeight = o->wd;
            std::vector<std::string> names;
            for (const auto& g : tf.targets) names.push_back(g.name);
            // The controller's clock starts at the targets' first time.
            const double t0 = tf.trajectories.times.front();
            for (double& t : tf.trajectories.times) t -= t0;
            inverse::InverseController c(m, std::move(tf.targets), tf.trajectories, cs);
            namespace fs = std::filesystem;
            core::StagedDirectory staged(o->out, "summary.json", "inverse");  // written as OUT.partial, renamed at the end
            const fs::path tmp(staged.path());
            core::CsvTable acts, errs;
            acts.columns = {"time_s"};
            for (const auto& e : m.exciters().exciters()) acts.columns.push_back(e.name);
            errs.comments = {"unit: mm (distance of each target to its trajectory after each step)"};
            errs.columns = {"time_s"};
            for (const auto& n : names) errs.columns.push_back(n);
            errs.columns.push_back("rms");
            std::vector<core::PvdEntry> series;
            core::VolumeMesh frame = L.components.at(m.tongueName());
            auto writeFrame = [&](int i) {
              for (int n = 0; n < m.tongue().numNodes(); ++n) frame.nodes[n] = m.solver().position(n) * 1e3;
              const std::string name = "tongue_" + std::to_string(i) + ".vtu";
              core::writeVtu((tmp / name).string(), frame, "mm");
              series.push_back({m.time() + t0, name, 0});
            };
            writeFrame(0);
            core::Progress bar("inverse", steps);
            double sum = 0, sum2 = 0, worst = 0;
            int iterations = 0;
            for (int i = 1; i <= steps; ++i) {
              const inverse::ControllerStep s = c.step(o->step);
              iterations += s.iterations;
              std::vector<double> a{s.time + t0};
              a.insert(a.end(), s.activations.begin(), s.activations.end());
              acts.rows.push_back(a);
              std::vector<double> e{s.time + t0};
              const std::vector<inverse::Vec3> x = c.targetPositions();
              for (std::size_t k = 0; k < x.size(); ++k) {
                const double d = (x[k] - tf.trajectories.position(k, s.time)).norm() * 1e3;
                e.push_back(d);
                sum += d;
                sum2 += d * d;
                worst = std::max(worst, d);
              }
              e.push_back(s.trackingError * 1e3);
              errs.rows.push_back(e);
              if (i % o->every == 0 || i == steps) writeFrame(i);
              bar.update(i);
            }
            bar.finish();
            const double n = double(steps) * names.size();
            const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
            core::writeCsv((tmp / "activations.csv").string(), acts);
            core::writeCsv((tmp / "tracking_error.csv").string(), errs);
            core::writePvd((tmp / "tongue.pvd").string(), series);
            nlohmann::ordered_json j{{"model", o->model},
                                     {"targets", o->targets},
                                     {"steps", steps},
                                     {"step_s", o->step},
                                     {"qp", o->qp},
                                     {"iterations_per_step", double(iterations) / steps},
                                     {"tracking_error_mean_mm", mean},
                                     {"tracking_error_std_mm", sd},
                                     {"tracking_error_max_mm", worst}};
            core::writeFileAtomic((tmp / "summary.json").string(), j.dump(2) + "\n");
            staged.commit();
            core::logInfo() << "inverse: " << steps << " steps, tracking error " << mean << " +- " << sd << " mm (max " << worst
                            << " mm); " << o->out;
            return 0;
          }};
}

}  // namespace orosim::cli
