// The model file, version 2: one JSON text holding palpa's metadata and palpa's own forest
// (forest.hpp), written and read here with nlohmann::json; docs/recognition.md describes the
// layout. No OpenCV parser sees the file: OpenCV 4.6's cv::FileStorage, which read version 1
// (YAML), spins forever on some hostile files (tests/fuzz/model_file/hang/), and a model file is
// outside input (palpad loads it at start and on SIGHUP). Loading never trusts the file: its size
// is bounded, its nesting too before it is parsed, every member is checked for its type and range,
// and the trees are checked so that the walk terminates and stays in range before the model is
// used.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <string_view>
#include <system_error>

#include "estimation/recognition/forest.hpp"
#include "estimation/recognition/recognition_json.hpp"

namespace palpa::recognition {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// A model of hundreds of trees is a few MiB; far more is not a model palpactl wrote. The parsed
// text takes up to about ten times its size in memory (a small number is a 16-byte json value).
constexpr std::uintmax_t kMaxModelBytes = 64U << 20U;

// The format nests 4 deep (the file, the trees, a tree, a node). nlohmann's parser itself does not
// recurse, but a text of 64 MiB of '[' would still make 64 million arrays: deeper is refused before
// parsing.
constexpr int kMaxNesting = 8;

// palpactl's command that writes a model (docs/recognition.md, "Commands").
constexpr const char* kTrainAgain = "train the model again (palpactl model train ...)";

Result<std::string> read_model_text(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    return fail("cannot open the model file");
  }
  if (size > kMaxModelBytes) {
    return fail("the model file has " + std::to_string(size) + " bytes, more than a model (" +
                std::to_string(kMaxModelBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in || !in.read(text.data(), static_cast<std::streamsize>(size))) {
    return fail("cannot read the model file");
  }
  return text;
}

// "byte N (line L, column C)" of a 0-based offset into text.
std::string where_in(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return "byte " + std::to_string(offset) + " (line " + std::to_string(line) + ", column " +
         std::to_string(offset - line_start + 1) + ")";
}

// Refuses a text whose arrays and objects nest deeper than kMaxNesting. It follows JSON's lexical
// rules (brackets inside strings do not count), so up to the first error nlohmann reports it sees
// the structure nlohmann builds.
Status check_nesting(const std::string& text) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character, whatever it is
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) {
        return fail("not a model file: nested deeper than " + std::to_string(kMaxNesting) + " at " +
                    where_in(text, i));
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return {};
}

// nlohmann's reason without its prefix ("[json.exception.parse_error.101] parse error at line 1,
// column 2: ") and without the text it last read, at most 200 characters of printable ASCII: the
// file's bytes do not reach a log.
std::string parse_reason(const json::exception& e) {
  std::string what = e.what();
  if (const auto id = what.find("] ");
      what.rfind("[json.exception.", 0) == 0 && id != std::string::npos) {
    what = what.substr(id + 2);
  }
  if (what.rfind("parse error", 0) == 0) {
    if (const auto colon = what.find(": "); colon != std::string::npos) {
      what = what.substr(colon + 2);
    }
  }
  if (const auto last_read = what.find("; last read: "); last_read != std::string::npos) {
    const auto expected = what.rfind("; expected ");
    what = what.substr(0, last_read) +
           (expected != std::string::npos && expected > last_read ? what.substr(expected) : "");
  }
  what = what.substr(0, 200);
  for (char& c : what) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) {
      c = '?';
    }
  }
  return what;
}

Result<json> parse_model_text(const std::string& text) {
  // Version 1 was YAML written by cv::FileStorage: refused unread, so that OpenCV's parser (and
  // its hang) is never reached from a file.
  if (text.rfind("%YAML", 0) == 0) {
    return fail(std::string("a version-1 model file (YAML), this palpa reads version ") +
                std::to_string(kModelVersion) + " only: " + kTrainAgain);
  }
  if (auto s = check_nesting(text); !s) {
    return fail(s.error());
  }
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte counts the characters read, the one in error included.
    return fail("not valid JSON at " + where_in(text, e.byte > 0 ? e.byte - 1 : 0) + ": " +
                parse_reason(e));
  } catch (const json::exception& e) {
    // A number beyond the double range (out_of_range.406): nlohmann gives no position, its
    // message names the number.
    return fail("not valid JSON: " + parse_reason(e));
  }
}

