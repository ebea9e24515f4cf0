#include <algorithm>
#include "src/template/generator.h"

#include <filesystem>
#include <sstream>

#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/core/refine.h"
#include "src/core/surface_ops.h"
#include "src/template/airway.h"
#include "src/template/anatomy.h"
#include "src/template/bones.h"
#include "src/template/jaw_muscles.h"
#include "src/template/tongue.h"

namespace orosim::tmpl {

namespace {

constexpr double kMm = 1e-3;

core::BodySpec rigidBody(const std::string& name, const core::TriMesh& surfaceM, double mass) {
  core::BodySpec b;
  b.name = name;
  b.mass = mass;
  // Uniform density chosen so that the solid bounded by the surface has the given mass.
  const core::MassProperties unit = core::solidMassProperties(surfaceM, 1.0);
  const core::MassProperties mp = core::solidMassProperties(surfaceM, mass / unit.volume);
  b.com = mp.centroid;
  b.inertia = mp.inertia;
  b.surface = core::FileRef{name + ".obj", "mm"};
  return b;
}

}  // namespace

Template generateTemplate(const TemplateParams& p) {
  Template t;
  t.params = p;
  const Anatomy a = makeAnatomy(p);

  // ---- geometry in mm
  core::VolumeMesh tongue = makeTongue(a);
  if (p.refine > 0) tongue = core::refineLevels(tongue, p.refine);
  AirwayGeometry air = makeAirway(a);
  std::map<std::string, core::TriMesh> mm;
  mm["mandible"] = makeMandible(a);
  mm["hyoid"] = makeHyoid(a);
  mm["maxilla"] = makeMaxilla(a, air.palateMidline);
  mm["palate"] = makePalateSurface(a, air.palateMidline);
  mm["pharynx_wall"] = air.pharynxWall;
  mm["airway"] = air.surface;
  mm["eminence_L"] = makeEminence(a, +1);
  mm["eminence_R"] = makeEminence(a, -1);

  // ---- to SI
  tongue.scale(kMm);
  t.tongue = tongue;
  for (auto& [name, m] : mm) {
    m.scale(kMm);
    t.surfaces[name] = m;
  }
  for (const Vec3& c : air.centreline) t.centreline.push_back(c * kMm);

  // ---- the model file
  core::ModelSpec& M = t.model;
  M.name = p.name;
  M.generator = "orosim template " OROSIM_VERSION "; params: see params.json";
  M.gravity = Vec3(0, 0, -9.81);

  core::FeComponentSpec tc;
  tc.name = "tongue";
  tc.mesh = {"tongue.vtu", "mm"};
  tc.material.type = "mooney-rivlin";
  tc.material.incompressibility = "element";
  // Buchaillard et al. 2009 as used in ArtiSynth; bulk modulus 100 x C10.
  tc.material.params = {{"C10", 1037.0}, {"C01", 0.0}, {"C20", 486.0}, {"density", 1040.0}, {"bulk_modulus", 103700.0}};
  tc.muscleMaterial.type = "blemker";
  tc.muscleMaterial.params = {{"sigma_max", 1e5}, {"lambda_opt", 1.0}, {"lambda_max", 1.4}, {"P1", 0.05},
                              {"P2", 6.6},        {"stiffening", 9.0}};  // matrix x (1 + 9 a), as ArtiSynth's stable tongue
  tc.massDamping = 40.0;
  tc.stiffnessDamping = 0.03;
  for (const std::string& g : tongueMuscleGroups()) {
    if (isBilateral(g)) {
      tc.bundles.push_back({g + "_L", g + "_L", "fibre:" + g, "left"});
      tc.bundles.push_back({g + "_R", g + "_R", "fibre:" + g, "right"});
    } else {
      tc.bundles.push_back({g, g, "fibre:" + g, "midline"});
    }
  }
  M.components.push_back(tc);

  core::BodySpec mand = rigidBody("mandible", t.surfaces["mandible"], 0.2);
  auto lm = [&](const Vec3& v) { return Vec3(v * kMm); };
  mand.landmarks = {{"genial_tubercle", lm(a.genialTubercle)},
                    {"menton", lm(a.menton)},
                    {"lower_incisor", lm(a.lowerIncisor)},
                    {"mental_point", lm(a.mentalPoint)},
                    {"condyle_L", lm(a.condyle)},
                    {"condyle_R", lm(Anatomy::mirror(a.condyle))},
                    {"coronoid_L", lm(a.coronoid)},
                    {"coronoid_R", lm(Anatomy::mirror(a.coronoid))},
                    {"gonion_L", lm(a.gonion)},
                    {"gonion_R", lm(Anatomy::mirror(a.gonion))},
                    {"sigmoid_notch_L", lm(a.sigmoidNotch)},
                    {"sigmoid_notch_R", lm(Anatomy::mirror(a.sigmoidNotch))}};
  mand.markers = {{"lower_incisor", lm(a.lowerIncisor)},
                  {"menton", lm(a.menton)},
                  {"chin", lm(a.mentalPoint)},
                  {"gonion_L", lm(a.gonion)},
                  {"gonion_R", lm(Anatomy::mirror(a.gonion))}};
  core::BodySpec hyoid = rigidBody("hyoid", t.surfaces["hyoid"], 0.01);
  hyoid.landmarks = {{"body", lm(a.hyoidBody)}, {"horn_L", lm(a.hyoidHorn)}, {"horn_R", lm(Anatomy::mirror(a.hyoidHorn))}};
  hyoid.markers = {{"hyoid_body", lm(a.hyoidBody)}};
  core::BodySpec maxilla;
  maxilla.name = "maxilla";
  maxilla.fixed = true;
  maxilla.surface = core::FileRef{"maxilla.obj", "mm"};
  M.bodies = {mand, hyoid, maxilla};

  const double ang = a.eminenceAngleDeg * M_PI / 180.0;
  // The eminence descends forward at `ang`: its plane's normal points up and forward.
  const Vec3 normal(std::sin(ang), 0.0, std::cos(ang));
  for (int side : {+1, -1}) {
    core::JointSpec j;
    j.name = side > 0 ? "tmj_L" : "tmj_R";
    j.type = "tmj";
    j.body = "mandible";
    j.parent = "ground";
    j.condyle = lm(side > 0 ? a.condyle : Anatomy::mirror(a.condyle));
    j.eminenceNormal = normal;
    j.eminenceAngleDeg = a.eminenceAngleDeg;
    j.surface = "plane";
    M.joints.push_back(j);
  }
  {
    // Occlusion: the lower incisor and the first molars may not rise above their rest
    // (teeth-together) height; the jaw opens freely.
    core::JointSpec bite;
    bite.name = "bite";
    bite.type = "bite";
    bite.body = "mandible";
    bite.parent = "ground";
    bite.normal = -Vec3::UnitZ();
    const Vec3 inc = a.lowerIncisor;
    const double S = a.p.scale, W = a.p.jawWidth;
    bite.points = {lm(inc), lm(Vec3(inc[0] - 35 * S, 22 * S * W, inc[2])), lm(Vec3(inc[0] - 35 * S, -22 * S * W, inc[2]))};
    bite.stiffness = 1e6;
    M.joints.push_back(bite);
  }

  M.muscles = makeJawMuscles(a);
  for (const std::string& g : tongueMuscleGroups()) {
    core::ExciterSpec e;
    e.name = g;
    e.targets = isBilateral(g) ? std::vector<std::string>{g + "_L", g + "_R"} : std::vector<std::string>{g};
    M.exciters.push_back(e);
  }
  for (const PeckRow& r : peckTable()) {
    if (!r.defaultOn) continue;
    const std::string ex = r.exciter ? r.exciter : r.name;
    auto it = std::find_if(M.exciters.begin(), M.exciters.end(), [&](const core::ExciterSpec& e) { return e.name == ex; });
    if (it == M.exciters.end()) it = M.exciters.insert(M.exciters.end(), core::ExciterSpec{ex, {}});
    it->targets.push_back(std::string(r.name) + "_L");
    it->targets.push_back(std::string(r.name) + "_R");
  }

  M.attachments = {{"tongue_mandible", "tongue", "attach_mandible", "mandible"},
                   {"tongue_hyoid", "tongue", "attach_hyoid", "hyoid"}};
  M.surfaces = {{"palate", "contact", "ground", {"palate.obj", "mm"}},
                {"pharynx_wall", "airway-wall", "ground", {"pharynx_wall.obj", "mm"}},
                {"eminence_L", "reference", "ground", {"eminence_L.obj", "mm"}},
                {"eminence_R", "reference", "ground", {"eminence_R.obj", "mm"}}};
  M.pointSets["styloid"] = {lm(a.styloid), lm(Anatomy::mirror(a.styloid))};
  M.pointSets["mastoid"] = {lm(a.mastoid), lm(Anatomy::mirror(a.mastoid))};
  M.airway = core::AirwaySpec{{"airway.obj", "mm"}, {"airway_centreline.csv", "mm"}};
  core::validateModel(M, "generated template");
  return t;
}

void writeTemplate(const Template& t, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const auto path = [&](const std::string& f) { return (std::filesystem::path(dir) / f).string(); };
  core::VolumeMesh tongue = t.tongue;
  tongue.scale(1.0 / kMm);
  core::writeVtu(path("tongue.vtu"), tongue, "mm");
  for (const auto& [name, m] : t.surfaces) {
    core::TriMesh s = m;
    s.scale(1.0 / kMm);
    core::SurfaceWriteOptions o;
    o.unit = "mm";
    core::writeSurface(path(name + ".obj"), s, o);
  }
  core::CsvTable cl;
  cl.columns = {"x", "y", "z"};
  cl.comments = {"airway centreline, lips first", "unit: mm"};
  for (const Vec3& c : t.centreline) cl.rows.push_back({c[0] / kMm, c[1] / kMm, c[2] / kMm});
  core::writeCsv(path("airway_centreline.csv"), cl);
  core::writeFileAtomic(path("params.json"), templateParamsToJson(t.params) + "\n");
  // The model file last: a directory with model.json is complete.
  core::writeModelFile(path("model.json"), t.model);
}

}  // namespace orosim::tmpl
