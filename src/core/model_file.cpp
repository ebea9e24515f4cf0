#include "src/core/model_file.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <sstream>

#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/core/json_text.h"

namespace orosim::core {

using json = nlohmann::ordered_json;

namespace {

// A JSON object being read: every access is checked and recorded, so that keys nobody asked
// for (typos) are reported at the end with their path.
class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& src) : j_(j), path_(std::move(path)), src_(src) {
    if (!j_.is_object()) fail("", "expected an object");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(src_ + ": " + (path_.empty() && key.empty() ? "/" : path_ + (key.empty() ? "" : "/" + key)) +
                     ": " + what);
  }
  bool has(const std::string& k) const { return j_.contains(k); }
  const json& raw(const std::string& k) {
    seen_.insert(k);
    if (!j_.contains(k)) fail(k, "missing required key");
    return j_.at(k);
  }
  std::string str(const std::string& k) {
    const json& v = raw(k);
    if (!v.is_string()) fail(k, "expected a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }
  std::string str(const std::string& k, const std::string& def) { return has(k) ? str(k) : (seen_.insert(k), def); }
  std::string oneOf(const std::string& k, const std::string& def, std::initializer_list<const char*> allowed) {
    std::string s = str(k, def);
    std::string list;
    for (const char* a : allowed) {
      if (s == a) return s;
      list += std::string(list.empty() ? "" : ", ") + a;
    }
    fail(k, "expected one of " + list + ", got '" + s + "'");
  }
  double num(const std::string& k) {
    const json& v = raw(k);
    if (!v.is_number()) fail(k, "expected a number, got " + std::string(v.type_name()));
    double d = v.get<double>();
    if (!std::isfinite(d)) fail(k, "expected a finite number");
    return d;
  }
  double num(const std::string& k, double def) { return has(k) ? num(k) : (seen_.insert(k), def); }
  double positive(const std::string& k) {
    double d = num(k);
    if (!(d > 0)) fail(k, "expected a positive number, got " + fmt(d));
    return d;
  }
  double nonNegative(const std::string& k, double def) {
    double d = num(k, def);
    if (d < 0) fail(k, "expected a number >= 0, got " + fmt(d));
    return d;
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return seen_.insert(k), def;
    const json& v = raw(k);
    if (!v.is_boolean()) fail(k, "expected true or false, got " + std::string(v.type_name()));
    return v.get<bool>();
  }
  Vec3 vec3(const std::string& k) { return vec3At(raw(k), k); }
  // A JSON value that must be [x, y, z]; `rel` is its path below this object.
  Vec3 vec3At(const json& v, const std::string& rel) const {
    if (!v.is_array() || v.size() != 3) fail(rel, "expected an array of 3 numbers");
    Vec3 r;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(rel + "/" + std::to_string(i), "expected a number");
      r[i] = v[i].get<double>();
    }
    if (!r.allFinite()) fail(rel, "expected finite numbers");
    return r;
  }
  Vec3 vec3(const std::string& k, const Vec3& def) { return has(k) ? vec3(k) : (seen_.insert(k), def); }
  std::vector<std::string> strings(const std::string& k) {
    const json& v = raw(k);
    if (!v.is_array()) fail(k, "expected an array of strings");
    std::vector<std::string> r;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string()) fail(k + "/" + std::to_string(i), "expected a string");
      r.push_back(v[i].get<std::string>());
    }
    return r;
  }
  // Calls f(Obj) for every element of an optional array of objects.
  template <class F>
  void each(const std::string& k, F f) {
    if (!has(k)) return void(seen_.insert(k));
    const json& v = raw(k);
    if (!v.is_array()) fail(k, "expected an array");
    for (std::size_t i = 0; i < v.size(); ++i) {
      Obj o(v[i], path_ + "/" + k + "/" + std::to_string(i), src_);
      f(o);
      o.finish();
    }
  }
  Obj sub(const std::string& k) { return Obj(raw(k), path_ + "/" + k, src_); }
  std::map<std::string, double> numbers(const std::string& k) {
    std::map<std::string, double> r;
    if (!has(k)) return seen_.insert(k), r;
    const json& v = raw(k);
    if (!v.is_object()) fail(k, "expected an object of numbers");
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!it.value().is_number() || !std::isfinite(it.value().get<double>()))
        fail(k + "/" + it.key(), "expected a finite number");
      r[it.key()] = it.value().get<double>();
    }
    return r;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) fail(it.key(), "unknown key (check the spelling; see docs/model-file.md)");
  }
  static std::string fmt(double d) {
    std::ostringstream s;
    s << d;
    return s.str();
  }

 private:
  const json& j_;
  std::string path_;
  const std::string& src_;
  std::set<std::string> seen_;
};