// The members of each object of the file (docs/recognition.md, "Model file").
constexpr std::array<std::string_view, 9> kTopLevelMembers = {
    "format",  "version",         "trained", "palpa_version", "features",
    "scaling", "hyperparameters", "classes", "trees"};
constexpr std::array<std::string_view, 3> kScalingMembers = {"transforms", "rigid_log_stiffness",
                                                             "reference_force"};
constexpr std::array<std::string_view, 7> kClassMembers = {
    "label", "trials", "rigid", "mean", "trial_std", "estimate_std", "spread"};

// A string of the file for a message: quoted, at most 64 bytes, control characters as '?' (the
// parser has checked it is UTF-8; a cut may leave half a character at the end).
std::string for_message(std::string_view s) {
  std::string out = "'";
  for (const char c : s.substr(0, 64)) {
    out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
  }
  return out + (s.size() > 64 ? "...'" : "'");
}

// The member `key` of object `o`, or null when it is absent.
const json* member(const json& o, const char* key) {
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

// An object with exactly the members `keys` (a typo or a member of another version is refused).
Status check_object(const json& o, std::span<const std::string_view> keys,
                    const std::string& what) {
  if (!o.is_object()) {
    return fail(what + ": missing or not an object");
  }
  for (const auto& item : o.items()) {
    bool known = false;
    for (const auto k : keys) {
      known = known || item.key() == k;
    }
    if (!known) {
      return fail(what + ": unknown member " + for_message(item.key()));
    }
  }
  for (const auto k : keys) {
    if (!o.contains(k)) {
      return fail(what + ": no member '" + std::string(k) + "'");
    }
  }
  return {};
}

Result<std::string> read_string(const json& o, const char* key, const std::string& what) {
  const json* v = member(o, key);
  if (v == nullptr || !v->is_string()) {
    return fail(what + ": missing or not a string");
  }
  return v->get<std::string>();
}

Result<double> read_number(const json& v, const std::string& what) {
  if (!v.is_number()) {
    return fail(what + ": not a number");
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) {
    return fail(what + ": not finite");
  }
  return x;
}

Result<double> read_real(const json& o, const char* key, const std::string& what) {
  const json* v = member(o, key);
  if (v == nullptr) {
    return fail(what + ": missing");
  }
  return read_number(*v, what);
}

Result<int> read_int_value(const json& v, const std::string& what) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      return fail(what + ": out of range");
    }
    return static_cast<int>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) {
      return fail(what + ": out of range");
    }
    return static_cast<int>(i);
  }
  return fail(what + ": not an integer");
}

Result<int> read_int(const json& o, const char* key, const std::string& what) {
  const json* v = member(o, key);
  if (v == nullptr) {
    return fail(what + ": missing");
  }
  return read_int_value(*v, what);
}

Result<FeatureVector> read_vector(const json& o, const char* key, const std::string& what) {
  const json* v = member(o, key);
  if (v == nullptr || !v->is_array() || v->size() != static_cast<std::size_t>(kFeatureCount)) {
    return fail(what + ": expected a list of " + std::to_string(kFeatureCount) + " numbers");
  }
  FeatureVector out;
  for (int j = 0; j < kFeatureCount; ++j) {
    auto x = read_number((*v)[static_cast<std::size_t>(j)], what + "[" + std::to_string(j) + "]");
    if (!x) {
      return fail(x.error());
    }
    out[j] = *x;
  }
  return out;
}

