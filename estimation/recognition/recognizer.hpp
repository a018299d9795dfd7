// Which object is this: a random forest over the scaled features of features.hpp (grown by OpenCV's
// cv::ml::RTrees, then copied into palpa's own trees, which prediction walks and the model file
// holds: forest.hpp), with class probabilities from the trees' votes, and an open-set gate that
// answers "unknown" for an exploration far from every known object whatever the forest votes
// (physics.md §3.5). Pure: no I/O except Recognizer::save / load of the model file
// (docs/recognition.md describes its layout).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimation/recognition/features.hpp"
#include "palpa/result.hpp"

namespace palpa::recognition {

// How the training set is augmented and which forest is grown.
enum class Method {
  kPalpa,   // augmentation by each object's measured repeatability, palpa's forest
  kThesis,  // the thesis's scheme: 10 samples per estimate, 20 % Gaussian noise, 15 trees, and
            // only what the thesis measured (uses_feature)
};
std::string_view method_name(Method m);
std::optional<Method> method_from_name(std::string_view name);

// Whether a method's recognition uses a feature (features.hpp). palpa: all five. The thesis
// baseline: mass, stiffness (and rigid) and μ_s — the thesis never measured μ_k (physics.md §3.4,
// §3.5). A feature a method does not use is 0 in its training samples, its class statistics and
// its forest's input (so no tree can split on it) and is left out of its open-set distance; an
// exploration need not have it.
bool uses_feature(Method m, int feature);

// Every cv::ml::RTrees hyperparameter palpa sets (the rest are fixed in recognizer.cpp and written
// into the model file too: no surrogates, no pruning, no priors, no variable importance, and the
// only termination criterion is the number of trees, so there is no early stop).
struct ForestParams {
  int n_trees = 100;
  int max_depth = 12;
  int min_sample_count = 2;  // a node with fewer samples is not split
  int active_var_count = 2;  // features tried per split (≈ √5)
};

struct RecognitionConfig {
  Method method = Method::kPalpa;
  ForestParams forest;
  // palpa augmentation: every training estimate becomes this many samples, itself and noisy
  // copies drawn with its class's spread (feature by feature, see ClassStats::spread).
  int samples_per_estimate = 100;
  // Thesis augmentation: samples per estimate (itself included) and the relative std of the noise
  // added to each raw quantity (the thesis's "Gaussian noise of 20 % variance", read as
  // x·(1 + 0.2·N(0, 1))).
  int thesis_samples_per_estimate = 10;
  double thesis_relative_noise = 0.2;
  // Open set: unknown when the squared distance to every class exceeds the χ²(dof) quantile of
  // this probability (dof = features compared). ≤ 0 turns the gate off.
  double open_set_quantile = 0.999;
  // Lower bounds on a class's spread in scaled units (ln for mass and stiffness, absolute for μ),
  // so that three nearly identical trials do not make a class infinitely narrow.
  double min_spread_log_mass = 0.002;
  double min_spread_log_stiffness = 0.005;
  double min_spread_mu = 0.005;
  std::uint64_t seed = 1;

  // The thesis baseline: kThesis augmentation and the thesis's forest (scikit-learn defaults with
  // 15 trees: grown to purity, √features per split).
  static RecognitionConfig thesis();
  Status validate() const;
};

// One labelled exploration for training.
struct LabelledFeatures {
  std::string label;
  Features features;
};

// What the model keeps of one class (scaled units).
struct ClassStats {
  std::string label;
  int trials = 0;
  bool rigid = false;
  FeatureVector mean = FeatureVector::Zero();
  FeatureVector trial_std = FeatureVector::Zero();     // sample std of the trials (0 for one trial)
  FeatureVector estimate_std = FeatureVector::Zero();  // rms of the trials' own spreads
  // sqrt(trial_std² + estimate_std² + min_spread²): the class's repeatability, used both to
  // augment and as the unit of the open-set distance.
  FeatureVector spread = FeatureVector::Zero();
};

struct Candidate {
  std::string label;
  double probability = 0.0;
  bool in_bound = false;  // the exploration is within this class's open-set bound
};

struct Recognition {
  // The most voted class within its own open-set bound (a vote for a class outside its bound
  // does not count); empty, and `unknown`, when no voted class is within its bound.
  std::optional<std::string> label;
  double probability = 0.0;  // of `label`; when unknown, of the forest's top vote
  bool unknown = false;
  std::vector<Candidate> candidates;  // every class with a vote, most probable first; sum 1
  std::string nearest;                // the class nearest in the open-set distance
  double distance2 = 0.0;             // its squared distance (units of its spread)
  double bound2 = 0.0;                // the χ² bound it was compared with
};

struct ModelInfo {
  int version = 0;
  std::string trained;  // UTC, ISO 8601
  std::string palpa_version;
  RecognitionConfig config;
  int training_samples = 0;  // after augmentation
};

class Recognizer {
 public:
  // Grows the forest on `examples` (at least two classes). Deterministic for a given config.seed.
  static Result<Recognizer> train(std::span<const LabelledFeatures> examples,
                                  const RecognitionConfig& config);
  static Result<Recognizer> load(const std::string& path);
  Status save(const std::string& path) const;

  Result<Recognition> recognize(const Features& features) const;
  // The forest alone (no open-set gate): probabilities per class, in classes() order.
  Result<std::vector<double>> probabilities(const Features& features) const;

  const std::vector<ClassStats>& classes() const { return classes_; }
  const ModelInfo& info() const { return info_; }

  struct Forest;  // palpa's trees (forest.hpp), kept out of this header

 private:
  std::shared_ptr<const Forest> forest_;
  std::vector<ClassStats> classes_;
  ModelInfo info_;
};

// The model file format version this build reads and writes (docs/recognition.md, "Model file").
inline constexpr int kModelVersion = 2;
inline constexpr std::string_view kModelFormat = "palpa-recognition-model";

}  // namespace palpa::recognition
