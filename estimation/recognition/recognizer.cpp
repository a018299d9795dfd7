#include "estimation/recognition/recognizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <vector>

#include "estimation/recognition/chi_squared.hpp"
#include "estimation/recognition/forest.hpp"

namespace palpa::recognition {

std::string_view method_name(Method m) {
  return m == Method::kThesis ? "thesis" : "palpa";
}

std::optional<Method> method_from_name(std::string_view name) {
  if (name == "palpa") {
    return Method::kPalpa;
  }
  if (name == "thesis") {
    return Method::kThesis;
  }
  return std::nullopt;
}

bool uses_feature(Method m, int feature) {
  return m == Method::kPalpa || feature != kMuK;
}

RecognitionConfig RecognitionConfig::thesis() {
  RecognitionConfig c;
  c.method = Method::kThesis;
  // scikit-learn's RandomForestClassifier(n_estimators=15) defaults: min_samples_split = 2,
  // max_features = √n, and unbounded depth, for which 16 stands in: trees on a few hundred
  // samples are pure long before, and OpenCV's training time grows as 2^depth.
  c.forest = ForestParams{15, 16, 2, 2};
  return c;
}

Status RecognitionConfig::validate() const {
  if (forest.n_trees < 1 || forest.n_trees > 10000) {
    return fail("forest.n_trees must be in [1, 10000]");
  }
  if (forest.max_depth < 1 || forest.max_depth > 20) {
    return fail("forest.max_depth must be in [1, 20] (OpenCV's training time grows as 2^depth)");
  }
  if (forest.min_sample_count < 1) {
    return fail("forest.min_sample_count must be >= 1");
  }
  if (forest.active_var_count < 1 || forest.active_var_count > kFeatureCount) {
    return fail("forest.active_var_count must be in [1, " + std::to_string(kFeatureCount) + "]");
  }
  if (samples_per_estimate < 1 || samples_per_estimate > 100000 ||
      thesis_samples_per_estimate < 1 || thesis_samples_per_estimate > 100000) {
    return fail("samples per estimate must be in [1, 100000]");
  }
  if (!(thesis_relative_noise >= 0.0 && thesis_relative_noise < 1.0)) {
    return fail("thesis_relative_noise must be in [0, 1)");
  }
  if (!(open_set_quantile < 1.0) || !std::isfinite(open_set_quantile)) {
    return fail("open_set_quantile must be below 1 (<= 0 turns the gate off)");
  }
  for (double m : {min_spread_log_mass, min_spread_log_stiffness, min_spread_mu}) {
    if (!(m > 0.0) || !std::isfinite(m)) {
      return fail("minimum spreads must be positive and finite");
    }
  }
  return {};
}

namespace {

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// x·(1 + r·n) stays positive for any draw the thesis's scheme is meant to make; a draw below
// -1/r (n < -5 at r = 0.2) is clamped rather than redrawn so the RNG sequence stays fixed.
double thesis_log_factor(double r, double n) {
  return std::log(std::max(1.0 + r * n, 1e-3));
}

// An unused feature must not make an exploration fail scale(): it is set to a measured 0 (its value
// never reaches the forest or the distance, used_only below).
Features with_unused_zero(Features f, Method m) {
  if (!uses_feature(m, kMuK)) {
    f.mu_k = Measured{0.0, 0.0};
  }
  return f;
}

// What a method's training and prediction see of one exploration: the features it does not use
// are 0 with no spread.
ScaledFeatures used_only(ScaledFeatures x, Method m) {
  for (int j = 0; j < kFeatureCount; ++j) {
    if (!uses_feature(m, j)) {
      x.value[j] = 0.0;
      x.std[j] = 0.0;
    }
  }
  return x;
}

void append_row(cv::Mat& samples, cv::Mat& responses, const FeatureVector& x, int cls) {
  const auto in = detail::forest_input(x);  // what the forest sees of x in prediction too
  cv::Mat row(1, kFeatureCount, CV_32F);
  for (int j = 0; j < kFeatureCount; ++j) {
    row.at<float>(0, j) = in[static_cast<std::size_t>(j)];
  }
  samples.push_back(row);
  responses.push_back(cls);
}

}  // namespace

namespace detail {

cv::Ptr<cv::ml::RTrees> make_forest(const ForestParams& p) {
  auto f = cv::ml::RTrees::create();
  f->setMaxDepth(p.max_depth);
  f->setMinSampleCount(p.min_sample_count);
  f->setActiveVarCount(p.active_var_count);
  // The number of trees is the only stop: no out-of-bag accuracy criterion.
  f->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, p.n_trees, 0.0));
  f->setCalculateVarImportance(false);
  f->setRegressionAccuracy(0.0f);
  f->setUseSurrogates(false);
  f->setMaxCategories(16);  // no categorical inputs; the response's categories are the classes
  f->setPriors(cv::Mat());
  f->setCVFolds(0);
  f->setUse1SERule(false);
  f->setTruncatePrunedTree(false);
  return f;
}