// `var` names a declaration, it cannot be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define PALPA_READ(var, expr)     \
  auto var##_r = (expr);          \
  if (!var##_r) {                 \
    return fail(var##_r.error()); \
  }                               \
  const auto var = *var##_r
// NOLINTEND(bugprone-macro-parentheses)

Status check_features_and_scaling(const json& root) {
  const json* features = member(root, "features");
  const json* scaling = member(root, "scaling");
  if (scaling == nullptr) {
    return fail("scaling: missing");
  }
  if (auto s = check_object(*scaling, kScalingMembers, "scaling"); !s) {
    return s;
  }
  const json* transforms = member(*scaling, "transforms");
  if (features == nullptr || !features->is_array() ||
      features->size() != static_cast<std::size_t>(kFeatureCount) || !transforms->is_array() ||
      transforms->size() != static_cast<std::size_t>(kFeatureCount)) {
    return fail("features/scaling: expected " + std::to_string(kFeatureCount) + " entries");
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(kFeatureCount); ++j) {
    const json& f = (*features)[j];
    const json& t = (*transforms)[j];
    if (!f.is_string() || f.get_ref<const std::string&>() != kFeatureNames[j] || !t.is_string() ||
        t.get_ref<const std::string&>() != kFeatureScaling[j]) {
      return fail("features/scaling: entry " + std::to_string(j) + " differs from this palpa's");
    }
  }
  PALPA_READ(rigid_log_k,
             read_real(*scaling, "rigid_log_stiffness", "scaling.rigid_log_stiffness"));
  PALPA_READ(f_ref, read_real(*scaling, "reference_force", "scaling.reference_force"));
  if (rigid_log_k != kRigidLogStiffness || f_ref != kReferenceForce) {
    return fail("scaling: constants differ from this palpa's");
  }
  return {};
}

constexpr std::array<std::string_view, 14> kHyperparameters = {"method",
                                                               "n_trees",
                                                               "max_depth",
                                                               "min_sample_count",
                                                               "active_var_count",
                                                               "samples_per_estimate",
                                                               "thesis_samples_per_estimate",
                                                               "thesis_relative_noise",
                                                               "open_set_quantile",
                                                               "min_spread_log_mass",
                                                               "min_spread_log_stiffness",
                                                               "min_spread_mu",
                                                               "seed",
                                                               "training_samples"};

Result<RecognitionConfig> read_config(const json& n) {
  if (auto s = check_object(n, kHyperparameters, "hyperparameters"); !s) {
    return fail(s.error());
  }
  RecognitionConfig c;
  PALPA_READ(method, read_string(n, "method", "hyperparameters.method"));
  const auto m = method_from_name(method);
  if (!m) {
    return fail("hyperparameters.method: unknown method " + for_message(method));
  }
  c.method = *m;
  PALPA_READ(n_trees, read_int(n, "n_trees", "hyperparameters.n_trees"));
  PALPA_READ(max_depth, read_int(n, "max_depth", "hyperparameters.max_depth"));
  PALPA_READ(min_sample_count, read_int(n, "min_sample_count", "hyperparameters.min_sample_count"));
  PALPA_READ(active_var_count, read_int(n, "active_var_count", "hyperparameters.active_var_count"));
  c.forest = ForestParams{n_trees, max_depth, min_sample_count, active_var_count};
  PALPA_READ(spe, read_int(n, "samples_per_estimate", "hyperparameters.samples_per_estimate"));
  PALPA_READ(tspe, read_int(n, "thesis_samples_per_estimate",
                            "hyperparameters.thesis_samples_per_estimate"));
  PALPA_READ(trn, read_real(n, "thesis_relative_noise", "hyperparameters.thesis_relative_noise"));
  PALPA_READ(q, read_real(n, "open_set_quantile", "hyperparameters.open_set_quantile"));
  PALPA_READ(msm, read_real(n, "min_spread_log_mass", "hyperparameters.min_spread_log_mass"));
  PALPA_READ(msk,
             read_real(n, "min_spread_log_stiffness", "hyperparameters.min_spread_log_stiffness"));
  PALPA_READ(msu, read_real(n, "min_spread_mu", "hyperparameters.min_spread_mu"));
  c.samples_per_estimate = spe;
  c.thesis_samples_per_estimate = tspe;
  c.thesis_relative_noise = trn;
  c.open_set_quantile = q;
  c.min_spread_log_mass = msm;
  c.min_spread_log_stiffness = msk;
  c.min_spread_mu = msu;
  const json& seed = n["seed"];
  if (!seed.is_number_unsigned()) {
    return fail("hyperparameters.seed: not an unsigned 64-bit integer");
  }
  c.seed = seed.get<std::uint64_t>();
  if (auto s = c.validate(); !s) {
    return fail("hyperparameters: " + s.error().message);
  }
  return c;
}

std::string unused_feature_message(Method m, int feature) {
  return std::string(kFeatureNames[static_cast<std::size_t>(feature)]) + ", which the " +
         std::string(method_name(m)) +
         " method does not use (the thesis never measured mu_k; a thesis model trained before "
         "issue 19 did): train the model again (palpactl model train --method " +
         std::string(method_name(m)) + " ...)";
}

Result<ClassStats> read_class(const json& n, const std::string& where,
                              const RecognitionConfig& config) {
  if (auto s = check_object(n, kClassMembers, where); !s) {
    return fail(s.error());
  }
  ClassStats s;
  PALPA_READ(label, read_string(n, "label", where + ".label"));
  PALPA_READ(trials, read_int(n, "trials", where + ".trials"));
  const json& rigid = n["rigid"];
  if (!rigid.is_boolean()) {
    return fail(where + ".rigid: not true or false");
  }
  PALPA_READ(mean, read_vector(n, "mean", where + ".mean"));
  PALPA_READ(trial_std, read_vector(n, "trial_std", where + ".trial_std"));
  PALPA_READ(estimate_std, read_vector(n, "estimate_std", where + ".estimate_std"));
  PALPA_READ(spread, read_vector(n, "spread", where + ".spread"));
  if (label.empty() || trials < 1) {
    return fail(where + ": empty label or no trials");
  }
  s.label = label;
  s.trials = trials;
  s.rigid = rigid.get<bool>();
  s.mean = mean;
  s.trial_std = trial_std;
  s.estimate_std = estimate_std;
  s.spread = spread;
  // A model of a method that does not use a feature holds 0 for it (uses_feature); a thesis model
  // trained before the baseline dropped μ_k holds its statistics and is refused, with what to do.
  for (int j = 0; j < kFeatureCount; ++j) {
    if (!uses_feature(config.method, j) &&
        (mean[j] != 0.0 || trial_std[j] != 0.0 || estimate_std[j] != 0.0 || spread[j] != 0.0)) {
      return fail(where + ": " + unused_feature_message(config.method, j));
    }
  }
  if ((s.trial_std.array() < 0.0).any() || (s.estimate_std.array() < 0.0).any() ||
      (spread - detail::spread_of(s, config)).cwiseAbs().maxCoeff() > 1e-9) {
    return fail(where + ": spreads inconsistent");
  }
  return s;
}

// A node: [feature, threshold, left, right] (inner) or [class] (leaf). The threshold is OpenCV's
// float: a number that is not exactly a float is refused, so the walk compares as OpenCV did.
Result<ForestNode> read_node(const json& v, const std::string& where) {
  ForestNode n;
  if (v.is_array() && v.size() == 1) {
    PALPA_READ(cls, read_int_value(v[0], where + "[0] (class)"));
    n.cls = cls;
    return n;
  }
  if (!v.is_array() || v.size() != 4) {
    return fail(where + ": not [feature, threshold, left, right] or [class]");
  }
  PALPA_READ(feature, read_int_value(v[0], where + "[0] (feature)"));
  PALPA_READ(threshold, read_number(v[1], where + "[1] (threshold)"));
  PALPA_READ(left, read_int_value(v[2], where + "[2] (left)"));
  PALPA_READ(right, read_int_value(v[3], where + "[3] (right)"));
  constexpr auto kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
  if (!(std::abs(threshold) <= kFloatMax) ||
      static_cast<double>(static_cast<float>(threshold)) != threshold) {
    return fail(where + "[1] (threshold): not a single-precision number");
  }
  if (feature == ForestNode::kLeaf) {
    return fail(where + "[0] (feature): out of range");  // -1 marks a leaf in memory only
  }
  n.feature = feature;
  n.threshold = static_cast<float>(threshold);
  n.left = left;
  n.right = right;
  return n;
}

Result<Recognizer::Forest> read_trees(const json& root, const RecognitionConfig& config,
                                      int n_classes) {
  const json* trees = member(root, "trees");
  if (trees == nullptr || !trees->is_array()) {
    return fail("trees: missing or not a list");
  }
  Recognizer::Forest forest;
  for (std::size_t t = 0; t < trees->size(); ++t) {
    const json& tree = (*trees)[t];
    const std::string where = "trees[" + std::to_string(t) + "]";
    if (!tree.is_array()) {
      return fail(where + ": not a list of nodes");
    }
    std::vector<ForestNode> nodes;
    nodes.reserve(tree.size());
    for (std::size_t i = 0; i < tree.size(); ++i) {
      const std::string node_where = where + "[" + std::to_string(i) + "]";
      PALPA_READ(node, read_node(tree[i], node_where));
      if (node.feature >= 0 && node.feature < kFeatureCount &&
          !uses_feature(config.method, node.feature)) {
        return fail(node_where + ": splits on " +
                    unused_feature_message(config.method, node.feature));
      }
      nodes.push_back(node);
    }
    forest.trees.push_back(std::move(nodes));
  }
  if (auto s = detail::check_forest(forest, config.forest.n_trees, n_classes); !s) {
    return fail(s.error());
  }
  return forest;
}

ordered_json vector_json(const FeatureVector& v) {
  ordered_json a = ordered_json::array();
  for (int j = 0; j < kFeatureCount; ++j) {
    a.push_back(v[j]);
  }
  return a;
}

// The file's text: one member per line, a class or a tree per line, each value as nlohmann dumps
// it (numbers in the shortest form that reads back to the same double, bit for bit).
std::string model_text(const ModelInfo& info, const std::vector<ClassStats>& classes,
                       const Recognizer::Forest& forest) {
  const auto& c = info.config;
  ordered_json features = ordered_json::array();
  ordered_json transforms = ordered_json::array();
  for (std::size_t j = 0; j < static_cast<std::size_t>(kFeatureCount); ++j) {
    features.push_back(std::string(kFeatureNames[j]));
    transforms.push_back(std::string(kFeatureScaling[j]));
  }
  const ordered_json scaling = {{"transforms", transforms},
                                {"rigid_log_stiffness", kRigidLogStiffness},
                                {"reference_force", kReferenceForce}};
  ordered_json hyperparameters = config_json<ordered_json>(c);
  hyperparameters["training_samples"] = info.training_samples;
  std::string out = "{\n";
  auto line = [&out](const char* key, const ordered_json& value) {
    out.append(" \"").append(key).append("\": ").append(value.dump()).append(",\n");
  };
  line("format", std::string(kModelFormat));
  line("version", kModelVersion);
  line("trained", info.trained);
  line("palpa_version", info.palpa_version);
  line("features", features);
  line("scaling", scaling);
  line("hyperparameters", hyperparameters);
  out += " \"classes\": [\n";
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const auto& s = classes[i];
    const ordered_json cls = {{"label", s.label},
                              {"trials", s.trials},
                              {"rigid", s.rigid},
                              {"mean", vector_json(s.mean)},
                              {"trial_std", vector_json(s.trial_std)},
                              {"estimate_std", vector_json(s.estimate_std)},
                              {"spread", vector_json(s.spread)}};
    out.append("  ").append(cls.dump()).append(i + 1 < classes.size() ? ",\n" : "\n");
  }
  out += " ],\n \"trees\": [\n";
  for (std::size_t t = 0; t < forest.trees.size(); ++t) {
    ordered_json tree = ordered_json::array();
    for (const auto& n : forest.trees[t]) {
      if (n.feature == ForestNode::kLeaf) {
        tree.push_back(ordered_json::array({n.cls}));
      } else {
        tree.push_back(
            ordered_json::array({n.feature, static_cast<double>(n.threshold), n.left, n.right}));
      }
    }
    out.append("  ").append(tree.dump()).append(t + 1 < forest.trees.size() ? ",\n" : "\n");
  }
  out += " ]\n}\n";
  return out;
}

}  // namespace

