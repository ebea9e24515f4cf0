#include "tests/run/report_fixture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace orosim::test {

namespace {

using Json = nlohmann::ordered_json;

const std::vector<std::string> kExciters = {"GGA", "GGM", "GGP", "HG", "STY", "VERTA", "VERTM", "VERTP", "TRANSA",
                                            "TRANSM", "TRANSP", "IL", "SL", "GH", "MH", "AT", "MT", "PT",
                                            "SM", "DM", "MP", "SP", "IP", "AD", "PD", "SH", "IH"};

// Activation of exciter k at time t: a burst per exciter; IH stays at 0 (a constant course).
double activation(int k, double t, double phase) {
  if (kExciters[k] == "IH") return 0.0;
  const double centre = 0.08 + 0.031 * ((k * 7) % 27), width = 0.09 + 0.01 * (k % 4);
  const double amp = 0.25 + 0.6 * std::fmod(k * 0.61803398875, 1.0);
  return std::clamp(0.013 + amp * std::exp(-std::pow((t - centre - phase) / width, 2)), 0.0, 1.0);
}

Json histogram(double mean, double spread, int elements, int inverted) {
  Json edges = Json::array(), counts = Json::array();
  for (int b = 0; b <= 20; ++b) edges.push_back(b / 20.0);
  double lo = 1;
  for (int b = 0; b < 20; ++b) {
    const double x = (b + 0.5) / 20.0, w = std::exp(-std::pow((x - mean) / spread, 2));
    const int c = static_cast<int>(std::round(elements * 0.05 / (spread * 1.7725) * w));
    counts.push_back(c);
    if (c > 0) lo = std::min(lo, b / 20.0);
  }
  return {{"mean", mean}, {"min", lo + 0.0123}, {"inverted", inverted}, {"edges", edges}, {"counts", counts}};
}

// An outline in the midsagittal plane (mm): an ellipse arc around (cx, cz).
Json arc(double cx, double cz, double rx, double rz, double a0, double a1, int n) {
  Json pl = Json::array();
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / (n - 1);
    pl.push_back({cx + rx * std::cos(a), cz + rz * std::sin(a)});
  }
  return pl;
}

}  // namespace

std::string fixtureWav() {
  const int rate = 8000, n = 400;
  std::string w;
  auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) w += static_cast<char>((v >> (8 * i)) & 255); };
  auto u16 = [&](uint16_t v) { w += static_cast<char>(v & 255), w += static_cast<char>(v >> 8); };
  w += "RIFF";
  u32(36 + 2 * n);
  w += "WAVEfmt ";
  u32(16), u16(1), u16(1), u32(rate), u32(2 * rate), u16(2), u16(16);
  w += "data";
  u32(2 * n);
  for (int i = 0; i < n; ++i) u16(static_cast<uint16_t>(static_cast<int16_t>(8000 * std::sin(2 * M_PI * 200 * i / rate))));
  return w;
}

FixtureOptions speakerB(const std::string& name) {
  FixtureOptions o;
  o.name = name;
  o.scale = 1.12;
  o.phase = 0.06;
  return o;
}

