// The model file (version 2, JSON): a save/load round trip predicts exactly as the trained model
// did and writes the same text again; files of another version (version 1's YAML above all, which
// OpenCV's parser could hang on), truncated, corrupted, with a forest that could not be walked, or
// not models at all are refused with a clear message.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "estimation/recognition/recognizer.hpp"
#include "tests/recognition/synthetic.hpp"

namespace palpa::recognition {
namespace {

namespace fs = std::filesystem;

// text with [pos, pos + len) replaced (by concatenation: GCC 12 warns falsely on
// std::string::replace at -O3, -Wrestrict).
std::string splice(const std::string& text, std::size_t pos, std::size_t len,
                   const std::string& with) {
  return text.substr(0, pos) + with + text.substr(pos + len);
}

// text with the first `what` replaced by `with`; fails the test when `what` is not there.
std::string replaced(const std::string& text, const std::string& what, const std::string& with) {
  const auto pos = text.find(what);
  EXPECT_NE(pos, std::string::npos) << what;
  return pos == std::string::npos ? text : splice(text, pos, what.size(), with);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class RecognitionModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PALPA_BINARY_DIR) / "tests" / "recognition" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    RecognitionConfig c;
    c.forest.n_trees = 30;
    c.samples_per_estimate = 20;
    c.seed = 1234;
    auto m = Recognizer::train(testing::training_set(4, 61), c);
    ASSERT_TRUE(m) << m.error().message;
    model_.emplace(std::move(*m));
    path_ = (dir_ / "model.json").string();
    auto s = model_->save(path_);
    ASSERT_TRUE(s) << s.error().message;
    text_ = read_text(path_);
  }

  std::string write(const std::string& name, const std::string& text) {
    const auto p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  // Loading must fail, and the message must name the file and contain `expect`.
  void expect_refused(const std::string& path, const std::string& expect) {
    auto m = Recognizer::load(path);
    ASSERT_FALSE(m) << path << " was accepted";
    EXPECT_NE(m.error().message.find(path), std::string::npos) << m.error().message;
    EXPECT_NE(m.error().message.find(expect), std::string::npos) << m.error().message;
  }

  fs::path dir_;
  std::optional<Recognizer> model_;
  std::string path_;
  std::string text_;
};

TEST_F(RecognitionModelFile, RoundTripPredictsIdentically) {
  auto loaded = Recognizer::load(path_);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->info().version, kModelVersion);
  EXPECT_EQ(loaded->info().trained, model_->info().trained);
  EXPECT_EQ(loaded->info().palpa_version, model_->info().palpa_version);
  EXPECT_EQ(loaded->info().config.seed, 1234u);
  EXPECT_EQ(loaded->info().config.forest.n_trees, 30);
  EXPECT_EQ(loaded->info().config.min_spread_log_stiffness,
            model_->info().config.min_spread_log_stiffness);
  EXPECT_EQ(loaded->info().training_samples, model_->info().training_samples);
  ASSERT_EQ(loaded->classes().size(), model_->classes().size());
  for (std::size_t c = 0; c < loaded->classes().size(); ++c) {
    const auto& a = loaded->classes()[c];
    const auto& b = model_->classes()[c];
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.trials, b.trials);
    EXPECT_EQ(a.rigid, b.rigid);
    // Bit for bit: nlohmann writes the shortest text that reads back to the same double.
    EXPECT_EQ(a.mean, b.mean);
    EXPECT_EQ(a.trial_std, b.trial_std);
    EXPECT_EQ(a.estimate_std, b.estimate_std);
    EXPECT_EQ(a.spread, b.spread);
  }
  // What was read writes the same text again (thresholds and statistics included).
  ASSERT_TRUE(loaded->save((dir_ / "again.json").string()));
  EXPECT_EQ(read_text((dir_ / "again.json").string()), text_);
  EXPECT_FALSE(fs::exists(dir_ / "again.json.tmp"));

  std::mt19937_64 rng(8);
  int unknown = 0;
  for (int i = 0; i < 40; ++i) {
    auto f = testing::draw(testing::synthetic_objects()[static_cast<std::size_t>(i % 4)], rng);
    f.mu_s->value += 0.03 * (i % 7);  // some near class borders and beyond the gate
    auto a = model_->recognize(f);
    auto b = loaded->recognize(f);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->label, b->label);
    EXPECT_EQ(a->unknown, b->unknown);
    EXPECT_EQ(a->distance2, b->distance2);
    ASSERT_EQ(a->candidates.size(), b->candidates.size());
    for (std::size_t k = 0; k < a->candidates.size(); ++k) {
      EXPECT_EQ(a->candidates[k].label, b->candidates[k].label);
      EXPECT_EQ(a->candidates[k].probability, b->candidates[k].probability);
    }
    unknown += a->unknown ? 1 : 0;
  }
  EXPECT_GT(unknown, 0);  // the comparison covered the gate's both answers
  EXPECT_LT(unknown, 40);
}

