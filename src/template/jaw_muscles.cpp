#include "src/template/jaw_muscles.h"

namespace orosim::tmpl {

const std::vector<PeckRow>& peckTable() {
  // Max forces, lengths and tendon ratios: Peck, Langenbach & Hannam 2000 (J Biomech 33),
  // as tabulated for the ArtiSynth jaw model. Attachment points: placed on this template's
  // skull, mandible and hyoid (temporal fossa, zygomatic arch, pterygoid plates, coronoid,
  // gonial angle, condylar neck, digastric fossa, mastoid, styloid).
  static const std::vector<PeckRow> t = {
      {"AT", 158.0, 75.54, 95.92, 0.50, "ground", {-48, 58, 86}, "mandible", {-59, 45, 13}, true},
      {"MT", 95.6, 65.81, 93.36, 0.48, "ground", {-72, 62, 72}, "mandible", {-63, 46, 9}, true},
      {"PT", 75.6, 77.11, 101.08, 0.51, "ground", {-108, 60, 62}, "mandible", {-66, 46, 5}, true},
      {"SM", 190.4, 51.46, 66.88, 0.46, "ground", {-50, 56, 18}, "mandible", {-78, 49, -28}, true},
      {"DM", 81.6, 29.07, 44.85, 0.29, "ground", {-72, 56, 20}, "mandible", {-77, 50, -8}, true},
      {"MP", 174.8, 40.51, 50.63, 0.64, "ground", {-63, 18, 5}, "mandible", {-79, 44, -26}, true},
      {"SP", 28.7, 27.7, 37.7, 0.0, "ground", {-66, 26, 20}, "mandible", {-85, 46, 14}, true},
      {"IP", 66.9, 31.5, 41.5, 0.0, "ground", {-62, 22, 5}, "mandible", {-85, 47, 9}, true},
      {"AD", 40.0, 35.1, 45.1, 0.0, "mandible", {-10, 8, -38}, "hyoid", {-43, 9, -57}, true},
      {"PD", 40.0, 35.1, 45.1, 0.0, "ground", {-96, 45, -6}, "hyoid", {-47, 12, -56}, true},
      {"SH", 15.6, 35.1, 45.1, 0.0, "ground", {-84, 33, -14}, "hyoid", {-48, 13, -55}, true},
      {"AM", 35.4, 35.1, 45.1, 0.0, "mandible", {-25, 28, -26}, "hyoid", {-43, 6, -56}, false},
      {"PM", 35.4, 35.1, 45.1, 0.0, "mandible", {-55, 38, -22}, "hyoid", {-46, 12, -56}, false},
      // Infrahyoid strap muscles, one exciter IH: they hold the hyoid down against the
      // suprahyoids (without them the digastric lifts the hyoid instead of opening the jaw).
      // The larynx and sternum are not modelled, so their origins are fixed points. Maximum
      // forces: physiological cross-sections of about 0.5, 0.3 and 0.25 cm^2 (van Eijden et
      // al. 1997) at 40 N/cm^2; Peck's length ratio of the other hyoid muscles.
      {"STH", 20.0, 35.1, 45.1, 0.0, "ground", {-38, 12, -135}, "hyoid", {-45, 6, -61}, true, "IH"},   // sternohyoid: manubrium
      {"TH", 12.0, 35.1, 45.1, 0.0, "ground", {-50, 16, -84}, "hyoid", {-60, 16, -57}, true, "IH"},    // thyrohyoid: thyroid lamina
      {"OH", 10.0, 35.1, 45.1, 0.0, "ground", {-66, 45, -120}, "hyoid", {-47, 10, -60}, true, "IH"},   // omohyoid: intermediate tendon
  };
  return t;
}

std::vector<core::PointMuscleSpec> makeJawMuscles(const Anatomy& a) {
  const double S = a.p.scale, W = a.p.jawWidth;
  auto place = [&](const Vec3& v) { return Vec3(v[0] * S, v[1] * S * W, v[2] * S); };
  std::vector<core::PointMuscleSpec> out;
  for (const PeckRow& r : peckTable())
    for (int side : {+1, -1}) {
      core::PointMuscleSpec m;
      m.name = std::string(r.name) + (side > 0 ? "_L" : "_R");
      m.type = "peck";
      Vec3 o = place(r.origin), i = place(r.insertion);
      if (side < 0) {
        o = Anatomy::mirror(o);
        i = Anatomy::mirror(i);
      }
      m.origin = {r.originBody, o * 1e-3};
      m.insertion = {r.insertionBody, i * 1e-3};
      const double rest = (i - o).norm() * 1e-3;
      m.maxForce = r.maxForce;
      m.optLength = rest;
      m.maxLength = rest * r.lmax / r.lo;
      m.tendonRatio = r.tendonRatio;
      m.damping = 0.0;
      m.passiveFraction = 0.015;
      m.enabled = r.defaultOn;
      out.push_back(m);
    }
  return out;
}

}  // namespace orosim::tmpl
