// The registration report: JSON (everything), CSV (errors per component; quality histograms)
// and an SVG histogram of element quality before and after (the first seed's Figure 3).
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "registration/speaker_registration.h"
#include "src/core/atomic_file.h"
#include "src/core/svg_plot.h"

namespace orosim::registration {

namespace {

nlohmann::json distanceJson(const DistanceSummary& d) {
  return {{"mean_mm", d.mean}, {"std_mm", d.std}, {"max_mm", d.max}, {"samples", d.samples}};
}

std::string num(double x, int prec = 4) {
  std::ostringstream s;
  s << std::setprecision(prec) << x;
  return s.str();
}

std::string svgHistogram(const RegistrationReport& r) {
  // One panel per FE component: the template, transferred and repaired histograms as steps.
  core::svg::Figure f;
  f.plotWidth = 570;
  f.plotHeight = 200;
  f.marginLeft = 60;
  f.marginTop = 30;
  f.xmlDeclaration = true;
  const char* colours[] = {"#999999", "#e6a03c", "#2a6fb0"};
  for (const auto& [name, hs] : r.quality) {
    core::svg::Panel p;
    p.title = name + ": element shape (hex Knupp / tet mean ratio), elements per bin";
    p.x.label = "element shape";
    p.x.lo = 0;
    p.x.hi = 1;
    p.y.label = "elements";
    for (std::size_t k = 0; k < hs.size(); ++k) {
      const QualityHistogram& h = hs[k];
      core::svg::Series s;
      s.style = core::svg::Style::Step;
      s.colour = colours[k % 3];
      s.width = 1.8;
      for (std::size_t b = 0; b <= h.counts.size(); ++b) s.x.push_back(b * h.bin);
      s.y.assign(h.counts.begin(), h.counts.end());
      s.label = h.stage + ": mean " + num(h.mean) + ", min " + num(h.min) + ", inverted " + std::to_string(h.inverted) +
                ", under the floor " + std::to_string(h.failing);
      p.series.push_back(std::move(s));
    }
    p.legend = core::svg::Legend::Below;
    f.panels.push_back(std::move(p));
  }
  return core::svg::render(f);
}

}  // namespace

std::string registrationReportJson(const RegistrationReport& r) {
  nlohmann::json j;
  j["format"] = "orosim-registration-report";
  j["version"] = 1;
  j["template"] = r.templatePath;
  j["speaker"] = r.speaker;
  j["unit"] = "mm";
  j["error_measure"] = "symmetric surface distance: vertex-to-surface distances both ways pooled (partial targets: "
                       "target to model only)";
  nlohmann::json comps = nlohmann::json::array();
  for (const ComponentReport& c : r.components)
    comps.push_back({{"name", c.name}, {"file", c.file}, {"method", c.method}, {"partial", c.partial},
                     {"template_vertices", c.templateVertices}, {"target_vertices", c.targetVertices},
                     {"before", distanceJson(c.before)}, {"correspondence", distanceJson(c.correspondence)}, {"transferred", distanceJson(c.transferred)},
                     {"registered", distanceJson(c.after)}, {"iterations", c.iterations}, {"detail", c.detail}});
  j["components"] = comps;
  nlohmann::json groups = nlohmann::json::array();
  for (const SubgroupReport& g : r.subgroups)
    groups.push_back({{"name", g.name}, {"members", g.members}, {"vertices", g.vertices}, {"correspondences", g.correspondences},
                      {"links", g.links}, {"iterations", g.iterations}, {"correspondence_rms_mm", g.correspondenceRms},
                      {"energy_first", g.energyFirst}, {"energy_last", g.energyLast}});
  j["subgroups"] = groups;
  nlohmann::json q = nlohmann::json::object();
  for (const auto& [name, hs] : r.quality) {
    nlohmann::json a = nlohmann::json::array();
    for (const QualityHistogram& h : hs)
      a.push_back({{"stage", h.stage}, {"bin", h.bin}, {"counts", h.counts}, {"mean_shape", h.mean}, {"min_shape", h.min},
                   {"inverted", h.inverted}, {"under_floor", h.failing}, {"elements", h.elements}});
    q[name] = a;
  }
  j["element_quality"] = q;
  nlohmann::json rp = nlohmann::json::object();
  for (const auto& [name, m] : r.repair)
    rp[name] = {{"failing_before", m.failingBefore}, {"failing_after", m.failingAfter}, {"sweeps", m.sweeps},
                {"node_moves", m.nodeMoves}, {"patch_smoothings", m.patchSmoothings},
                {"max_surface_distance_mm", m.maxSurfaceDistance}};
  j["repair"] = rp;
  const FunctionalityTransferReport& f = r.functionality;
  j["functionality"] = {{"bundles", f.bundles},         {"fibre_fields", f.fibreFields},   {"fibre_elements", f.fibreElements},
                        {"muscles", f.muscles},         {"via_points", f.viaPoints},       {"markers", f.markers},
                        {"landmarks", f.landmarks},     {"joints", f.joints},              {"attachments", f.attachments},
                        {"exciters", f.exciters},       {"point_set_points", f.pointSetPoints},
                        {"centreline_points", f.centrelinePoints}, {"surfaces", f.surfaces},
                        {"max_muscle_length_change", f.maxMuscleLengthChange}};
  const Similarity& s = r.preAlignment;
  const auto degrees = [](const Eigen::Matrix3d& R) { return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI; };
  j["pre_alignment"] = {{"scale", s.s},
                        {"translation_mm", {s.t[0], s.t[1], s.t[2]}},
                        {"rotation_deg", degrees(s.R)},
                        {"candidates", r.preAlignmentCandidates},
                        {"start_rotation_deg", degrees(r.preAlignmentStart.R)}};
  j["warnings"] = r.warnings;
  j["seconds"] = r.seconds;
  nlohmann::json seed = nlohmann::json::array();
  for (const SeedError& e : seedTable2())
    seed.push_back({{"speaker", e.speaker}, {"structure", e.structure}, {"mean_mm", e.mean}, {"std_mm", e.std}});
  j["seed_table2"] = seed;
  return j.dump(2) + "\n";
}

void writeRegistrationReport(const RegistrationReport& r, const std::string& dir) {
  namespace fs = std::filesystem;
  const auto path = [&](const std::string& f) { return (fs::path(dir) / f).string(); };
  std::ostringstream csv;
  csv << "# registration error per component, mm (symmetric surface distance; partial: target to model)\n";
  csv << "component,method,partial,before_mean,before_std,correspondence_mean,correspondence_std,registered_mean,"
         "registered_std,registered_max,iterations\n";
  for (const ComponentReport& c : r.components)
    csv << c.name << ',' << c.method << ',' << (c.partial ? 1 : 0) << ',' << num(c.before.mean, 6) << ',' << num(c.before.std, 6)
        << ',' << num(c.correspondence.mean, 6) << ',' << num(c.correspondence.std, 6) << ',' << num(c.after.mean, 6) << ','
        << num(c.after.std, 6) << ',' << num(c.after.max, 6) << ',' << c.iterations << '\n';
  core::writeFileAtomic(path("registration_errors.csv"), csv.str());
  std::ostringstream q;
  q << "# element shape histogram per FE component and stage (bin lower edge, count)\n";
  q << "component,stage,bin_low,bin_high,count\n";
  for (const auto& [name, hs] : r.quality)
    for (const QualityHistogram& h : hs)
      for (std::size_t b = 0; b < h.counts.size(); ++b)
        q << name << ',' << h.stage << ',' << num(b * h.bin, 6) << ',' << num((b + 1) * h.bin, 6) << ',' << h.counts[b] << '\n';
  core::writeFileAtomic(path("element_quality.csv"), q.str());
  core::writeFileAtomic(path("element_quality.svg"), svgHistogram(r));
  core::writeFileAtomic(path("registration.json"), registrationReportJson(r));
}

}  // namespace orosim::registration