bool mixed(const ClassStats& s) {
  return s.mean[kRigid] > 0.0 && s.mean[kRigid] < 1.0;
}

FeatureVector spread_of(const ClassStats& s, const RecognitionConfig& c) {
  FeatureVector floor = FeatureVector::Zero();
  floor[kLogMass] = c.min_spread_log_mass;
  floor[kLogStiffness] = s.rigid ? 0.0 : c.min_spread_log_stiffness;
  floor[kMuS] = c.min_spread_mu;
  floor[kMuK] = uses_feature(c.method, kMuK) ? c.min_spread_mu : 0.0;
  return (s.trial_std.array().square() + s.estimate_std.array().square() + floor.array().square())
      .sqrt()
      .matrix();
}

Result<OpenCvTraining> train_opencv(std::span<const LabelledFeatures> examples,
                                    const RecognitionConfig& config) {
  if (auto s = config.validate(); !s) {
    return fail(s.error());
  }
  // Classes in label order, so that the class index does not depend on the order of the files.
  std::map<std::string, std::vector<ScaledFeatures>> by_label;
  std::vector<std::pair<int, ScaledFeatures>> scaled;  // (class, features) per example
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const auto& e = examples[i];
    if (e.label.empty()) {
      return fail("example " + std::to_string(i) + ": no label");
    }
    auto s = scale(with_unused_zero(e.features, config.method));
    if (!s) {
      return fail("example " + std::to_string(i) + " (" + e.label + "): " + s.error().message);
    }
    by_label[e.label].push_back(used_only(*s, config.method));
  }
  if (by_label.size() < 2) {
    return fail("training needs at least two objects, got " + std::to_string(by_label.size()));
  }

  OpenCvTraining out;
  std::map<std::string, int> index;
  // An estimate without a spread (std +∞: unknown) gives no estimate spread; a class whose
  // estimates all lack one for a feature takes the rms over every class's known ones.
  FeatureVector pooled_sq = FeatureVector::Zero();
  FeatureVector pooled_n = FeatureVector::Zero();
  for (const auto& [label, trials] : by_label) {
    for (const auto& t : trials) {
      for (int j = 0; j < kFeatureCount; ++j) {
        if (std::isfinite(t.std[j])) {
          pooled_sq[j] += t.std[j] * t.std[j];
          pooled_n[j] += 1.0;
        }
      }
    }
  }
  for (const auto& [label, trials] : by_label) {
    ClassStats st;
    st.label = label;
    st.trials = static_cast<int>(trials.size());
    // An object rigid in some explorations and compliant in others (a stiffness near what the pads
    // resolve) is a mixed class: not rigid, its mean rigid indicator the rigid share, and its
    // stiffness left out of the open-set distance (mixed()).
    st.rigid = true;
    FeatureVector known_sq = FeatureVector::Zero();
    FeatureVector known_n = FeatureVector::Zero();
    for (const auto& t : trials) {
      st.rigid = st.rigid && t.value[kRigid] > 0.5;
      st.mean += t.value;
      for (int j = 0; j < kFeatureCount; ++j) {
        if (std::isfinite(t.std[j])) {
          known_sq[j] += t.std[j] * t.std[j];
          known_n[j] += 1.0;
        }
      }
    }
    const double n = static_cast<double>(trials.size());
    st.mean /= n;
    for (int j = 0; j < kFeatureCount; ++j) {
      st.estimate_std[j] = known_n[j] > 0.0    ? std::sqrt(known_sq[j] / known_n[j])
                           : pooled_n[j] > 0.0 ? std::sqrt(pooled_sq[j] / pooled_n[j])
                                               : 0.0;
    }
    if (trials.size() > 1) {
      for (const auto& t : trials) {
        st.trial_std += (t.value - st.mean).cwiseAbs2();
      }
      st.trial_std = (st.trial_std / (n - 1.0)).cwiseSqrt();
    }
    st.spread = spread_of(st, config);
    index[label] = static_cast<int>(out.classes.size());
    out.classes.push_back(st);
  }
  for (const auto& e : examples) {
    scaled.emplace_back(
        index[e.label],
        used_only(*scale(with_unused_zero(e.features, config.method)), config.method));
  }

  cv::RNG rng(config.seed);
  cv::Mat& samples = out.samples;
  cv::Mat& responses = out.responses;
  samples = cv::Mat(0, kFeatureCount, CV_32F);
  responses = cv::Mat(0, 1, CV_32S);
  for (const auto& [cls, x] : scaled) {
    append_row(samples, responses, x.value, cls);
    const auto& st = out.classes[static_cast<std::size_t>(cls)];
    if (config.method == Method::kPalpa) {
      // A mixed class keeps each trial's rigid state: its log-stiffness is drawn with that
      // trial's own spread (none for a rigid one), not with the class's two-mode scatter.
      const bool two_modes = mixed(st);
      for (int k = 1; k < config.samples_per_estimate; ++k) {
        FeatureVector y = x.value;
        for (int j = 0; j < kFeatureCount; ++j) {
          double sd = st.spread[j];
          if (two_modes && (j == kRigid || j == kLogStiffness)) {
            sd = j == kLogStiffness && x.value[kRigid] < 0.5 && std::isfinite(x.std[j])
                     ? std::max(x.std[j], config.min_spread_log_stiffness)
                     : 0.0;
          }
          y[j] += sd * rng.gaussian(1.0);
        }
        append_row(samples, responses, y, cls);
      }
    } else {
      const double rel = config.thesis_relative_noise;
      for (int k = 1; k < config.thesis_samples_per_estimate; ++k) {
        FeatureVector y = x.value;
        y[kLogMass] += thesis_log_factor(rel, rng.gaussian(1.0));
        const double nk = rng.gaussian(1.0);
        if (!st.rigid) {
          y[kLogStiffness] += thesis_log_factor(rel, nk);
        }
        y[kMuS] *= 1.0 + rel * rng.gaussian(1.0);
        // No μ_k: the thesis never measured it (uses_feature).
        append_row(samples, responses, y, cls);
      }
    }
  }

  out.forest = make_forest(config.forest);
  try {
    cv::Mat var_type(kFeatureCount + 1, 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
    var_type.at<uchar>(kFeatureCount) = static_cast<uchar>(cv::ml::VAR_CATEGORICAL);
    // Only the features the method uses are variables of the forest (uses_feature). A constant
    // column would do no harm to scikit-learn, which searches on past max_features until a split
    // is found; OpenCV makes a node a leaf when its active_var_count drawn features cannot split
    // it, so the thesis's 0-column of μ_k (with `rigid`, constant among compliant objects) would
    // end one node in ten early (the true object's mean probability 62 % instead of 94 %).
    std::vector<int> used;
    for (int j = 0; j < kFeatureCount; ++j) {
      if (uses_feature(config.method, j)) {
        used.push_back(j);
      }
    }
    cv::Mat var_idx(static_cast<int>(used.size()), 1, CV_32S, used.data());
    auto data = cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses,
                                          used.size() < static_cast<std::size_t>(kFeatureCount)
                                              ? cv::_InputArray(var_idx)
                                              : cv::_InputArray(cv::noArray()),
                                          cv::noArray(), cv::noArray(), var_type);
    // OpenCV draws the bootstrap samples and the split candidates from its own generators; fix
    // the global one as well so that nothing depends on what ran before.
    cv::theRNG().state = config.seed;
    if (!out.forest->train(data)) {
      return fail("forest training failed");
    }
  } catch (const cv::Exception& e) {
    return fail(std::string("forest training failed: ") + e.what());
  }
  return out;
}

}  // namespace detail

