// The model file: one YAML file (cv::FileStorage) holding palpa's metadata and the OpenCV forest.
// docs/recognition.md describes the layout. Loading never trusts the file: every member is checked
// for its type and range, the forest's structure is checked before it is used, and an OpenCV
// exception (a YAML parse error, a malformed forest node) becomes an error value here.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>

#include "estimation/recognition/forest.hpp"
#include "palpa/utf8.hpp"

namespace palpa::recognition {
namespace {

constexpr const char* kEndMarker = "palpa-recognition-model end";

// A model of hundreds of trees is a few MiB; far more is not a model palpactl wrote.
constexpr std::uintmax_t kMaxModelBytes = 64U << 20U;

// The file's text, once it has the form cv::FileStorage writes: UTF-8, no control character but
// tab and line ends, "%YAML:1.0" and "---" as its first two lines and no other directive or
// document marker. OpenCV 4.6's YAML parser spins forever on some files (the fuzzer's finds in
// tests/fuzz/model_file/hang/), which would hang palpad's start or its SIGHUP reload. This check
// refuses the first of them, with its control bytes and second document; it does NOT close the
// problem: the second is plain text of this form (tests/fuzz/model_file/CMakeLists.txt). The text
// read here is what is parsed (no second open of the path).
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
  if (!palpa::is_utf8(text)) {
    return fail("not a model file: bytes that are not UTF-8 text");
  }
  std::size_t line = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      end = text.size();
    }
    std::string_view l(text.data() + start, end - start);
    if (!l.empty() && l.back() == '\r') {
      l.remove_suffix(1);  // a CR LF line end
    }
    for (const char c : l) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') {
        return fail("line " + std::to_string(line) + ": a control character: not a model file");
      }
    }
    const bool directive = l.rfind('%', 0) == 0;
    const bool marker = l.rfind("---", 0) == 0;
    if ((line == 1 && l != "%YAML:1.0") || (line == 2 && l != "---") ||
        (line > 2 && (directive || marker))) {
      return fail("line " + std::to_string(line) +
                  ": not a model file (it starts \"%YAML:1.0\", \"---\" and holds one document)");
    }
    start = end + 1;
    ++line;
  }
  return text;
}

void write_vector(cv::FileStorage& fs, const char* name, const FeatureVector& v) {
  fs << name << "[:";
  for (int j = 0; j < kFeatureCount; ++j) {
    fs << v[j];
  }
  fs << "]";
}

Result<std::string> read_string(const cv::FileNode& n, const std::string& what) {
  if (n.empty() || !n.isString()) {
    return fail(what + ": missing or not a string");
  }
  return n.string();
}

Result<double> read_real(const cv::FileNode& n, const std::string& what) {
  if (n.empty() || !(n.isReal() || n.isInt())) {
    return fail(what + ": missing or not a number");
  }
  const double v = n.real();
  if (!std::isfinite(v)) {
    return fail(what + ": not finite");
  }
  return v;
}

Result<int> read_int(const cv::FileNode& n, const std::string& what) {
  if (n.empty() || !n.isInt()) {
    return fail(what + ": missing or not an integer");
  }
  return static_cast<int>(n);
}

Result<FeatureVector> read_vector(const cv::FileNode& n, const std::string& what) {
  if (n.empty() || !n.isSeq() || static_cast<int>(n.size()) != kFeatureCount) {
    return fail(what + ": expected a list of " + std::to_string(kFeatureCount) + " numbers");
  }
  FeatureVector v;
  for (int j = 0; j < kFeatureCount; ++j) {
    auto x = read_real(n[j], what + "[" + std::to_string(j) + "]");
    if (!x) {
      return fail(x.error());
    }
    v[j] = *x;
  }
  return v;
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

Result<RecognitionConfig> read_config(const cv::FileNode& n) {
  if (n.empty() || !n.isMap()) {
    return fail("hyperparameters: missing");
  }
  RecognitionConfig c;
  PALPA_READ(method, read_string(n["method"], "hyperparameters.method"));
  const auto m = method_from_name(method);
  if (!m) {
    return fail("hyperparameters.method: unknown method '" + method + "'");
  }
  c.method = *m;
  PALPA_READ(n_trees, read_int(n["n_trees"], "hyperparameters.n_trees"));
  PALPA_READ(max_depth, read_int(n["max_depth"], "hyperparameters.max_depth"));
  PALPA_READ(min_sample_count, read_int(n["min_sample_count"], "hyperparameters.min_sample_count"));
  PALPA_READ(active_var_count, read_int(n["active_var_count"], "hyperparameters.active_var_count"));
  c.forest = ForestParams{n_trees, max_depth, min_sample_count, active_var_count};
  PALPA_READ(spe, read_int(n["samples_per_estimate"], "hyperparameters.samples_per_estimate"));
  PALPA_READ(tspe, read_int(n["thesis_samples_per_estimate"],
                            "hyperparameters.thesis_samples_per_estimate"));
  PALPA_READ(trn, read_real(n["thesis_relative_noise"], "hyperparameters.thesis_relative_noise"));
  PALPA_READ(q, read_real(n["open_set_quantile"], "hyperparameters.open_set_quantile"));
  PALPA_READ(msm, read_real(n["min_spread_log_mass"], "hyperparameters.min_spread_log_mass"));
  PALPA_READ(msk,
             read_real(n["min_spread_log_stiffness"], "hyperparameters.min_spread_log_stiffness"));
  PALPA_READ(msu, read_real(n["min_spread_mu"], "hyperparameters.min_spread_mu"));
  PALPA_READ(seed, read_string(n["seed"], "hyperparameters.seed"));
  c.samples_per_estimate = spe;
  c.thesis_samples_per_estimate = tspe;
  c.thesis_relative_noise = trn;
  c.open_set_quantile = q;
  c.min_spread_log_mass = msm;
  c.min_spread_log_stiffness = msk;
  c.min_spread_mu = msu;
  try {
    std::size_t used = 0;
    c.seed = std::stoull(seed, &used);
    if (used != seed.size()) {
      return fail("hyperparameters.seed: not a decimal number");
    }
  } catch (const std::exception&) {
    return fail("hyperparameters.seed: not a decimal number");
  }
  if (auto s = c.validate(); !s) {
    return fail("hyperparameters: " + s.error().message);
  }
  return c;
}

}  // namespace

