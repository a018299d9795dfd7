#include "estimation/estimate_json.hpp"

#include <cmath>

namespace palpa::estimation {
namespace {

using nlohmann::json;

json opt(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}

Unexpected<Error> field_error(const std::string& field, const char* reason) {
  return fail("field " + field + ": " + reason);
}

// A member that may be absent or null: nullopt; present and a finite number: its value.
Result<std::optional<double>> opt_number(const json& object, const char* name,
                                         const std::string& path) {
  const auto it = object.find(name);
  if (it == object.end() || it->is_null()) {
    return std::optional<double>{};
  }
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    return field_error(path + "." + name, "not a finite number");
  }
  return std::optional<double>{it->get<double>()};
}

Result<double> req_number(const json& object, const char* name, const std::string& path) {
  auto x = opt_number(object, name, path);
  if (!x) {
    return fail(x.error());
  }
  if (!*x) {
    return field_error(path + "." + name, "missing");
  }
  return **x;
}

const json* sub_object(const json& object, const char* name) {
  const auto it = object.find(name);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

}  // namespace

const char* to_string(Method method) {
  return method == Method::kThesis ? "thesis" : "palpa";
}

const char* to_string(StiffnessModel model) {
  switch (model) {
    case StiffnessModel::kRigid:
      return "rigid";
    case StiffnessModel::kLinear:
      return "linear";
    case StiffnessModel::kPower:
      return "power";
  }
  return "rigid";
}

json to_json(const Estimate& e) {
  json j;
  j["trace"] = e.trace;
  j["label"] = e.label ? json(*e.label) : json(nullptr);
  j["method"] = to_string(e.method);
  j["mass"] = e.mass ? json{{"value", e.mass->value}, {"std", e.mass->std}} : json(nullptr);
  if (e.com) {
    json value = json::array();
    json std = json::array();
    json observable = json::array();
    for (std::size_t i = 0; i < 3; ++i) {
      value.push_back(opt(e.com->value[i]));
      std.push_back(e.com->std[i]);
      observable.push_back(e.com->observable[i]);
    }
    j["com"] = {{"value", value}, {"std", std}, {"observable", observable}};
  } else {
    j["com"] = nullptr;
  }
  j["condition_number"] = opt(e.condition_number);
  if (e.pad) {
    j["pad"] = {{"model", e.pad->model},
                {"k", e.pad->k},
                {"n", e.pad->n},
                {"std", opt(e.pad->std)},
                {"n_std", opt(e.pad->n_std)}};
  } else {
    j["pad"] = nullptr;
  }
  if (e.stiffness) {
    j["stiffness"] = {{"model", to_string(e.stiffness->model)},
                      {"k", opt(e.stiffness->k)},
                      {"n", opt(e.stiffness->n)},
                      {"std", opt(e.stiffness->std)},
                      {"n_std", opt(e.stiffness->n_std)},
                      {"contact_width", opt(e.stiffness->contact_width)}};
    // Only where set (a power law), so that the other estimates keep their shape.
    if (e.stiffness->k_n_correlation) {
      j["stiffness"]["k_n_correlation"] = *e.stiffness->k_n_correlation;
    }
  } else {
    j["stiffness"] = nullptr;
  }
  if (e.friction) {
    const FrictionEstimate& f = *e.friction;
    j["friction"] = {{"mu_s", opt(f.mu_s)},
                     {"mu_k", opt(f.mu_k)},
                     {"sigma", opt(f.sigma)},
                     {"std", json::array({opt(f.mu_s_std), opt(f.mu_k_std), opt(f.sigma_std)})}};
  } else {
    j["friction"] = nullptr;
  }
  j["warnings"] = e.warnings;
  return j;
}

Result<Estimate> estimate_from_json(const json& j) {
  if (!j.is_object()) {
    return fail("not a JSON object");
  }
  Estimate e;
  if (const auto it = j.find("trace"); it != j.end()) {
    if (!it->is_string()) {
      return field_error("trace", "not a string");
    }
    e.trace = it->get<std::string>();
  } else {
    return field_error("trace", "missing");
  }
  if (const json* label = sub_object(j, "label")) {
    if (!label->is_string()) {
      return field_error("label", "not a string");
    }
    e.label = label->get<std::string>();
  }
  if (const json* method = sub_object(j, "method")) {
    if (!method->is_string()) {
      return field_error("method", "not a string");
    }
    const auto& m = method->get_ref<const std::string&>();
    if (m == "thesis") {
      e.method = Method::kThesis;
    } else if (m == "palpa") {
      e.method = Method::kPalpa;
    } else {
      return field_error("method", "neither \"palpa\" nor \"thesis\"");
    }
  }
  if (const json* mass = sub_object(j, "mass")) {
    if (!mass->is_object()) {
      return field_error("mass", "not an object");
    }
    auto v = req_number(*mass, "value", "mass");
    if (!v) {
      return fail(v.error());
    }
    auto s = req_number(*mass, "std", "mass");
    if (!s) {
      return fail(s.error());
    }
    e.mass = MassEstimate{*v, *s};
  }
  if (const json* com = sub_object(j, "com")) {
    if (!com->is_object()) {
      return field_error("com", "not an object");
    }
    ComEstimate c;
    for (const char* name : {"value", "std", "observable"}) {
      const auto it = com->find(name);
      if (it == com->end() || !it->is_array() || it->size() != 3) {
        return field_error(std::string("com.") + name, "not an array of 3");
      }
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const json& v = com->at("value")[i];
      const json& s = com->at("std")[i];
      const json& o = com->at("observable")[i];
      const std::string at = "[" + std::to_string(i) + "]";
      if (!v.is_null()) {
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
          return field_error("com.value" + at, "not a finite number");
        }
        c.value[i] = v.get<double>();
      }
      if (!s.is_number() || !std::isfinite(s.get<double>())) {
        return field_error("com.std" + at, "not a finite number");
      }
      c.std[i] = s.get<double>();
      if (!o.is_boolean()) {
        return field_error("com.observable" + at, "not a boolean");
      }
      c.observable[i] = o.get<bool>();
    }
    e.com = c;
  }
  auto cond = opt_number(j, "condition_number", "");
  if (!cond) {
    return fail(cond.error());
  }
  e.condition_number = *cond;
  if (const json* pad = sub_object(j, "pad")) {
    if (!pad->is_object()) {
      return field_error("pad", "not an object");
    }
    PadEstimate p;
    const auto model = pad->find("model");
    if (model == pad->end() || !model->is_string()) {
      return field_error("pad.model", "not a string");
    }
    p.model = model->get<std::string>();
    if (p.model != "quadratic" && p.model != "power") {
      return field_error("pad.model", "neither \"quadratic\" nor \"power\"");
    }
    auto k = req_number(*pad, "k", "pad");
    if (!k) {
      return fail(k.error());
    }
    p.k = *k;
    auto n = opt_number(*pad, "n", "pad");
    if (!n) {
      return fail(n.error());
    }
    p.n = n->value_or(2.0);
    auto s = opt_number(*pad, "std", "pad");
    if (!s) {
      return fail(s.error());
    }
    p.std = *s;
    auto ns = opt_number(*pad, "n_std", "pad");
    if (!ns) {
      return fail(ns.error());
    }
    p.n_std = *ns;
    e.pad = p;
  }
  if (const json* st = sub_object(j, "stiffness")) {
    if (!st->is_object()) {
      return field_error("stiffness", "not an object");
    }
    StiffnessEstimate s;
    const auto model = st->find("model");
    if (model == st->end() || !model->is_string()) {
      return field_error("stiffness.model", "not a string");
    }
    const auto& m = model->get_ref<const std::string&>();
    if (m == "rigid") {
      s.model = StiffnessModel::kRigid;
    } else if (m == "linear") {
      s.model = StiffnessModel::kLinear;
    } else if (m == "power") {
      s.model = StiffnessModel::kPower;
    } else {
      return field_error("stiffness.model", "not rigid, linear or power");
    }
    std::optional<double>* targets[] = {
        &s.k, &s.n, &s.std, &s.n_std, &s.contact_width, &s.k_n_correlation};
    const char* names[] = {"k", "n", "std", "n_std", "contact_width", "k_n_correlation"};
    for (std::size_t i = 0; i < 6; ++i) {
      auto x = opt_number(*st, names[i], "stiffness");
      if (!x) {
        return fail(x.error());
      }
      *targets[i] = *x;
    }
    if (s.model != StiffnessModel::kRigid && !s.k) {
      return field_error("stiffness.k", "missing for a non-rigid model");
    }
    if (s.k_n_correlation && !(std::abs(*s.k_n_correlation) <= 1.0)) {
      return field_error("stiffness.k_n_correlation", "not in [-1, 1]");
    }
    e.stiffness = s;
  }
  if (const json* fr = sub_object(j, "friction")) {
    if (!fr->is_object()) {
      return field_error("friction", "not an object");
    }
    FrictionEstimate f;
    for (auto [name, target] :
         {std::pair{"mu_s", &f.mu_s}, std::pair{"mu_k", &f.mu_k}, std::pair{"sigma", &f.sigma}}) {
      auto x = opt_number(*fr, name, "friction");
      if (!x) {
        return fail(x.error());
      }
      *target = *x;
    }
    if (const json* std = sub_object(*fr, "std")) {
      if (!std->is_array() || std->size() != 3) {
        return field_error("friction.std", "not an array of 3");
      }
      std::optional<double>* targets[] = {&f.mu_s_std, &f.mu_k_std, &f.sigma_std};
      for (std::size_t i = 0; i < 3; ++i) {
        const json& x = (*std)[i];
        if (x.is_null()) {
          continue;
        }
        if (!x.is_number() || !std::isfinite(x.get<double>())) {
          return field_error("friction.std[" + std::to_string(i) + "]", "not a finite number");
        }
        *targets[i] = x.get<double>();
      }
    }
    e.friction = f;
  }
  if (const auto it = j.find("warnings"); it != j.end() && !it->is_null()) {
    if (!it->is_array()) {
      return field_error("warnings", "not an array");
    }
    for (const json& w : *it) {
      if (!w.is_string()) {
        return field_error("warnings", "not an array of strings");
      }
      e.warnings.push_back(w.get<std::string>());
    }
  }
  return e;
}

}  // namespace palpa::estimation
