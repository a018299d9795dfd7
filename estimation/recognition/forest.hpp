// Internal to estimation/recognition: palpa's own random forest behind Recognizer (flat arrays of
// nodes, walked here, no OpenCV), how it is taken from the cv::ml::RTrees that training grows, and
// the pieces recognizer.cpp and model_file.cpp share. OpenCV appears only in training.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <array>
#include <span>
#include <string>
#include <vector>

#include "estimation/recognition/recognizer.hpp"

namespace palpa::recognition {

// One node of a tree. An inner node sends x to `left` when x[feature] <= threshold, else to
// `right`; a leaf votes for `cls`. Children come after their parent in the tree's array (the
// walk only moves forward, so it ends), which check_forest makes sure of for any forest.
struct ForestNode {
  static constexpr int kLeaf = -1;
  int feature = kLeaf;     // inner: a FeatureIndex; kLeaf for a leaf
  float threshold = 0.0f;  // OpenCV's split value, a float as OpenCV compares it
  int left = 0;
  int right = 0;
  int cls = 0;  // leaf: the class index (Recognizer::classes() order)
};

struct Recognizer::Forest {
  std::vector<std::vector<ForestNode>> trees;  // node 0 of each tree is its root
};

namespace detail {

// What the forest sees of one exploration, in training and in prediction: its scaled features as
// floats (OpenCV's sample type). A magnitude beyond the float range, and FLT_MAX (OpenCV's
// missing-value marker), become ±infinity.
using ForestInput = std::array<float, kFeatureCount>;
ForestInput forest_input(const FeatureVector& x);

// Adds one vote per tree, for the class of the leaf x reaches, to votes[class]. `forest` must
// have passed check_forest with votes.size() classes.
void add_votes(const Recognizer::Forest& forest, const ForestInput& x, std::span<int> votes);

// Checks a forest from outside (the model file) before it is walked: `n_trees` non-empty trees;
// inner nodes on a feature among the kFeatureCount, with a finite threshold and both children
// after the node and inside its tree (so the walk terminates and stays in range); leaves voting
// for a class among `n_classes`.
Status check_forest(const Recognizer::Forest& forest, int n_trees, int n_classes);

// The RTrees settings of `params` plus the fixed ones (recognizer.cpp documents each).
cv::Ptr<cv::ml::RTrees> make_forest(const ForestParams& params);

// palpa's forest from the one OpenCV trained, tree by tree and node for node (OpenCV 4.6,
// ml/src/tree.cpp, DTreesImpl::predictTrees: an ordered split sends x left when x <= c; a leaf is a
// node without split). Fails, saying what, on anything that walk would not reproduce: surrogate or
// categorical splits, an inversed split, a split on a feature palpa does not have, a class label
// that is not a class index, a node index out of range or a cycle.
Result<Recognizer::Forest> forest_from_opencv(const cv::ml::RTrees& trees, int n_classes);

// What training makes before palpa's forest: the classes (label order), the augmented samples
// (one CV_32F row of kFeatureCount per sample; response: the class index) and OpenCV's forest
// grown on them. Recognizer::train takes palpa's forest from it; the tests compare the two.
struct OpenCvTraining {
  std::vector<ClassStats> classes;
  cv::Mat samples;
  cv::Mat responses;
  cv::Ptr<cv::ml::RTrees> forest;
};
Result<OpenCvTraining> train_opencv(std::span<const LabelledFeatures> examples,
                                    const RecognitionConfig& config);

// The spread of one class from its trials (ClassStats::spread).
FeatureVector spread_of(const ClassStats& stats, const RecognitionConfig& config);

// A class rigid in some of its trials and compliant in others (its mean rigid indicator between 0
// and 1): its stiffness is left out of the open-set distance.
bool mixed(const ClassStats& stats);

}  // namespace detail
}  // namespace palpa::recognition