Status Recognizer::save(const std::string& path) const {
  // Written beside the target and renamed, so that a reader never sees half a model.
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      return fail("cannot write " + tmp);
    }
    const auto& c = info_.config;
    fs.writeComment("palpa recognition model: see docs/recognition.md");
    fs << "format" << std::string(kModelFormat);
    fs << "version" << kModelVersion;
    fs << "trained" << info_.trained;
    fs << "palpa_version" << info_.palpa_version;
    fs << "features"
       << "[:";
    for (auto n : kFeatureNames) {
      fs << std::string(n);
    }
    fs << "]";
    fs << "scaling"
       << "{";
    fs << "transforms"
       << "[:";
    for (auto t : kFeatureScaling) {
      fs << std::string(t);
    }
    fs << "]";
    fs << "rigid_log_stiffness" << kRigidLogStiffness;
    fs << "reference_force" << kReferenceForce;
    fs << "}";
    fs << "hyperparameters"
       << "{";
    fs << "method" << std::string(method_name(c.method));
    fs << "n_trees" << c.forest.n_trees;
    fs << "max_depth" << c.forest.max_depth;
    fs << "min_sample_count" << c.forest.min_sample_count;
    fs << "active_var_count" << c.forest.active_var_count;
    fs << "samples_per_estimate" << c.samples_per_estimate;
    fs << "thesis_samples_per_estimate" << c.thesis_samples_per_estimate;
    fs << "thesis_relative_noise" << c.thesis_relative_noise;
    fs << "open_set_quantile" << c.open_set_quantile;
    fs << "min_spread_log_mass" << c.min_spread_log_mass;
    fs << "min_spread_log_stiffness" << c.min_spread_log_stiffness;
    fs << "min_spread_mu" << c.min_spread_mu;
    fs << "seed" << std::to_string(c.seed);
    fs << "training_samples" << info_.training_samples;
    fs << "}";
    fs << "classes"
       << "[";
    for (const auto& s : classes_) {
      fs << "{";
      fs << "label" << s.label;
      fs << "trials" << s.trials;
      fs << "rigid" << (s.rigid ? 1 : 0);
      write_vector(fs, "mean", s.mean);
      write_vector(fs, "trial_std", s.trial_std);
      write_vector(fs, "estimate_std", s.estimate_std);
      write_vector(fs, "spread", s.spread);
      fs << "}";
    }
    fs << "]";
    fs << "forest"
       << "{";
    forest_->trees->write(fs);
    fs << "}";
    fs << "end" << std::string(kEndMarker);
    fs.release();
  } catch (const cv::Exception& e) {
    return fail("cannot write " + tmp + ": " + e.what());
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
    PALPA_READ(text, read_model_text(path));
    try {
      cv::FileStorage fs(
          text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
      if (!fs.isOpened()) {
        return fail("not a YAML model file");
      }
      const auto root = fs.root();
      PALPA_READ(format, read_string(root["format"], "format"));
      if (format != kModelFormat) {
        return fail("format is '" + format + "', not '" + std::string(kModelFormat) + "'");
      }
      PALPA_READ(version, read_int(root["version"], "version"));
      if (version != kModelVersion) {
        return fail("model version " + std::to_string(version) + ", this palpa reads version " +
                    std::to_string(kModelVersion) + " only: train the model again");
      }
      if (!root["end"].isString() || root["end"].string() != kEndMarker) {
        return fail("no end marker: the file is truncated or was edited");
      }
      const auto features = root["features"];
      const auto transforms = root["scaling"]["transforms"];
      if (!features.isSeq() || static_cast<int>(features.size()) != kFeatureCount ||
          !transforms.isSeq() || static_cast<int>(transforms.size()) != kFeatureCount) {
        return fail("features/scaling: expected " + std::to_string(kFeatureCount) + " entries");
      }
      for (int j = 0; j < kFeatureCount; ++j) {
        if (!features[j].isString() ||
            features[j].string() != kFeatureNames[static_cast<std::size_t>(j)] ||
            !transforms[j].isString() ||
            transforms[j].string() != kFeatureScaling[static_cast<std::size_t>(j)]) {
          return fail("features/scaling: entry " + std::to_string(j) +
                      " differs from this palpa's");
        }
      }
      PALPA_READ(rigid_log_k,
                 read_real(root["scaling"]["rigid_log_stiffness"], "scaling.rigid_log_stiffness"));
      PALPA_READ(f_ref, read_real(root["scaling"]["reference_force"], "scaling.reference_force"));
      if (rigid_log_k != kRigidLogStiffness || f_ref != kReferenceForce) {
        return fail("scaling: constants differ from this palpa's");
      }

      Recognizer r;
      PALPA_READ(config, read_config(root["hyperparameters"]));
      PALPA_READ(trained, read_string(root["trained"], "trained"));
      PALPA_READ(palpa_version, read_string(root["palpa_version"], "palpa_version"));
      PALPA_READ(training_samples,
                 read_int(root["hyperparameters"]["training_samples"], "training_samples"));
      r.info_.version = version;
      r.info_.config = config;
      r.info_.trained = trained;
      r.info_.palpa_version = palpa_version;
      r.info_.training_samples = training_samples;

      const auto classes = root["classes"];
      if (!classes.isSeq() || classes.size() < 2) {
        return fail("classes: expected a list of at least two objects");
      }
      for (std::size_t i = 0; i < classes.size(); ++i) {
        const auto n = classes[static_cast<int>(i)];
        const std::string where = "classes[" + std::to_string(i) + "]";
        ClassStats s;
        PALPA_READ(label, read_string(n["label"], where + ".label"));
        PALPA_READ(trials, read_int(n["trials"], where + ".trials"));
        PALPA_READ(rigid, read_int(n["rigid"], where + ".rigid"));
        PALPA_READ(mean, read_vector(n["mean"], where + ".mean"));
        PALPA_READ(trial_std, read_vector(n["trial_std"], where + ".trial_std"));
        PALPA_READ(estimate_std, read_vector(n["estimate_std"], where + ".estimate_std"));
        PALPA_READ(spread, read_vector(n["spread"], where + ".spread"));
        if (label.empty() || trials < 1 || (rigid != 0 && rigid != 1)) {
          return fail(where + ": empty label, no trials or bad rigid flag");
        }
        for (const auto& other : r.classes_) {
          if (other.label == label) {
            return fail(std::string(where).append(": label '").append(label).append("' twice"));
          }
        }
        s.label = label;
        s.trials = trials;
        s.rigid = rigid == 1;
        s.mean = mean;
        s.trial_std = trial_std;
        s.estimate_std = estimate_std;
        s.spread = spread;
        if ((s.trial_std.array() < 0.0).any() || (s.estimate_std.array() < 0.0).any() ||
            (spread - detail::spread_of(s, config)).cwiseAbs().maxCoeff() > 1e-9) {
          return fail(where + ": spreads inconsistent");
        }
        r.classes_.push_back(s);
      }

      const auto forest_node = root["forest"];
      if (forest_node.empty() || !forest_node.isMap()) {
        return fail("forest: missing");
      }
      auto forest = cv::ml::RTrees::create();
      forest->read(forest_node);
      if (auto s = detail::check_forest(*forest, config.forest.n_trees,
                                        static_cast<int>(r.classes_.size()));
          !s) {
        return fail(s.error());
      }
      // The forest's class labels must be our class indices.
      cv::Mat votes;
      cv::Mat probe(1, kFeatureCount, CV_32F, cv::Scalar(0.0f));
      forest->getVotes(probe, votes, 0);
      for (int c = 0; c < votes.cols; ++c) {
        const int cls = votes.at<int>(0, c);
        if (cls < 0 || cls >= static_cast<int>(r.classes_.size())) {
          return fail("forest: class " + std::to_string(cls) + " is not among the model's classes");
        }
      }
      r.forest_ = std::make_shared<Recognizer::Forest>(Recognizer::Forest{forest});
      return r;
    } catch (const cv::Exception& e) {
      return fail(std::string("malformed model file: ") + e.what());
    }
  };
  auto r = load_checked();
  if (!r) {
    return fail(path + ": " + r.error().message);
  }
  return r;
}

}  // namespace palpa::recognition
