// Internal to estimation/recognition: the OpenCV forest behind Recognizer, and the pieces
// recognizer.cpp and model_file.cpp share.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <string>

#include "estimation/recognition/recognizer.hpp"

namespace palpa::recognition {

struct Recognizer::Forest {
  cv::Ptr<cv::ml::RTrees> trees;
};

namespace detail {

// The RTrees settings of `params` plus the fixed ones (recognizer.cpp documents each).
cv::Ptr<cv::ml::RTrees> make_forest(const ForestParams& params);

// Checks a forest read from a file: trained classifier over kFeatureCount features, `n_trees`
// trees, every node and split index in range and pointing forward (so prediction terminates),
// leaf classes among `n_classes`.
Status check_forest(const cv::ml::RTrees& forest, int n_trees, int n_classes);

// The spread of one class from its trials (ClassStats::spread).
FeatureVector spread_of(const ClassStats& stats, const RecognitionConfig& config);

}  // namespace detail
}  // namespace palpa::recognition