FileRef readFileRef(Obj o) {
  FileRef f;
  f.file = o.str("file");
  if (f.file.empty()) o.fail("file", "expected a non-empty file name");
  f.unit = o.oneOf("unit", "m", {"m", "mm", "cm"});
  o.finish();
  return f;
}

MuscleEndpoint readEndpoint(Obj o) {
  MuscleEndpoint e;
  e.body = o.str("body", "ground");
  if (o.has("node")) {
    const json& v = o.raw("node");
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1000000000)
      o.fail("node", "expected a node index (an integer >= 0)");
    e.node = static_cast<int>(v.get<long long>());
    e.point = o.vec3("point", Vec3::Zero());  // the loader sets it to the node's position
  } else {
    e.point = o.vec3("point");
  }
  o.finish();
  return e;
}

json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }
json fileRef(const FileRef& f) { return json{{"file", f.file}, {"unit", f.unit}}; }
json endpoint(const MuscleEndpoint& e) {
  json j{{"body", e.body}, {"point", vec(e.point)}};
  if (e.node >= 0) j["node"] = e.node;
  return j;
}

}  // namespace

double unitToMetres(const std::string& unit, const std::string& where) {
  if (unit == "m") return 1.0;
  if (unit == "mm") return 1e-3;
  if (unit == "cm") return 1e-2;
  if (unit == "um") return 1e-6;
  throw InputError(where + ": unknown length unit '" + unit + "' (expected m, cm, mm or um)");
}

const BodySpec* ModelSpec::body(const std::string& n) const {
  for (const BodySpec& b : bodies)
    if (b.name == n) return &b;
  return nullptr;
}

const FeComponentSpec* ModelSpec::component(const std::string& n) const {
  for (const FeComponentSpec& c : components)
    if (c.name == n) return &c;
  return nullptr;
}