TEST_F(RecognitionModelFile, LabelsInUtf8RoundTrip) {
  auto set = testing::training_set(2, 62);
  for (auto& e : set) {
    e.label = e.label == "alpha" ? "Küchenwaage \"grün\"" : e.label;
  }
  RecognitionConfig c;
  c.forest.n_trees = 3;
  c.samples_per_estimate = 5;
  auto m = Recognizer::train(set, c);
  ASSERT_TRUE(m) << m.error().message;
  const auto p = (dir_ / "utf8.json").string();
  ASSERT_TRUE(m->save(p));
  auto loaded = Recognizer::load(p);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->classes().front().label, "Küchenwaage \"grün\"");

  // A label that is not UTF-8 cannot be written as JSON: save says so, nothing is left behind.
  for (auto& e : set) {
    e.label = e.label == "bravo" ? std::string("caf\xe9") : e.label;
  }
  auto latin1 = Recognizer::train(set, c);
  ASSERT_TRUE(latin1);
  const auto q = (dir_ / "latin1.json").string();
  auto s = latin1->save(q);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cannot write " + q), std::string::npos) << s.error().message;
  EXPECT_FALSE(fs::exists(q));
  EXPECT_FALSE(fs::exists(q + ".tmp"));
}

TEST_F(RecognitionModelFile, OtherVersionIsRefused) {
  expect_refused(write("v3.json", replaced(text_, "\"version\": 2,", "\"version\": 3,")),
                 "model version 3, this palpa reads version 2 only: train the model again "
                 "(palpactl model train ...)");
}

// Issue 16: version 1 was YAML read by OpenCV's cv::FileStorage, which spins forever on some
// files (the fuzzer's finds in tests/fuzz/model_file/hang/). Such a file is refused before anything
// parses it, with what to do.
TEST_F(RecognitionModelFile, VersionOneIsRefusedUnparsed) {
  const std::string message =
      "a version-1 model file (YAML), this palpa reads version 2 only: train the model again "
      "(palpactl model train ...)";
  expect_refused(PALPA_SOURCE_DIR "/tests/fuzz/model_file/hang/filestorage_open_spins.yaml",
                 message);
  expect_refused(PALPA_SOURCE_DIR "/tests/fuzz/model_file/hang/filestorage_spins_on_text.yaml",
                 message);
  expect_refused(write("v1.yaml", "%YAML:1.0\n---\nformat: palpa-recognition-model\nversion: 1\n"),
                 message);
}

TEST_F(RecognitionModelFile, TruncatedFilesAreRefused) {
  // Cut at many places, inside values and between members. A cut that only drops the final line
  // end leaves the whole JSON text: that one loads.
  const std::size_t content = text_.find_last_not_of("\n") + 1;
  int cuts = 0;
  for (std::size_t n = 0; n < content; n += content / 97 + 1) {
    auto p = write("cut.json", text_.substr(0, n));
    auto m = Recognizer::load(p);
    ASSERT_FALSE(m) << "truncated at " << n << " of " << text_.size() << " accepted";
    EXPECT_NE(m.error().message.find(p), std::string::npos);
    EXPECT_NE(m.error().message.find("not valid JSON at byte"), std::string::npos)
        << m.error().message;
    ++cuts;
  }
  std::size_t line_end = 0;
  int lines = 0;
  while ((line_end = text_.find('\n', line_end + 1)) != std::string::npos &&
         line_end + 1 < content) {
    ++lines;
    auto m = Recognizer::load(write("cut.json", text_.substr(0, line_end + 1)));
    EXPECT_FALSE(m) << "truncated after line " << lines << " accepted";
  }
  EXPECT_GT(cuts, 90);
  EXPECT_GT(lines, 40);  // every member, class and tree is a line
  EXPECT_TRUE(Recognizer::load(write("whole.json", text_.substr(0, content))));
}

