#include "src/template/params.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "src/core/error.h"
#include "src/core/json_text.h"

namespace orosim::tmpl {

using json = nlohmann::ordered_json;

namespace {
struct NumKey {
  const char* key;
  double TemplateParams::*field;
  double lo, hi;
};
const NumKey kNum[] = {
    {"scale", &TemplateParams::scale, 0.5, 2.0},
    {"tongue_length", &TemplateParams::tongueLength, 0.7, 1.4},
    {"tongue_height", &TemplateParams::tongueHeight, 0.7, 1.4},
    {"tongue_width", &TemplateParams::tongueWidth, 30.0, 75.0},
    {"jaw_width", &TemplateParams::jawWidth, 0.7, 1.4},
    {"palate_height", &TemplateParams::palateHeight, 0.5, 2.0},
    {"airway_length", &TemplateParams::airwayLength, 0.7, 1.4},
    {"bone_grid", &TemplateParams::boneGrid, 0.5, 5.0},
};
struct IntKey {
  const char* key;
  int TemplateParams::*field;
  int lo, hi;
};
const IntKey kInt[] = {
    {"tongue_elements_long", &TemplateParams::tongueElementsLong, 4, 60},
    {"tongue_elements_radial", &TemplateParams::tongueElementsRadial, 2, 30},
    {"tongue_elements_wide", &TemplateParams::tongueElementsWide, 2, 60},
    {"refine", &TemplateParams::refine, 0, 3},
};
}  // namespace

TemplateParams parseTemplateParams(const std::string& text, const std::string& src) {
  const json j = core::parseJsonText<json>(text, src);
  if (!j.is_object()) throw InputError(src + ": expected a JSON object of template parameters");
  TemplateParams p;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    bool found = false;
    for (const NumKey& n : kNum)
      if (k == n.key) {
        found = true;
        if (!it.value().is_number()) throw InputError(src + ": /" + k + ": expected a number");
        const double v = it.value().get<double>();
        if (!(v >= n.lo && v <= n.hi))
          throw InputError(src + ": /" + k + ": expected a value in [" + std::to_string(n.lo) + ", " +
                           std::to_string(n.hi) + "], got " + std::to_string(v));
        p.*(n.field) = v;
      }
    for (const IntKey& n : kInt)
      if (k == n.key) {
        found = true;
        if (!it.value().is_number_integer()) throw InputError(src + ": /" + k + ": expected an integer");
        const int v = it.value().get<int>();
        if (v < n.lo || v > n.hi)
          throw InputError(src + ": /" + k + ": expected an integer in [" + std::to_string(n.lo) + ", " +
                           std::to_string(n.hi) + "], got " + std::to_string(v));
        p.*(n.field) = v;
      }
    if (k == "name") {
      found = true;
      if (!it.value().is_string()) throw InputError(src + ": /name: expected a string");
      p.name = it.value().get<std::string>();
    }
    if (!found) throw InputError(src + ": /" + k + ": unknown template parameter (see docs/template.md)");
  }
  if (p.tongueElementsWide % 2 != 0)
    throw InputError(src + ": /tongue_elements_wide: expected an even number (left/right symmetry)");
  return p;
}

TemplateParams readTemplateParams(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the template parameter file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTemplateParams(ss.str(), path);
}

std::string templateParamsToJson(const TemplateParams& p) {
  json j;
  j["name"] = p.name;
  for (const NumKey& n : kNum) j[n.key] = p.*(n.field);
  for (const IntKey& n : kInt) j[n.key] = p.*(n.field);
  return j.dump(2);
}

}  // namespace orosim::tmpl
