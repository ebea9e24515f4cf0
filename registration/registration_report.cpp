// The registration report: JSON (everything), CSV (errors per component; quality histograms)
// and an SVG histogram of element quality before and after (the first seed's Figure 3).
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "registration/speaker_registration.h"
#include "src/core/atomic_file.h"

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
  // One panel per FE component: template, transferred and repaired bars per bin.
  const int W = 640, H = 300, left = 50, bottom = 40, top = 30;
  std::ostringstream s;
  const int panels = std::max<int>(1, static_cast<int>(r.quality.size()));
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H * panels
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  const char* colours[] = {"#999999", "#e6a03c", "#2a6fb0"};
  int p = 0;
  for (const auto& [name, hs] : r.quality) {
    const int y0 = p * H;
    int maxCount = 1;
    std::size_t bins = 0;
    for (const QualityHistogram& h : hs) {
      bins = std::max(bins, h.counts.size());
      for (int c : h.counts) maxCount = std::max(maxCount, c);
    }
    const double plotW = W - left - 20, plotH = H - bottom - top;
    s << "<text x=\"" << left << "\" y=\"" << y0 + 18 << "\">" << name
      << ": element shape (hex Knupp / tet mean ratio), elements per bin</text>\n";
    s << "<line x1=\"" << left << "\" y1=\"" << y0 + top + plotH << "\" x2=\"" << left + plotW << "\" y2=\"" << y0 + top + plotH
      << "\" stroke=\"black\"/>\n";
    s << "<line x1=\"" << left << "\" y1=\"" << y0 + top << "\" x2=\"" << left << "\" y2=\"" << y0 + top + plotH
      << "\" stroke=\"black\"/>\n";
    s << "<text x=\"" << left - 5 << "\" y=\"" << y0 + top + 4 << "\" text-anchor=\"end\">" << maxCount << "</text>\n";
    s << "<text x=\"" << left - 5 << "\" y=\"" << y0 + top + plotH << "\" text-anchor=\"end\">0</text>\n";
    for (int t = 0; t <= 10; t += 2) {
      const double x = left + plotW * t / 10.0;
      s << "<text x=\"" << x << "\" y=\"" << y0 + top + plotH + 14 << "\" text-anchor=\"middle\">" << t / 10.0 << "</text>\n";
    }
    const double bw = plotW / std::max<std::size_t>(1, bins);
    for (std::size_t k = 0; k < hs.size(); ++k) {
      const QualityHistogram& h = hs[k];
      for (std::size_t b = 0; b < h.counts.size(); ++b) {
        const double hh = plotH * h.counts[b] / maxCount;
        const double x = left + b * bw + k * bw / hs.size();
        s << "<rect x=\"" << num(x, 6) << "\" y=\"" << num(y0 + top + plotH - hh, 6) << "\" width=\"" << num(bw / hs.size(), 6)
          << "\" height=\"" << num(hh, 6) << "\" fill=\"" << colours[k % 3] << "\"/>\n";
      }
      s << "<rect x=\"" << left + 10 << "\" y=\"" << y0 + top + 6 + 14 * k << "\" width=\"10\" height=\"10\" fill=\""
        << colours[k % 3] << "\"/><text x=\"" << left + 24 << "\" y=\"" << y0 + top + 15 + 14 * k << "\">" << h.stage
        << ": mean " << num(h.mean) << ", min " << num(h.min) << ", inverted " << h.inverted << ", under the floor "
        << h.failing << "</text>\n";
    }
    ++p;
  }
  s << "</svg>\n";
  return s.str();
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