Result<Recognizer> Recognizer::train(std::span<const LabelledFeatures> examples,
                                     const RecognitionConfig& config) {
  auto trained = detail::train_opencv(examples, config);
  if (!trained) {
    return fail(trained.error());
  }
  const int n_classes = static_cast<int>(trained->classes.size());
  // OpenCV is left behind here: the model keeps palpa's copy of the trees, which is what the file
  // holds and what prediction walks.
  auto forest = detail::forest_from_opencv(*trained->forest, n_classes);
  if (!forest) {
    return fail("forest training: " + forest.error().message);
  }
  if (auto s = detail::check_forest(*forest, config.forest.n_trees, n_classes); !s) {
    return fail("forest training: " + s.error().message);
  }
  Recognizer r;
  r.classes_ = std::move(trained->classes);
  r.forest_ = std::make_shared<const Forest>(std::move(*forest));
  r.info_.version = kModelVersion;
  r.info_.trained = utc_now();
  r.info_.palpa_version = PALPA_VERSION;
  r.info_.config = config;
  r.info_.training_samples = trained->samples.rows;
  return r;
}

Result<std::vector<double>> Recognizer::probabilities(const Features& features) const {
  auto x = scale(with_unused_zero(features, info_.config.method));
  if (!x) {
    return fail(x.error());
  }
  x = used_only(*x, info_.config.method);
  std::vector<int> votes(classes_.size(), 0);
  detail::add_votes(*forest_, detail::forest_input(x->value), votes);
  std::vector<double> p(classes_.size(), 0.0);
  double total = 0.0;
  for (std::size_t c = 0; c < votes.size(); ++c) {
    p[c] += votes[c];
    total += votes[c];
  }
  if (!(total > 0.0)) {
    return fail("forest prediction: no votes");
  }
  for (auto& v : p) {
    v /= total;
  }
  return p;
}

