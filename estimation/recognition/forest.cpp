// palpa's random forest (forest.hpp): taken node for node from the cv::ml::RTrees training grew,
// checked before use when it comes from a file, and walked without OpenCV. The walk is OpenCV
// 4.6's DTreesImpl::predictTrees for palpa's forests (ordered features, no surrogates, no missing
// values: forest_input never gives OpenCV's marker); tests/recognition/forest_test.cpp compares the
// two vote for vote.
#include <cmath>
#include <limits>

#include "estimation/recognition/forest.hpp"

namespace palpa::recognition::detail {

ForestInput forest_input(const FeatureVector& x) {
  // A double beyond the float range has no float value (the conversion would be undefined), and
  // OpenCV reads a float of exactly FLT_MAX as a missing value (TrainData::missingValue(),
  // substituted in predictTrees): both become ±infinity, on the same side of every finite
  // threshold as the double, so that OpenCV (in training) and palpa's walk see the same number.
  constexpr float kMax = std::numeric_limits<float>::max();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr auto kMaxAsDouble = static_cast<double>(kMax);
  ForestInput in{};
  for (int j = 0; j < kFeatureCount; ++j) {
    const double v = x[j];
    float f = v > kMaxAsDouble ? kInf : v < -kMaxAsDouble ? -kInf : static_cast<float>(v);
    if (f == kMax) {
      f = kInf;
    }
    in[static_cast<std::size_t>(j)] = f;
  }
  return in;
}

void add_votes(const Recognizer::Forest& forest, const ForestInput& x, std::span<int> votes) {
  for (const auto& tree : forest.trees) {
    std::size_t i = 0;
    while (tree[i].feature != ForestNode::kLeaf) {
      const ForestNode& n = tree[i];
      // OpenCV: nidx = val <= split.c ? node.left : node.right (a NaN goes right there too).
      i = static_cast<std::size_t>(x[static_cast<std::size_t>(n.feature)] <= n.threshold ? n.left
                                                                                         : n.right);
    }
    ++votes[static_cast<std::size_t>(tree[i].cls)];
  }
}

Status check_forest(const Recognizer::Forest& forest, int n_trees, int n_classes) {
  if (forest.trees.size() != static_cast<std::size_t>(n_trees)) {
    return fail("forest: " + std::to_string(forest.trees.size()) + " trees, the model says " +
                std::to_string(n_trees));
  }
  for (std::size_t t = 0; t < forest.trees.size(); ++t) {
    const auto& tree = forest.trees[t];
    const std::string where = "forest.trees[" + std::to_string(t) + "]";
    if (tree.empty()) {
      return fail(where + ": no nodes");
    }
    const auto size = static_cast<long long>(tree.size());
    for (std::size_t i = 0; i < tree.size(); ++i) {
      const ForestNode& n = tree[i];
      const std::string node = where + "[" + std::to_string(i) + "]";
      if (n.feature == ForestNode::kLeaf) {
        if (n.cls < 0 || n.cls >= n_classes) {
          return fail(node + ": class " + std::to_string(n.cls) + " is not among the model's " +
                      std::to_string(n_classes));
        }
        continue;
      }
      if (n.feature < 0 || n.feature >= kFeatureCount) {
        return fail(node + ": feature " + std::to_string(n.feature) + " is not among the " +
                    std::to_string(kFeatureCount));
      }
      if (!std::isfinite(n.threshold)) {
        return fail(node + ": threshold not finite");
      }
      const auto self = static_cast<long long>(i);
      if (n.left <= self || n.left >= size || n.right <= self || n.right >= size) {
        return fail(node + ": a child that is not after the node inside its tree");
      }
    }
  }
  return {};
}

Result<Recognizer::Forest> forest_from_opencv(const cv::ml::RTrees& trees, int n_classes) {
  if (!trees.isTrained() || !trees.isClassifier()) {
    return fail("OpenCV's forest: not a trained classifier");
  }
  if (trees.getVarCount() != kFeatureCount) {
    return fail("OpenCV's forest: " + std::to_string(trees.getVarCount()) + " features, expected " +
                std::to_string(kFeatureCount));
  }
  if (!trees.getSubsets().empty()) {
    return fail("OpenCV's forest: categorical splits, but every feature is ordered");
  }
  // A leaf's vote is the class label of its normalised class index (predictTrees returns
  // classLabels[classIdx]); getVotes lists the labels in that order. palpa trains on the class
  // indices as labels.
  std::vector<int> labels;
  try {
    cv::Mat votes;
    trees.getVotes(cv::Mat(1, kFeatureCount, CV_32F, cv::Scalar(0.0)), votes, 0);
    if (votes.rows != 2 || votes.type() != CV_32S) {
      return fail("OpenCV's forest: unexpected vote matrix");
    }
    for (int c = 0; c < votes.cols; ++c) {
      labels.push_back(votes.at<int>(0, c));
      if (labels.back() < 0 || labels.back() >= n_classes) {
        return fail("OpenCV's forest: class label " + std::to_string(labels.back()) +
                    " is not a class index");
      }
    }
  } catch (const cv::Exception& e) {
    return fail(std::string("OpenCV's forest: ") + e.what());
  }
  const auto& roots = trees.getRoots();
  const auto& nodes = trees.getNodes();
  const auto& splits = trees.getSplits();
  auto in_range = [](int i, std::size_t n) { return i >= 0 && static_cast<std::size_t>(i) < n; };
  Recognizer::Forest forest;
  for (std::size_t t = 0; t < roots.size(); ++t) {
    const std::string where = "OpenCV's tree " + std::to_string(t);
    if (!in_range(roots[t], nodes.size())) {
      return fail(where + ": root out of range");
    }
    // Breadth first: a node's children get the next free indices, after its own.
    std::vector<int> source{roots[t]};  // OpenCV's index of each of palpa's nodes
    std::vector<ForestNode> tree;
    for (std::size_t k = 0; k < source.size(); ++k) {
      if (source.size() > nodes.size()) {
        return fail(where + ": more nodes than the forest has (a cycle)");
      }
      const auto& n = nodes[static_cast<std::size_t>(source[k])];
      ForestNode out;
      if (n.split < 0) {
        if (!in_range(n.classIdx, labels.size())) {
          return fail(where + ": leaf class index out of range");
        }
        out.cls = labels[static_cast<std::size_t>(n.classIdx)];
        tree.push_back(out);
        continue;
      }
      if (!in_range(n.split, splits.size()) || !in_range(n.left, nodes.size()) ||
          !in_range(n.right, nodes.size())) {
        return fail(where + ": split or child index out of range");
      }
      const auto& s = splits[static_cast<std::size_t>(n.split)];
      if (s.next >= 0) {
        return fail(where + ": surrogate splits, which palpa's forest does not walk");
      }
      if (s.inversed) {
        return fail(where + ": an inversed split, which OpenCV 4.6 does not grow");
      }
      if (s.varIdx < 0 || s.varIdx >= kFeatureCount || !std::isfinite(s.c)) {
        return fail(where + ": a split on feature " + std::to_string(s.varIdx) +
                    " or at a threshold that is not finite");
      }
      out.feature = s.varIdx;
      out.threshold = s.c;
      out.left = static_cast<int>(source.size());
      source.push_back(n.left);
      out.right = static_cast<int>(source.size());
      source.push_back(n.right);
      tree.push_back(out);
    }
    forest.trees.push_back(std::move(tree));
  }
  return forest;
}

}  // namespace palpa::recognition::detail