TEST_F(RecognitionModelFile, CorruptFilesAreRefused) {
  expect_refused((dir_ / "missing.json").string(), "cannot open");
  expect_refused(write("empty.json", ""), "not valid JSON at byte 0 (line 1, column 1)");
  expect_refused(write("garbage.json", std::string("\x01\x02{{[[: :]]\n\xff")),
                 "not valid JSON at byte 0");
  expect_refused(write("array.json", "[1, 2]"), "not a JSON object");
  expect_refused(write("other.json", R"({"format": "something else", "version": 2})"),
                 "format is 'something else'");
  // A string of the file reaches the message without its control characters.
  expect_refused(write("bell.json", R"({"format": "\u0007bell\n", "version": 2})"),
                 "format is '?bell?'");
  // The position of a syntax error, in bytes and lines, and nlohmann's reason.
  expect_refused(write("syntax.json", replaced(text_, "\"trained\":", "\"trained\" ")),
                 "not valid JSON at byte 88 (line 4, column 34): syntax error while parsing "
                 "object separator - unexpected string literal; expected ':'");
  expect_refused(write("overflow.json", replaced(text_, "\"mean\":[", "\"mean\":[1e999,")),
                 "number overflow");
  expect_refused(write("deep.json", std::string(100000, '[')), "nested deeper than 8");
  expect_refused(write("trailing.json", text_ + "{}"), "not valid JSON");

  // Members: a typo, one missing, a number where a string belongs, a tampered spread.
  expect_refused(write("typo.json", replaced(text_, "\"trained\":", "\"trainde\":")),
                 "the model: unknown member 'trainde'");
  expect_refused(write("method.json", replaced(text_, "\"method\":\"palpa\"", "\"method\":3")),
                 "hyperparameters.method: missing or not a string");
  expect_refused(write("seed.json", replaced(text_, "\"seed\":1234", "\"seed\":-1")),
                 "hyperparameters.seed: not an unsigned 64-bit integer");
  expect_refused(write("trials.json", replaced(text_, "\"trials\":4", "\"trials\":4.5")),
                 "classes[0].trials: not an integer");
  expect_refused(write("rigid.json", replaced(text_, "\"rigid\":false", "\"rigid\":0")),
                 "classes[0].rigid: not true or false");
  expect_refused(write("spread.json", replaced(text_, "\"spread\":[", "\"spread\":[9")),
                 "classes[0]: spreads inconsistent");
  expect_refused(write("label.json", replaced(text_, "\"label\":\"bravo\"", "\"label\":\"alpha\"")),
                 "classes[1]: label 'alpha' twice");
  expect_refused(
      write("scaling.json", replaced(text_, "\"reference_force\":5.0", "\"reference_force\":5.5")),
      "scaling: constants differ");
}

