#include "estimation/recognition/evaluation.hpp"

#include <algorithm>
#include <map>

namespace palpa::recognition {
namespace {

// Examples grouped by label (sorted), each group in input order: the k-th trial of an object is
// its k-th exploration in the input.
Result<std::map<std::string, std::vector<std::size_t>>> group(
    std::span<const LabelledFeatures> ex) {
  std::map<std::string, std::vector<std::size_t>> g;
  for (std::size_t i = 0; i < ex.size(); ++i) {
    g[ex[i].label].push_back(i);
  }
  for (const auto& [label, idx] : g) {
    if (idx.size() < 2) {
      return fail("object " + label + ": needs at least two trials to leave one out");
    }
  }
  return g;
}

std::size_t class_index(const std::vector<std::string>& classes,
                        const std::optional<std::string>& l) {
  if (!l) {
    return classes.size();
  }
  return static_cast<std::size_t>(std::find(classes.begin(), classes.end(), *l) - classes.begin());
}

}  // namespace

Result<ClosedSetEvaluation> leave_one_trial_out(std::span<const LabelledFeatures> examples,
                                                const RecognitionConfig& config) {
  auto g = group(examples);
  if (!g) {
    return fail(g.error());
  }
  ClosedSetEvaluation ev;
  for (const auto& [label, idx] : *g) {
    ev.classes.push_back(label);
  }
  const std::size_t n = ev.classes.size();
  ev.gated.assign(n, std::vector<int>(n + 1, 0));
  ev.forest.assign(n, std::vector<int>(n + 1, 0));
  std::vector<double> true_probability(n, 0.0);
  std::vector<LabelledFeatures> train;
  for (std::size_t i = 0; i < examples.size(); ++i) {
    train.clear();
    for (std::size_t j = 0; j < examples.size(); ++j) {
      if (j != i) {
        train.push_back(examples[j]);
      }
    }
    auto model = Recognizer::train(train, config);
    if (!model) {
      return fail("leaving out exploration " + std::to_string(i) + ": " + model.error().message);
    }
    auto r = model->recognize(examples[i].features);
    if (!r) {
      return fail("exploration " + std::to_string(i) + ": " + r.error().message);
    }
    const std::size_t truth = class_index(ev.classes, examples[i].label);
    ev.gated[truth][class_index(ev.classes, r->label)] += 1;
    ev.forest[truth][class_index(ev.classes, r->candidates.front().label)] += 1;
    for (const auto& c : r->candidates) {
      if (c.label == examples[i].label) {
        true_probability[truth] += c.probability;
      }
    }
    ev.tests += 1;
    ev.wrongly_unknown += r->unknown ? 1 : 0;
  }
  for (std::size_t c = 0; c < n; ++c) {
    int total = 0;
    for (int v : ev.gated[c]) {
      total += v;
    }
    ev.gated_accuracy.push_back(static_cast<double>(ev.gated[c][c]) / total);
    ev.forest_accuracy.push_back(static_cast<double>(ev.forest[c][c]) / total);
    ev.mean_gated_accuracy += ev.gated_accuracy.back() / static_cast<double>(n);
    ev.mean_forest_accuracy += ev.forest_accuracy.back() / static_cast<double>(n);
    ev.mean_true_probability += true_probability[c] / total / static_cast<double>(n);
  }
  return ev;
}

Result<OpenSetEvaluation> leave_one_object_out(std::span<const LabelledFeatures> examples,
                                               const RecognitionConfig& config) {
  auto g = group(examples);
  if (!g) {
    return fail(g.error());
  }
  if (g->size() < 3) {
    return fail("open-set evaluation needs at least three objects");
  }
  std::size_t max_trials = 0;
  for (const auto& [label, idx] : *g) {
    max_trials = std::max(max_trials, idx.size());
  }
  OpenSetEvaluation ev;
  int known_unknown_total = 0;
  for (const auto& [left_out, left_idx] : *g) {
    ev.classes.push_back(left_out);
    int unknown = 0;
    int tests = 0;
    int known_unknown = 0;
    int known_tests = 0;
    for (std::size_t k = 0; k < max_trials; ++k) {
      std::vector<LabelledFeatures> train;
      std::vector<std::size_t> held;
      for (const auto& [label, idx] : *g) {
        if (label == left_out) {
          continue;
        }
        for (std::size_t t = 0; t < idx.size(); ++t) {
          if (t == k) {
            held.push_back(idx[t]);
          } else {
            train.push_back(examples[idx[t]]);
          }
        }
      }
      auto model = Recognizer::train(train, config);
      if (!model) {
        return fail("leaving out " + left_out + ": " + model.error().message);
      }
      for (std::size_t i : left_idx) {
        auto r = model->recognize(examples[i].features);
        if (!r) {
          return fail("exploration " + std::to_string(i) + ": " + r.error().message);
        }
        unknown += r->unknown ? 1 : 0;
        tests += 1;
      }
      for (std::size_t i : held) {
        auto r = model->recognize(examples[i].features);
        if (!r) {
          return fail("exploration " + std::to_string(i) + ": " + r.error().message);
        }
        known_unknown += r->unknown ? 1 : 0;
        known_tests += 1;
      }
    }
    ev.unknown_share.push_back(static_cast<double>(unknown) / tests);
    ev.known_unknown_share.push_back(
        known_tests > 0 ? static_cast<double>(known_unknown) / known_tests : 0.0);
    ev.unknown_tests += tests;
    ev.known_tests += known_tests;
    known_unknown_total += known_unknown;
    ev.mean_unknown_share += ev.unknown_share.back();
  }
  ev.mean_unknown_share /= static_cast<double>(ev.classes.size());
  ev.known_wrongly_unknown_share =
      ev.known_tests > 0 ? static_cast<double>(known_unknown_total) / ev.known_tests : 0.0;
  return ev;
}

}  // namespace palpa::recognition
