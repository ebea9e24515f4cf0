#include "src/phantom/utterance.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "src/core/error.h"

namespace orosim::phantom {

std::vector<double> Utterance::activationsAt(const std::vector<std::string>& exciters, double t) const {
  std::vector<double> a(exciters.size(), 0.0);
  const double width = widthFrames * framePeriod;
  for (const PhonemeTarget& p : phonemes) {
    const double peak = frameTime(p.keyFrame) - leadFrames * framePeriod;
    const double s = (t - peak) / width;
    if (std::abs(s) >= 1) continue;
    const double w = 0.5 * (1 + std::cos(M_PI * s));  // raised cosine: C1, zero outside
    for (std::size_t k = 0; k < exciters.size(); ++k) {
      const auto it = p.levels.find(exciters[k]);
      if (it != p.levels.end()) a[k] = std::max(a[k], it->second * w);
    }
  }
  return a;
}

std::vector<std::string> Utterance::exciterNames() const {
  std::set<std::string> names;
  for (const PhonemeTarget& p : phonemes)
    for (const auto& [n, v] : p.levels) names.insert(n);
  return {names.begin(), names.end()};
}

Utterance agisUtterance(double tongueLevel, double jawLevel) {
  auto groups = [](const std::vector<std::string>& names, double level) {
    std::map<std::string, double> out;
    for (const std::string& n : names) {
      if (n == "TRANS" || n == "VERT") {
        for (const char* part : {"A", "M", "P"}) out[n + part] = level;
      } else {
        out[n] = level;
      }
    }
    return out;
  };
  auto merge = [](std::map<std::string, double> a, const std::map<std::string, double>& b) {
    a.insert(b.begin(), b.end());
    return a;
  };
  Utterance u;
  u.phonemes = {
      {"@", 8, merge(groups({"GGA", "GGM", "HG"}, tongueLevel), groups({"IP"}, jawLevel))},
      {"g", 10, merge(groups({"GGP", "STY", "TRANS", "SL", "MH"}, tongueLevel), groups({"IP", "SM"}, jawLevel))},
      {"i", 14, merge(groups({"GGP", "VERT", "TRANS", "STY"}, tongueLevel), groups({"SM", "AT", "PD", "MT", "MP"}, jawLevel))},
      {"s", 23, groups({"MH", "GH", "GGM", "SL", "TRANS"}, tongueLevel)},
  };
  return u;
}

Utterance compressUtterance(const Utterance& u, int frames, double framePeriod) {
  Utterance c = u;
  c.frames = frames;
  c.framePeriod = framePeriod;
  int last = 1;
  for (PhonemeTarget& p : c.phonemes) {
    const double f = 1 + (p.keyFrame - 1) * double(frames - 1) / double(u.frames - 1);
    p.keyFrame = std::max(last + 1, static_cast<int>(std::lround(f)));
    p.keyFrame = std::min(p.keyFrame, frames);
    last = p.keyFrame;
  }
  c.leadFrames = u.leadFrames * double(frames - 1) / double(u.frames - 1);
  c.widthFrames = std::max(1.5, u.widthFrames * double(frames - 1) / double(u.frames - 1));
  return c;
}

std::vector<double> sidedActivations(const Utterance& u, const std::vector<std::string>& exciters, double asymmetry, double t) {
  std::vector<std::string> base = exciters;
  std::vector<double> scale(exciters.size(), 1.0);
  for (std::size_t k = 0; k < exciters.size(); ++k) {
    const std::string& n = exciters[k];
    const bool left = n.size() > 2 && n.compare(n.size() - 2, 2, "_L") == 0, right = n.size() > 2 && n.compare(n.size() - 2, 2, "_R") == 0;
    if (left || right) {
      base[k] = n.substr(0, n.size() - 2);
      scale[k] = left ? 1 + asymmetry : 1 - asymmetry;
    }
  }
  std::vector<double> a = u.activationsAt(base, t);
  for (std::size_t k = 0; k < a.size(); ++k) a[k] = std::min(1.0, a[k] * scale[k]);
  return a;
}

void validateUtterance(const Utterance& u) {
  if (u.frames < 2) throw InputError("utterance '" + u.text + "': at least 2 TFs are needed");
  if (!(u.framePeriod > 0) || !(u.widthFrames > 0) || !(u.leadFrames >= 0))
    throw InputError("utterance '" + u.text + "': frame period and pulse width must be positive, the lead non-negative");
  int last = 0;
  for (const PhonemeTarget& p : u.phonemes) {
    if (p.keyFrame < 1 || p.keyFrame > u.frames || p.keyFrame <= last)
      throw InputError("utterance '" + u.text + "': phoneme '" + p.symbol + "': key TF " + std::to_string(p.keyFrame) +
                       " must lie in 1.." + std::to_string(u.frames) + " after the previous phoneme's");
    last = p.keyFrame;
    for (const auto& [n, v] : p.levels)
      if (!(v >= 0 && v <= 1))
        throw InputError("utterance '" + u.text + "': phoneme '" + p.symbol + "': activation of " + n + " must be in [0, 1]");
  }
}

}  // namespace orosim::phantom