TEST_F(RecognitionModelFile, TreesThatCouldNotBeWalkedAreRefused) {
  const auto trees = text_.find(" \"trees\": [\n  [");
  ASSERT_NE(trees, std::string::npos);
  const auto first = trees + 14;                    // the first tree's '['
  const auto first_end = text_.find(",\n", first);  // not the last tree
  const std::string tree = text_.substr(first, first_end - first);
  ASSERT_EQ(tree.substr(0, 2), "[[");
  const auto root_end = tree.find(']');
  const std::string root = tree.substr(2, root_end - 2);  // "feature,threshold,left,right"
  ASSERT_EQ(std::count(root.begin(), root.end(), ','), 3) << root;
  const auto with_root = [&](const std::string& r) {
    return splice(text_, first + 2, root.size(), r);
  };
  const std::string threshold = root.substr(2, root.find(',', 2) - 2);

  expect_refused(write("feature.json", with_root("7," + threshold + ",1,2")),
                 "forest.trees[0][0]: feature 7 is not among the 5");
  expect_refused(write("backward.json", with_root("0," + threshold + ",0,2")),
                 "forest.trees[0][0]: a child that is not after the node inside its tree");
  expect_refused(write("outside.json", with_root("0," + threshold + ",1,100000")),
                 "a child that is not after the node inside its tree");
  expect_refused(write("float.json", with_root("0,0.1,1,2")),
                 "trees[0][0][1] (threshold): not a single-precision number");
  expect_refused(write("huge.json", with_root("0,1e300,1,2")), "not a single-precision number");
  expect_refused(write("leafmark.json", with_root("-1," + threshold + ",1,2")),
                 "trees[0][0][0] (feature): out of range");
  expect_refused(write("shape.json", with_root("0," + threshold + ",1")),
                 "trees[0][0]: not [feature, threshold, left, right] or [class]");
  expect_refused(write("class.json", with_root("4")), "forest.trees[0][0]: class 4 is not among");
  expect_refused(write("emptytree.json", splice(text_, first, tree.size(), "[]")),
                 "forest.trees[0]: no nodes");
  // One tree fewer than the hyperparameters say.
  expect_refused(write("fewer.json", splice(text_, first, tree.size() + 4, "")),  // ",\n  "
                 "forest: 29 trees, the model says 30");
  // A leaf alone is a whole tree: it loads.
  auto m = Recognizer::load(write("leaf.json", splice(text_, first, tree.size(), "[[2]]")));
  EXPECT_TRUE(m) << m.error().message;
}

// A thesis model holds no μ_k (uses_feature): it round-trips; one that lists μ_k statistics or
// splits on μ_k (as thesis models trained before issue 19 did) is refused with what to do.
TEST_F(RecognitionModelFile, ThesisModelWithMuKIsRefused) {
  auto m = Recognizer::train(testing::training_set(4, 61), RecognitionConfig::thesis());
  ASSERT_TRUE(m) << m.error().message;
  const auto path = (dir_ / "thesis.json").string();
  ASSERT_TRUE(m->save(path));
  auto back = Recognizer::load(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->info().config.method, Method::kThesis);
  const auto text = read_text(path);
  auto model = nlohmann::json::parse(text);
  bool splits = false;
  int inner = -1;  // the first tree's first inner node
  for (std::size_t i = 0; i < model["trees"][0].size(); ++i) {
    if (model["trees"][0][i].size() == 4 && inner < 0) {
      inner = static_cast<int>(i);
    }
  }
  for (const auto& tree : model["trees"]) {
    for (const auto& node : tree) {
      splits = splits || (node.size() == 4 && node[0] == kMuK);
    }
  }
  EXPECT_FALSE(splits);
  ASSERT_GE(inner, 0);

  const std::string expect =
      "mu_k, which the thesis method does not use (the thesis never measured mu_k; a thesis model "
      "trained before issue 19 did): train the model again (palpactl model train --method thesis";
  for (const char* member : {"mean", "trial_std", "estimate_std"}) {
    auto old = model;
    old["classes"][0][member][kMuK] = 0.45;
    expect_refused(write(std::string("old_") + member + ".json", old.dump()),
                   "classes[0]: " + expect);
  }
  auto old = model;
  old["trees"][0][static_cast<std::size_t>(inner)][0] = kMuK;
  expect_refused(write("old_tree.json", old.dump()),
                 "trees[0][" + std::to_string(inner) + "]: splits on " + expect);
  // A palpa model keeps μ_k: the same split loads (the feature is among its five).
  auto palpa = nlohmann::json::parse(text_);
  bool palpa_splits = false;
  for (const auto& tree : palpa["trees"]) {
    for (const auto& node : tree) {
      palpa_splits = palpa_splits || (node.size() == 4 && node[0] == kMuK);
    }
  }
  EXPECT_TRUE(palpa_splits);
}

TEST_F(RecognitionModelFile, JsonWhitespaceAndCrLfLoad) {
  std::string crlf;
  for (const char c : text_) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  }
  crlf = splice(crlf, crlf.find("\"format\""), 0, "\t \r\n");
  auto m = Recognizer::load(write("crlf.json", crlf));
  EXPECT_TRUE(m) << m.error().message;
}

}  // namespace
}  // namespace palpa::recognition