Result<Recognition> Recognizer::recognize(const Features& features) const {
  const Method method = info_.config.method;
  auto x = scale(with_unused_zero(features, method));
  if (!x) {
    return fail(x.error());
  }
  x = used_only(*x, method);
  auto p = probabilities(features);
  if (!p) {
    return fail(p.error());
  }
  Recognition out;
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    if ((*p)[c] > 0.0) {
      out.candidates.push_back({classes_[c].label, (*p)[c]});
    }
  }
  // Open set: the squared distance to each class in units of its spread, widened by the
  // uncertainty of the class mean (spread²/trials) and by this exploration's own spread. A
  // feature whose spread is unknown (std +∞) is left out; so is the stiffness of a mixed class,
  // which is compared with rigid and compliant explorations alike.
  const double q = info_.config.open_set_quantile;
  const bool rigid = x->value[kRigid] > 0.5;
  std::vector<bool> in_bound(classes_.size(), q <= 0.0);
  double best_ratio = std::numeric_limits<double>::infinity();
  for (std::size_t ci = 0; ci < classes_.size(); ++ci) {
    const auto& c = classes_[ci];
    const bool two_modes = detail::mixed(c);
    if (!two_modes && c.rigid != rigid) {
      continue;
    }
    double d2 = 0.0;
    int dof = 0;
    for (int j = 0; j < kFeatureCount; ++j) {
      if (j == kRigid || !uses_feature(method, j) ||
          (j == kLogStiffness && (c.rigid || two_modes || rigid)) || !std::isfinite(x->std[j])) {
        continue;
      }
      const double widen = 1.0 + 1.0 / c.trials;
      const double var = c.spread[j] * c.spread[j] * widen + x->std[j] * x->std[j];
      // Small-sample predictive bound: the trials' scatter is estimated from `trials` − 1 degrees
      // of freedom, so the term is Student-t distributed with the Satterthwaite dof of var
      // (only the trial scatter is uncertain), and enters as its normal equivalent.
      const double estimated = c.trial_std[j] * c.trial_std[j] * widen;
      const double nu = c.trials > 1 && estimated > 0.0
                            ? var * var * (c.trials - 1) / (estimated * estimated)
                            : std::numeric_limits<double>::infinity();
      d2 += normal_equivalent_square((x->value[j] - c.mean[j]) / std::sqrt(var), nu);
      ++dof;
    }
    if (dof == 0) {
      continue;
    }
    const double bound =
        q > 0.0 ? chi_squared_quantile(q, dof) : std::numeric_limits<double>::infinity();
    in_bound[ci] = in_bound[ci] || d2 <= bound;
    if (d2 / bound < best_ratio) {
      best_ratio = d2 / bound;
      out.nearest = c.label;
      out.distance2 = d2;
      out.bound2 = bound;
    }
  }
  for (auto& cand : out.candidates) {
    for (std::size_t ci = 0; ci < classes_.size(); ++ci) {
      if (classes_[ci].label == cand.label) {
        cand.in_bound = in_bound[ci];
      }
    }
  }
  std::stable_sort(
      out.candidates.begin(), out.candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.probability > b.probability; });
  out.probability = out.candidates.front().probability;
  // The label and the gate agree: the label is the most voted class within its own bound; a
  // vote for a class outside its bound does not count. No voted class within its bound: unknown.
  for (const auto& cand : out.candidates) {
    if (cand.in_bound) {
      out.label = cand.label;
      out.probability = cand.probability;
      break;
    }
  }
  if (!out.label) {
    out.unknown = true;
    if (out.nearest.empty()) {
      out.distance2 = std::numeric_limits<double>::infinity();
    }
  }
  return out;
}

}  // namespace palpa::recognition