Json reportFixture(const FixtureOptions& o) {
  Json r;
  r["format"] = "orosim-results";
  r["version"] = 1;
  r["orosim_version"] = "0.1.0";
  const int frames = 26;
  Json times = Json::array();
  for (int i = 0; i < frames; ++i) times.push_back(i * 0.0384615384615);
  struct Key {
    const char* label;
    int frame;
  };
  const std::vector<Key> keys = {{"@", 8}, {"i", 10}, {"s", 14}, {"\xca\x83", 23}};  // the last: U+0283 (esh)
  Json keyFrames = Json::array();
  for (const Key& k : keys) keyFrames.push_back({{"label", k.label}, {"frame", k.frame}, {"time_s", times[k.frame - 1]}});
  r["speaker"] = {{"name", o.name}, {"dataset", "data/speakers/" + o.name}, {"utterance", "a geese"}, {"frames", frames},
                  {"times_s", times}, {"key_frames", keyFrames}};
  r["config"] = {{"registration", {{"cpd_beta_mm", 12.5}, {"cpd_lambda", 3}, {"asap_iterations", 40}}},
                 {"motion", {{"source", "tagged"}, {"spatial_average_mm", 2}}},
                 {"inverse", {{"step_s", 0.01}, {"activation_weight", 0.001}, {"damping_weight", 0.01}, {"backend", "box"}}},
                 {"acoustics", {{"tension", 0.8}, {"subglottal_pressure_pa", 800}, {"area_floor_mm2", 1.0}}}};
  r["inputs"] = {{"template", "fnv:9f2a61c3b0d4e517:4193280"},
                 {"files", {{"surfaces/tf01/tongue.obj", "fnv:0b1c2d3e4f506172:183442"},
                            {"cine/tf01.nii.gz", "fnv:a1b2c3d4e5f60718:2211321"},
                            {"tagged/axial_01.nii.gz", "fnv:1122334455667788:95012"},
                            {"dataset.json", "fnv:8877665544332211:1204"}}}};
  Json stages = Json::array();
  const char* names[] = {"check", "register", "motion", "inverse", "acoustics", "report"};
  const double secs[] = {0.412, 61.83, 22.4, 154.27, 8.91, 0.33};
  for (int i = 0; i < 6; ++i)
    stages.push_back({{"name", names[i]}, {"key", "fnv:" + std::to_string(1000003 * (i + 7))}, {"seconds", secs[i]}, {"cached", i < 2}});
  r["stages"] = stages;
  // Registration (the first seed's Table 2 in shape).
  Json comps = Json::array();
  const char* comp[] = {"tongue", "mandible", "hyoid", "maxilla", "palate", "airway"};
  for (int i = 0; i < 6; ++i) {
    const double s = o.scale * (1 + 0.137 * i);
    comps.push_back({{"name", comp[i]}, {"method", i == 0 ? "cpd+asap" : (i == 5 ? "skinning" : "cpd")}, {"partial", i == 4},
                     {"before_mean_mm", 3.2174 * s}, {"before_std_mm", 1.90318 * s}, {"after_mean_mm", 0.61297 * s},
                     {"after_std_mm", 0.40153 * s}, {"after_max_mm", 2.31874 * s}});
  }
  Json quality = Json::array();
  quality.push_back({{"component", "tongue"}, {"measure", "hex Knupp shape"}, {"template", histogram(0.7312, 0.12, 946, 0)},
                     {"registered", histogram(0.6847 * o.scale, 0.15, 946, 0)}});
  quality.push_back({{"component", "airway"}, {"measure", "tet mean ratio"}, {"template", histogram(0.8123, 0.09, 2210, 0)},
                     {"registered", histogram(0.7719, 0.11, 2210, 1)}});
  r["registration"] = {{"components", comps}, {"quality", quality}};
  // Tracking.
  Json kf = Json::array();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double m = 0.81234 + 0.1731 * i * o.scale;
    Json e = {{"label", keys[i].label}, {"frame", keys[i].frame}, {"time_s", times[keys[i].frame - 1]},
              {"tongue", {{"n", 37}, {"mean_mm", m}, {"std_mm", 0.3129 + 0.021 * i}, {"max_mm", 1.9 * m}}}};
    e["jaw"] = o.jaw ? Json{{"n", 4}, {"mean_mm", 0.2417 + 0.05 * i}, {"std_mm", 0.0712}, {"max_mm", 0.3991 + 0.05 * i}} : Json();
    kf.push_back(e);
  }
  Json ot = {{"time_s", Json::array()}, {"tongue_rms_mm", Json::array()}, {"jaw_rms_mm", o.jaw ? Json::array() : Json()}};
  const int steps = 101;
  for (int i = 0; i < steps; ++i) {
    const double t = i * 0.01;
    ot["time_s"].push_back(t);
    ot["tongue_rms_mm"].push_back(0.9 + 0.35 * std::sin(7.1 * t + o.phase) * o.scale);
    if (o.jaw) ot["jaw_rms_mm"].push_back(0.3 + 0.1 * std::cos(5.3 * t));
  }
  r["tracking"] = {{"tongue_mean_mm", 1.04721 * o.scale}, {"tongue_std_mm", 0.51283}, {"jaw_mean_mm", o.jaw ? Json(0.30917) : Json()},
                   {"jaw_std_mm", o.jaw ? Json(0.09911) : Json()}, {"max_mm", 2.91822 * o.scale}, {"key_frames", kf}, {"over_time", ot}};
  // Activations.
  Json at = Json::array(), values = Json::array();
  for (int i = 0; i < steps; ++i) {
    at.push_back(i * 0.01);
    Json row = Json::array();
    for (int k = 0; k < 27; ++k) row.push_back(activation(k, i * 0.01, o.phase));
    values.push_back(row);
  }
  Json perPhoneme = Json::array();
  for (const Key& k : keys) {
    const double t = times[k.frame - 1].get<double>();
    Json act = Json::array(), v = Json::array();
    for (int e = 0; e < 27; ++e) {
      const double a = activation(e, t, o.phase);
      v.push_back(a);
      if (a >= 0.05) act.push_back(kExciters[e]);
    }
    perPhoneme.push_back({{"label", k.label}, {"frame", k.frame}, {"time_s", t}, {"active", act}, {"values", v}});
  }
  r["activations"] = {{"exciters", kExciters}, {"time_s", at}, {"values", values}, {"per_phoneme", perPhoneme}};
  // Area function and formants at the vowel TFs (@ and i).
  Json vowels = Json::array(), fv = Json::array();
  double errSum = 0;
  int errN = 0;
  for (int vi = 0; vi < 2; ++vi) {
    const Key& k = keys[vi];
    Json sim = Json::array(), meas = Json::array();
    for (int p = 0; p < 20; ++p) {
      const double x = p / 19.0;
      const double base = vi == 0 ? 180 + 120 * std::sin(M_PI * x) : 60 + 400 * x * x;
      sim.push_back(o.scale * o.scale * base * (1 + 0.04 * std::sin(11.0 * x)));
      meas.push_back(o.scale * o.scale * base);
    }
    vowels.push_back({{"label", k.label}, {"frame", k.frame}, {"time_s", times[k.frame - 1]}, {"simulated_mm2", sim},
                      {"measured_mm2", o.measured ? meas : Json()}});
    const double f0[3] = {vi == 0 ? 512.37 : 281.61, vi == 0 ? 1493.82 : 2237.04, vi == 0 ? 2498.16 : 2941.73};
    Json s = Json::array(), m = Json::array(), e = Json::array();
    for (int f = 0; f < 3; ++f) {
      const double sv = f0[f] / o.scale * (1 + 0.0317 * (f + 1) * (vi ? -1 : 1)), mv = f0[f] / o.scale;
      s.push_back(sv);
      m.push_back(mv);
      e.push_back(100 * (sv - mv) / mv);
      errSum += std::abs(100 * (sv - mv) / mv), ++errN;
    }
    fv.push_back({{"label", k.label}, {"frame", k.frame}, {"time_s", times[k.frame - 1]}, {"simulated_hz", s},
                  {"measured_hz", o.measured ? m : Json()}, {"error_percent", o.measured ? e : Json()}});
  }
  r["area_function"] = {{"planes", 20}, {"order", "lips-first"}, {"vowels", vowels}};
  Json pfs = Json::array(), pfm = Json::array();
  for (int i = 0; i < frames; ++i) {
    const double t = times[i].get<double>();
    pfs.push_back({(500 + 150 * std::sin(6 * t)) / o.scale, (1500 + 500 * std::sin(4 * t)) / o.scale, 2500 / o.scale + 80 * t});
    pfm.push_back({(510 + 150 * std::sin(6 * t)) / o.scale, (1480 + 500 * std::sin(4 * t)) / o.scale, 2520 / o.scale + 80 * t});
  }
  r["formants"] = {{"per_frame", {{"time_s", times}, {"simulated_hz", pfs}, {"measured_hz", o.measured ? pfm : Json()}}},
                   {"vowels", fv},
                   {"mean_abs_error_percent", o.measured ? Json(errSum / errN) : Json()}};
  // Midsagittal outlines (mm).
  const double s = o.scale;
  Json mk = Json::array();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double lift = 3.0 * std::sin(1.3 * i);
    mk.push_back({{"label", keys[i].label}, {"frame", keys[i].frame},
                  {"tongue", Json::array({arc(0, 0 + lift, 32 * s, 22 * s, 0.1, 3.0, 31)})},
                  {"mandible", Json::array({arc(5, -18 + 0.5 * lift, 38 * s, 14 * s, 3.3, 6.1, 21)})},
                  {"hyoid", Json::array({arc(-22 * s, -38 * s, 6, 3, 0, 6.28, 13)})}});
  }
  r["midsagittal"] = {{"key_frames", mk},
                      {"tf1_surfaces", {{"tongue", Json::array({arc(0, 0, 32 * s, 22 * s, 0.1, 3.0, 31)})},
                                        {"palate", Json::array({arc(2, 28 * s, 30 * s, 9 * s, 0.2, 2.9, 25)})},
                                        {"mandible", Json::array({arc(5, -18, 38 * s, 14 * s, 3.3, 6.1, 21)})},
                                        {"hyoid", Json::array({arc(-22 * s, -38 * s, 6, 3, 0, 6.28, 13)})}}}};
  r["audio"] = {{"file", "speech.wav"}, {"seconds", 0.05}, {"sample_rate_hz", 8000}};
  return r;
}

}  // namespace orosim::test
