#include "tools/sim/world/catalog.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace palpa::sim {
namespace {

// Validation errors travel as this exception inside the parser only; parse_catalog turns it into an
// error value (exceptions are allowed at configuration time, and they never leave this file).
struct CatalogError {
  std::string message;
};

[[noreturn]] void fail_at(const std::string& path, const std::string& reason) {
  throw CatalogError{path + ": " + reason};
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

void require_map(const YAML::Node& node, const std::string& path) {
  if (!node.IsMap()) {
    fail_at(path.empty() ? "(top level)" : path, "must be a mapping");
  }
}

// An unknown key is an error: a misspelt `mu_k` must not leave the default in place.
void check_keys(const YAML::Node& node, const std::string& path,
                std::initializer_list<const char*> allowed) {
  for (const auto& item : node) {
    std::string key;
    try {
      key = item.first.as<std::string>();
    } catch (const YAML::Exception&) {
      fail_at(path.empty() ? "(top level)" : path, "keys must be strings");
    }
    bool known = false;
    for (const char* a : allowed) {
      known = known || key == a;
    }
    if (!known) {
      std::string list;
      for (const char* a : allowed) {
        list += list.empty() ? a : std::string(", ") + a;
      }
      fail_at(join(path, key), "unknown key (expected one of: " + list + ")");
    }
  }
}

double number(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) {
    fail_at(path, "must be a number");
  }
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail_at(path, "must be a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) {
    fail_at(path, "must be finite");
  }
  return v;
}

double required_number(const YAML::Node& map, const std::string& path, const char* key) {
  const YAML::Node node = map[key];
  if (!node) {
    fail_at(join(path, key), "missing");
  }
  return number(node, join(path, key));
}

double optional_number(const YAML::Node& map, const std::string& path, const char* key,
                       double fallback) {
  const YAML::Node node = map[key];
  return node ? number(node, join(path, key)) : fallback;
}

std::string required_string(const YAML::Node& map, const std::string& path, const char* key) {
  const YAML::Node node = map[key];
  if (!node) {
    fail_at(join(path, key), "missing");
  }
  if (!node.IsScalar()) {
    fail_at(join(path, key), "must be a string");
  }
  return node.Scalar();
}

void positive(double v, const std::string& path) {
  if (!(v > 0.0)) {
    fail_at(path, "must be > 0");
  }
}

void non_negative(double v, const std::string& path) {
  if (v < 0.0) {
    fail_at(path, "must be >= 0");
  }
}

PadSpec parse_pad(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  check_keys(node, path, {"model", "k", "n", "shear_stiffness"});
  PadSpec pad;
  const std::string model = required_string(node, path, "model");
  pad.k = required_number(node, path, "k");
  positive(pad.k, join(path, "k"));
  if (model == "quadratic") {
    pad.n = optional_number(node, path, "n", 2.0);
    if (pad.n != 2.0) {
      fail_at(join(path, "n"), "a quadratic pad has n = 2");
    }
  } else if (model == "power") {
    pad.n = required_number(node, path, "n");
    if (pad.n < 1.0 || pad.n > 4.0) {
      fail_at(join(path, "n"), "must be in [1, 4]");
    }
  } else {
    fail_at(join(path, "model"), "must be 'power' or 'quadratic', got '" + model + "'");
  }
  pad.shear_stiffness = required_number(node, path, "shear_stiffness");
  positive(pad.shear_stiffness, join(path, "shear_stiffness"));
  return pad;
}

SensorSpec parse_sensor(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  check_keys(node, path,
             {"noise_force", "noise_moment", "bias_force", "bias_moment", "crosstalk",
              "drift_force", "rate"});
  SensorSpec s;
  s.noise_force = required_number(node, path, "noise_force");
  s.noise_moment = required_number(node, path, "noise_moment");
  s.bias_force = required_number(node, path, "bias_force");
  s.bias_moment = required_number(node, path, "bias_moment");
  s.crosstalk = required_number(node, path, "crosstalk");
  s.drift_force = required_number(node, path, "drift_force");
  s.rate = required_number(node, path, "rate");
  for (auto [v, key] : {std::pair{s.noise_force, "noise_force"},
                        {s.noise_moment, "noise_moment"},
                        {s.bias_force, "bias_force"},
                        {s.bias_moment, "bias_moment"},
                        {s.drift_force, "drift_force"}}) {
    non_negative(v, join(path, key));
  }
  if (s.crosstalk < 0.0 || s.crosstalk > 0.5) {
    fail_at(join(path, "crosstalk"), "must be in [0, 0.5]");
  }
  if (s.rate < 1.0 || s.rate > 1000.0) {
    fail_at(join(path, "rate"), "must be in [1, 1000] frames per second");
  }
  return s;
}

// A key of the realism block with the line it is on: these are figures a person tunes, and a
// wrong one is found faster by its line.
std::string at_line(const YAML::Node& node, const std::string& path) {
  const int line = node.Mark().line;
  return line >= 0 ? path + " (line " + std::to_string(line + 1) + ")" : path;
}

RealismSpec parse_realism(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  check_keys(
      node, path,
      {"enabled", "moment_drift", "crosstalk_force", "crosstalk_force_moment",
       "crosstalk_moment_force", "crosstalk_moment", "pad_creep", "pad_creep_time",
       "pad_hysteresis", "pad_hysteresis_width", "tool_misalignment_deg", "joint_offset_deg",
       "support_shear", "quantisation_force", "quantisation_moment", "slip_onset", "slip_rate"});
  RealismSpec r;
  const YAML::Node enabled = node["enabled"];
  if (!enabled) {
    fail_at(join(path, "enabled"), "missing (true or false)");
  }
  try {
    r.enabled = enabled.as<bool>();
  } catch (const YAML::Exception&) {
    fail_at(at_line(enabled, join(path, "enabled")),
            "must be true or false, got '" + (enabled.IsScalar() ? enabled.Scalar() : "?") + "'");
  }
  // Each figure: optional (the default of RealismSpec), finite, within [lo, hi].
  auto figure = [&](const char* key, double& value, double lo, double hi) {
    const YAML::Node v = node[key];
    if (!v) {
      return;
    }
    const std::string where = at_line(v, join(path, key));
    value = number(v, where);
    if (value < lo || value > hi) {
      std::ostringstream range;
      range << "must be in [" << lo << ", " << hi << "], got " << value;
      fail_at(where, range.str());
    }
  };
  figure("moment_drift", r.moment_drift, 0.0, 0.01);
  figure("crosstalk_force", r.crosstalk_force, 0.0, 0.2);
  figure("crosstalk_force_moment", r.crosstalk_force_moment, 0.0, 0.01);
  figure("crosstalk_moment_force", r.crosstalk_moment_force, 0.0, 20.0);
  figure("crosstalk_moment", r.crosstalk_moment, 0.0, 0.2);
  figure("pad_creep", r.pad_creep, 0.0, 0.5);
  figure("pad_creep_time", r.pad_creep_time, 0.01, 600.0);
  figure("pad_hysteresis", r.pad_hysteresis, 0.0, 0.3);
  figure("pad_hysteresis_width", r.pad_hysteresis_width, 1e-7, 0.01);
  figure("tool_misalignment_deg", r.tool_misalignment_deg, 0.0, 10.0);
  figure("joint_offset_deg", r.joint_offset_deg, 0.0, 2.0);
  figure("support_shear", r.support_shear, 0.0, 0.2);
  figure("quantisation_force", r.quantisation_force, 0.0, 0.5);
  figure("quantisation_moment", r.quantisation_moment, 0.0, 0.005);
  figure("slip_onset", r.slip_onset, 0.1, 0.999);
  figure("slip_rate", r.slip_rate, 0.0, 0.1);
  return r;
}

StiffnessSpec parse_stiffness(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  StiffnessSpec st;
  const std::string model = required_string(node, path, "model");
  if (model == "rigid") {
    check_keys(node, path, {"model"});
    st.kind = StiffnessKind::kRigid;
  } else if (model == "linear") {
    check_keys(node, path, {"model", "k"});
    st.kind = StiffnessKind::kLinear;
    st.k = required_number(node, path, "k");
    positive(st.k, join(path, "k"));
    st.n = 1.0;
  } else if (model == "power") {
    check_keys(node, path, {"model", "k", "n"});
    st.kind = StiffnessKind::kPower;
    st.k = required_number(node, path, "k");
    positive(st.k, join(path, "k"));
    st.n = required_number(node, path, "n");
    if (st.n < 0.5 || st.n > 4.0) {
      fail_at(join(path, "n"), "must be in [0.5, 4]");
    }
  } else {
    fail_at(join(path, "model"), "must be 'rigid', 'linear' or 'power', got '" + model + "'");
  }
  return st;
}

FrictionSpec parse_friction(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  check_keys(node, path, {"mu_s", "mu_k", "sigma"});
  FrictionSpec f;
  f.mu_s = required_number(node, path, "mu_s");
  f.mu_k = required_number(node, path, "mu_k");
  f.sigma = required_number(node, path, "sigma");
  positive(f.mu_s, join(path, "mu_s"));
  positive(f.mu_k, join(path, "mu_k"));
  non_negative(f.sigma, join(path, "sigma"));
  if (f.mu_s > 3.0) {
    fail_at(join(path, "mu_s"), "must be <= 3");
  }
  if (f.mu_k > f.mu_s) {
    fail_at(join(path, "mu_k"), "must not exceed mu_s");
  }
  return f;
}

ObjectSpec parse_object(const YAML::Node& node, const std::string& path) {
  require_map(node, path);
  check_keys(node, path, {"name", "mass", "com", "width", "stiffness", "friction"});
  ObjectSpec o;
  o.name = required_string(node, path, "name");
  if (o.name.empty()) {
    fail_at(join(path, "name"), "must not be empty");
  }
  o.mass = required_number(node, path, "mass");
  if (!(o.mass > 0.0) || o.mass > 5.0) {
    fail_at(join(path, "mass"), "must be in (0, 5] kg");
  }
  const YAML::Node com = node["com"];
  if (!com) {
    fail_at(join(path, "com"), "missing");
  }
  if (!com.IsSequence() || com.size() != 3) {
    fail_at(join(path, "com"), "must be a list of 3 numbers");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string p = join(path, "com") + "[" + std::to_string(i) + "]";
    o.com[i] = number(com[i], p);
    if (std::abs(o.com[i]) > 0.2) {
      fail_at(p, "must be within ±0.2 m of the grasp");
    }
  }
  o.width = required_number(node, path, "width");
  if (!(o.width > 0.0) || o.width > 0.2) {
    fail_at(join(path, "width"), "must be in (0, 0.2] m");
  }
  if (!node["stiffness"]) {
    fail_at(join(path, "stiffness"), "missing");
  }
  o.stiffness = parse_stiffness(node["stiffness"], join(path, "stiffness"));
  if (!node["friction"]) {
    fail_at(join(path, "friction"), "missing");
  }
  o.friction = parse_friction(node["friction"], join(path, "friction"));
  return o;
}

Catalog parse_root(const YAML::Node& root) {
  if (!root || root.IsNull()) {
    fail_at("(top level)", "empty document");
  }
  require_map(root, "");
  check_keys(root, "", {"version", "pad", "sensor", "realism", "objects"});
  Catalog c;
  const double version = required_number(root, "", "version");
  if (version != 1.0) {
    fail_at("version", "unsupported catalog version (this simulator reads version 1)");
  }
  c.version = 1;
  if (!root["pad"]) {
    fail_at("pad", "missing");
  }
  c.pad = parse_pad(root["pad"], "pad");
  if (!root["sensor"]) {
    fail_at("sensor", "missing");
  }
  c.sensor = parse_sensor(root["sensor"], "sensor");
  if (root["realism"]) {
    c.realism = parse_realism(root["realism"], "realism");
  }
  const YAML::Node objects = root["objects"];
  if (!objects) {
    fail_at("objects", "missing");
  }
  if (!objects.IsSequence() || objects.size() == 0) {
    fail_at("objects", "must be a non-empty list");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string path = "objects[" + std::to_string(i) + "]";
    ObjectSpec o = parse_object(objects[i], path);
    if (!names.insert(o.name).second) {
      fail_at(join(path, "name"), "duplicate object name '" + o.name + "'");
    }
    c.objects.push_back(std::move(o));
  }
  return c;
}

}  // namespace

Result<ObjectSpec> Catalog::object(std::string_view name) const {
  std::string known;
  for (const auto& o : objects) {
    if (o.name == name) {
      return o;
    }
    known += known.empty() ? o.name : ", " + o.name;
  }
  return fail("unknown object '" + std::string(name) + "' (the catalog has: " + known + ")");
}

Result<Catalog> parse_catalog(std::string_view text, std::string_view origin) {
  const std::string prefix = std::string(origin) + ": ";
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    return fail(prefix + "line " + std::to_string(e.mark.line + 1) +
                ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    return fail(prefix + "YAML error: " + e.msg);
  }
  try {
    return parse_root(root);
  } catch (const CatalogError& e) {
    return fail(prefix + e.message);
  } catch (const YAML::Exception& e) {
    return fail(prefix + "YAML error: " + e.msg);
  }
}

Result<Catalog> load_catalog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return fail(path + ": cannot open the catalog");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return fail(path + ": cannot read the catalog");
  }
  return parse_catalog(text.str(), path);
}

}  // namespace palpa::sim