ModelSpec parseModelJson(const std::string& text, const std::string& src) {
  const json j = parseJsonText<json>(text, src);
  ModelSpec m;
  Obj root(j, "", src);
  const std::string format = root.str("format");
  if (format != "orosim-model") root.fail("format", "expected \"orosim-model\", got \"" + format + "\"");
  const double version = root.num("version");
  if (version != 1) root.fail("version", "this orosim reads model format version 1, got " + Obj::fmt(version));
  {
    Obj u = root.sub("units");
    const std::string l = u.str("length"), ma = u.str("mass"), t = u.str("time");
    if (l != "m" || ma != "kg" || t != "s")
      u.fail("", "numbers in the model file are SI: expected {\"length\": \"m\", \"mass\": \"kg\", \"time\": \"s\"}");
    u.finish();
  }
  m.name = root.str("name");
  m.generator = root.str("generator", "");
  m.gravity = root.vec3("gravity", m.gravity);
  root.each("components", [&](Obj& o) {
    FeComponentSpec c;
    c.name = o.str("name");
    c.mesh = readFileRef(o.sub("mesh"));
    {
      Obj mat = o.sub("material");
      c.material.type = mat.oneOf("type", "mooney-rivlin", {"linear", "neo-hookean", "mooney-rivlin"});
      c.material.incompressibility = mat.oneOf("incompressibility", "element", {"element", "soft", "none"});
      c.material.params = mat.numbers("params");
      mat.finish();
      if (!c.material.params.count("density") || c.material.params.at("density") <= 0)
        mat.fail("params/density", "expected a positive density in kg/m^3");
    }
    if (o.has("muscle_material")) {
      Obj mm = o.sub("muscle_material");
      c.muscleMaterial.type = mm.oneOf("type", "blemker", {"blemker"});
      c.muscleMaterial.params = mm.numbers("params");
      mm.finish();
    }
    c.massDamping = o.nonNegative("mass_damping", 0);
    c.stiffnessDamping = o.nonNegative("stiffness_damping", 0);
    o.each("bundles", [&](Obj& b) {
      BundleSpec s;
      s.name = b.str("name");
      s.elementSet = b.str("element_set");
      s.fibreField = b.str("fibre_field");
      s.side = b.oneOf("side", "midline", {"left", "right", "midline"});
      c.bundles.push_back(s);
    });
    m.components.push_back(c);
  });
  root.each("bodies", [&](Obj& o) {
    BodySpec b;
    b.name = o.str("name");
    b.fixed = o.boolean("fixed", false);
    if (!b.fixed) {
      b.mass = o.positive("mass");
      b.com = o.vec3("com");
      const json& in = o.raw("inertia");
      if (!in.is_array() || in.size() != 6) o.fail("inertia", "expected [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] in kg m^2");
      double v[6];
      for (int i = 0; i < 6; ++i) {
        if (!in[i].is_number()) o.fail("inertia/" + std::to_string(i), "expected a number");
        v[i] = in[i].get<double>();
      }
      b.inertia << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia);
      if (es.eigenvalues().minCoeff() <= 0) o.fail("inertia", "expected a positive-definite inertia matrix");
    } else {
      b.mass = o.nonNegative("mass", 0);
    }
    if (o.has("surface")) b.surface = readFileRef(o.sub("surface"));
    o.each("markers", [&](Obj& k) {
      b.markers.push_back({k.str("name"), k.vec3("position")});
    });
    if (o.has("landmarks")) {
      const json& l = o.raw("landmarks");
      if (!l.is_object()) o.fail("landmarks", "expected an object of name: [x, y, z]");
      for (auto it = l.begin(); it != l.end(); ++it) b.landmarks[it.key()] = o.vec3At(it.value(), "landmarks/" + it.key());
    }
    m.bodies.push_back(b);
  });
  root.each("joints", [&](Obj& o) {
    JointSpec s;
    s.name = o.str("name");
    s.type = o.oneOf("type", "tmj", {"tmj", "bite"});
    s.body = o.str("body");
    s.parent = o.str("parent", "ground");
    if (s.type == "tmj") {
      s.condyle = o.vec3("condyle");
      s.eminenceNormal = o.vec3("eminence_normal");
      if (std::abs(s.eminenceNormal.norm() - 1) > 1e-6) o.fail("eminence_normal", "expected a unit vector");
      s.eminenceAngleDeg = o.num("eminence_angle_deg", 40);
      s.surface = o.oneOf("surface", "plane", {"plane", "curved"});
      s.eminenceRadius = o.num("eminence_radius", 0.02);
      if (!(s.eminenceRadius > 0) || !std::isfinite(s.eminenceRadius))
        o.fail("eminence_radius", "expected a positive radius in m");
      s.unilateral = o.boolean("unilateral", false);
    } else {
      s.normal = o.vec3("normal");
      if (std::abs(s.normal.norm() - 1) > 1e-6) o.fail("normal", "expected a unit vector");
      if (!o.has("points") || !o.raw("points").is_array() || o.raw("points").empty())
        o.fail("points", "expected a non-empty array of [x, y, z] contact points");
      const json& pts = o.raw("points");
      for (std::size_t i = 0; i < pts.size(); ++i) s.points.push_back(o.vec3At(pts[i], "points/" + std::to_string(i)));
    }
    s.stiffness = o.num("stiffness", 1e6);
    if (!(s.stiffness > 0)) o.fail("stiffness", "expected a positive stiffness in N/m");
    s.damping = o.num("damping", 0);
    if (!(s.damping >= 0)) o.fail("damping", "expected a non-negative damping in N s/m");
    m.joints.push_back(s);
  });
  root.each("muscles", [&](Obj& o) {
    PointMuscleSpec s;
    s.name = o.str("name");
    s.type = o.oneOf("type", "peck", {"peck", "thelen"});
    s.origin = readEndpoint(o.sub("origin"));
    s.insertion = readEndpoint(o.sub("insertion"));
    o.each("via", [&](Obj& v) {
      MuscleEndpoint e;
      e.body = v.str("body", "ground");
      e.point = v.vec3("point");
      s.via.push_back(e);
    });
    s.maxForce = o.positive("max_force");
    s.optLength = o.positive("opt_length");
    s.maxLength = o.positive("max_length");
    if (s.maxLength <= s.optLength) o.fail("max_length", "expected max_length > opt_length");
    s.tendonRatio = o.nonNegative("tendon_ratio", 0);
    if (s.tendonRatio >= 1) o.fail("tendon_ratio", "expected a ratio in [0, 1)");
    s.damping = o.nonNegative("damping", 0);
    s.passiveFraction = o.nonNegative("passive_fraction", 0.015);
    s.enabled = o.boolean("enabled", true);
    m.muscles.push_back(s);
  });
  root.each("exciters", [&](Obj& o) {
    ExciterSpec e;
    e.name = o.str("name");
    e.targets = o.strings("targets");
    if (e.targets.empty()) o.fail("targets", "expected at least one bundle or muscle");
    m.exciters.push_back(e);
  });
  root.each("attachments", [&](Obj& o) {
    m.attachments.push_back({o.str("name"), o.str("component"), o.str("node_set"), o.str("body")});
  });
  root.each("surfaces", [&](Obj& o) {
    SurfaceSpec s;
    s.name = o.str("name");
    s.role = o.oneOf("role", "reference", {"contact", "airway-wall", "reference"});
    s.body = o.str("body", "ground");
    s.file = readFileRef(o.sub("file"));
    m.surfaces.push_back(s);
  });
  if (root.has("point_sets")) {
    const json& ps = root.raw("point_sets");
    if (!ps.is_object()) root.fail("point_sets", "expected an object of name: [[x,y,z], ...]");
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      if (!it.value().is_array()) root.fail("point_sets/" + it.key(), "expected an array of points");
      for (std::size_t i = 0; i < it.value().size(); ++i)
        m.pointSets[it.key()].push_back(root.vec3At(it.value()[i], "point_sets/" + it.key() + "/" + std::to_string(i)));
    }
  }
  if (root.has("airway")) {
    Obj a = root.sub("airway");
    AirwaySpec s;
    s.surface = readFileRef(a.sub("surface"));
    s.centreline = readFileRef(a.sub("centreline"));
    a.finish();
    m.airway = s;
  }
  root.finish();
  validateModel(m, src);
  return m;
}