Status Recognizer::save(const std::string& path) const {
  std::string text;
  try {
    text = model_text(info_, classes_, *forest_);
  } catch (const json::exception& e) {  // a label that is not UTF-8
    return fail("cannot write " + path + ": " + e.what());
  }
  // Written beside the target and renamed, so that a reader never sees half a model.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      return fail("cannot write " + tmp);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    return fail("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
  return {};
}

Result<Recognizer> Recognizer::load(const std::string& path) {
  // A lambda so that it may fill the private members; every error gets the path in front.
  auto load_checked = [&path]() -> Result<Recognizer> {
    // Not PALPA_READ: the text and its tree are large, and a copy of the tree recurses.
    auto text = read_model_text(path);
    if (!text) {
      return fail(text.error());
    }
    auto parsed = parse_model_text(*text);
    if (!parsed) {
      return fail(parsed.error());
    }
    const json& root = *parsed;
    if (!root.is_object()) {
      return fail("not a model file: not a JSON object");
    }
    PALPA_READ(format, read_string(root, "format", "format"));
    if (format != kModelFormat) {
      return fail("format is " + for_message(format) + ", not '" + std::string(kModelFormat) + "'");
    }
    PALPA_READ(version, read_int(root, "version", "version"));
    if (version != kModelVersion) {
      return fail("model version " + std::to_string(version) + ", this palpa reads version " +
                  std::to_string(kModelVersion) + " only: " + kTrainAgain);
    }
    if (auto s = check_object(root, kTopLevelMembers, "the model"); !s) {
      return fail(s.error());
    }
    if (auto s = check_features_and_scaling(root); !s) {
      return fail(s.error());
    }

    Recognizer r;
    const json& hyperparameters = root["hyperparameters"];
    PALPA_READ(config, read_config(hyperparameters));
    PALPA_READ(trained, read_string(root, "trained", "trained"));
    PALPA_READ(palpa_version, read_string(root, "palpa_version", "palpa_version"));
    PALPA_READ(training_samples,
               read_int(hyperparameters, "training_samples", "hyperparameters.training_samples"));
    if (training_samples < 1) {
      return fail("hyperparameters.training_samples: must be >= 1");
    }
    r.info_.version = version;
    r.info_.config = config;
    r.info_.trained = trained;
    r.info_.palpa_version = palpa_version;
    r.info_.training_samples = training_samples;

    const json& classes = root["classes"];
    if (!classes.is_array() || classes.size() < 2) {
      return fail("classes: expected a list of at least two objects");
    }
    std::set<std::string> labels;
    for (std::size_t i = 0; i < classes.size(); ++i) {
      const std::string where = "classes[" + std::to_string(i) + "]";
      PALPA_READ(s, read_class(classes[i], where, config));
      if (!labels.insert(s.label).second) {
        return fail(where + ": label " + for_message(s.label) + " twice");
      }
      r.classes_.push_back(s);
    }
    auto forest = read_trees(root, config, static_cast<int>(r.classes_.size()));
    if (!forest) {
      return fail(forest.error());
    }
    r.forest_ = std::make_shared<const Recognizer::Forest>(std::move(*forest));
    return r;
  };
  auto r = load_checked();
  if (!r) {
    return fail(path + ": " + r.error().message);
  }
  return r;
}

}  // namespace palpa::recognition