void validateModel(const ModelSpec& m, const std::string& src) {
  auto fail = [&](const std::string& what) { throw InputError(src + ": " + what); };
  // Separate namespaces: things (ground, bodies, components), actuators (bundles, muscles),
  // exciters, joints, attachments, surfaces. An exciter may share its actuator's name (SL).
  std::map<std::string, std::set<std::string>> names;
  auto unique = [&](const std::string& kind, const std::string& n) {
    static const std::map<std::string, std::string> space = {
        {"component", "thing"}, {"body", "thing"},        {"bundle", "actuator"},     {"muscle", "actuator"},
        {"exciter", "exciter"}, {"joint", "joint"},       {"attachment", "attachment"}, {"surface", "surface"}};
    if (n.empty()) fail(kind + " with an empty name");
    if (!names[space.at(kind)].insert(n).second)
      fail(kind + " '" + n + "': the name is used twice (names must be unique)");
  };
  names["thing"].insert("ground");
  std::set<std::string> actuators;
  for (const auto& c : m.components) {
    unique("component", c.name);
    for (const auto& b : c.bundles) {
      unique("bundle", b.name);
      actuators.insert(b.name);
    }
  }
  for (const auto& b : m.bodies) unique("body", b.name);
  auto isBody = [&](const std::string& n) { return n == "ground" || m.body(n) != nullptr; };
  for (const auto& j : m.joints) {
    unique("joint", j.name);
    if (!m.body(j.body)) fail("joint '" + j.name + "': body '" + j.body + "' is not a body of the model");
    if (!isBody(j.parent)) fail("joint '" + j.name + "': parent '" + j.parent + "' is not ground or a body");
  }
  for (const auto& mu : m.muscles) {
    unique("muscle", mu.name);
    actuators.insert(mu.name);
    for (const MuscleEndpoint* e : {&mu.origin, &mu.insertion}) {
      if (!isBody(e->body) && !m.component(e->body))
        fail("muscle '" + mu.name + "': body '" + e->body + "' is not ground, a body or an FE component");
      if (e->node >= 0 && !m.component(e->body))
        fail("muscle '" + mu.name + "': 'node' is for an end on an FE component; '" + e->body + "' is a body");
    }
    if (m.component(mu.origin.body) && m.component(mu.insertion.body))
      fail("muscle '" + mu.name + "': both ends are on FE components (model that as a bundle of the component)");
    for (const MuscleEndpoint& v : mu.via)
      if (!isBody(v.body)) fail("muscle '" + mu.name + "': via point body '" + v.body + "' is not ground or a body");
  }
  for (const auto& e : m.exciters) {
    unique("exciter", e.name);
    for (const auto& t : e.targets)
      if (!actuators.count(t)) fail("exciter '" + e.name + "': target '" + t + "' is not a bundle or a muscle");
  }
  for (const auto& a : m.attachments) {
    unique("attachment", a.name);
    if (!m.component(a.component)) fail("attachment '" + a.name + "': component '" + a.component + "' is unknown");
    if (!isBody(a.body)) fail("attachment '" + a.name + "': body '" + a.body + "' is not ground or a body");
  }
  for (const auto& s : m.surfaces) {
    unique("surface", s.name);
    if (!isBody(s.body)) fail("surface '" + s.name + "': body '" + s.body + "' is not ground or a body");
  }
}

std::string modelToJson(const ModelSpec& m) {
  json j;
  j["format"] = "orosim-model";
  j["version"] = 1;
  j["units"] = {{"length", "m"}, {"mass", "kg"}, {"time", "s"}};
  j["name"] = m.name;
  if (!m.generator.empty()) j["generator"] = m.generator;
  j["gravity"] = vec(m.gravity);
  j["components"] = json::array();
  for (const auto& c : m.components) {
    json jc{{"name", c.name}, {"mesh", fileRef(c.mesh)}};
    jc["material"] = {{"type", c.material.type}, {"incompressibility", c.material.incompressibility},
                      {"params", c.material.params}};
    jc["muscle_material"] = {{"type", c.muscleMaterial.type}, {"params", c.muscleMaterial.params}};
    jc["mass_damping"] = c.massDamping;
    jc["stiffness_damping"] = c.stiffnessDamping;
    jc["bundles"] = json::array();
    for (const auto& b : c.bundles)
      jc["bundles"].push_back({{"name", b.name}, {"element_set", b.elementSet}, {"fibre_field", b.fibreField}, {"side", b.side}});
    j["components"].push_back(jc);
  }
  j["bodies"] = json::array();
  for (const auto& b : m.bodies) {
    json jb{{"name", b.name}, {"fixed", b.fixed}, {"mass", b.mass}};
    if (!b.fixed) {
      jb["com"] = vec(b.com);
      jb["inertia"] = {b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2)};
    }
    if (b.surface) jb["surface"] = fileRef(*b.surface);
    jb["markers"] = json::array();
    for (const auto& k : b.markers) jb["markers"].push_back({{"name", k.name}, {"position", vec(k.position)}});
    json lm = json::object();
    for (const auto& [n, p] : b.landmarks) lm[n] = vec(p);
    jb["landmarks"] = lm;
    j["bodies"].push_back(jb);
  }
  j["joints"] = json::array();
  for (const auto& s : m.joints) {
    json js{{"name", s.name}, {"type", s.type}, {"body", s.body}, {"parent", s.parent}};
    if (s.type == "tmj") {
      js["condyle"] = vec(s.condyle);
      js["eminence_normal"] = vec(s.eminenceNormal);
      js["eminence_angle_deg"] = s.eminenceAngleDeg;
      js["surface"] = s.surface;
      if (s.surface == "curved") js["eminence_radius"] = s.eminenceRadius;
      js["unilateral"] = s.unilateral;
    } else {
      js["normal"] = vec(s.normal);
      js["points"] = json::array();
      for (const Vec3& p : s.points) js["points"].push_back(vec(p));
    }
    js["stiffness"] = s.stiffness;
    js["damping"] = s.damping;
    j["joints"].push_back(js);
  }
  j["muscles"] = json::array();
  for (const auto& s : m.muscles) {
    json jm{{"name", s.name}, {"type", s.type}, {"origin", endpoint(s.origin)}, {"insertion", endpoint(s.insertion)}};
    jm["via"] = json::array();
    for (const auto& v : s.via) jm["via"].push_back(endpoint(v));
    jm["max_force"] = s.maxForce;
    jm["opt_length"] = s.optLength;
    jm["max_length"] = s.maxLength;
    jm["tendon_ratio"] = s.tendonRatio;
    jm["damping"] = s.damping;
    jm["passive_fraction"] = s.passiveFraction;
    jm["enabled"] = s.enabled;
    j["muscles"].push_back(jm);
  }
  j["exciters"] = json::array();
  for (const auto& e : m.exciters) j["exciters"].push_back({{"name", e.name}, {"targets", e.targets}});
  j["attachments"] = json::array();
  for (const auto& a : m.attachments)
    j["attachments"].push_back({{"name", a.name}, {"component", a.component}, {"node_set", a.nodeSet}, {"body", a.body}});
  j["surfaces"] = json::array();
  for (const auto& s : m.surfaces)
    j["surfaces"].push_back({{"name", s.name}, {"role", s.role}, {"body", s.body}, {"file", fileRef(s.file)}});
  json ps = json::object();
  for (const auto& [n, pts] : m.pointSets) {
    ps[n] = json::array();
    for (const auto& p : pts) ps[n].push_back(vec(p));
  }
  j["point_sets"] = ps;
  if (m.airway) j["airway"] = {{"surface", fileRef(m.airway->surface)}, {"centreline", fileRef(m.airway->centreline)}};
  // nlohmann prints doubles with the shortest representation that round-trips exactly.
  return j.dump(2) + "\n";
}

void writeModelFile(const std::string& path, const ModelSpec& m) {
  const std::string text = modelToJson(m);
  writeFileAtomic(path, [&](std::ostream& os) { os << text; });
}

ModelSpec readModelFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the model file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseModelJson(ss.str(), path);
}

}  // namespace orosim::core
