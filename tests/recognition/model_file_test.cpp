// The model file: a save/load round trip predicts exactly as the trained model did; files of
// another version, truncated, corrupted or not models at all are refused with a clear message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
    path_ = (dir_ / "model.yaml").string();
    auto s = model_->save(path_);
    ASSERT_TRUE(s) << s.error().message;
    std::ifstream in(path_);
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
  }

  std::string write(const std::string& name, const std::string& text) {
    const auto p = (dir_ / name).string();
    std::ofstream(p) << text;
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
  EXPECT_EQ(loaded->info().config.seed, 1234u);
  EXPECT_EQ(loaded->info().config.forest.n_trees, 30);
  EXPECT_EQ(loaded->info().training_samples, model_->info().training_samples);
  ASSERT_EQ(loaded->classes().size(), model_->classes().size());
  for (std::size_t c = 0; c < loaded->classes().size(); ++c) {
    EXPECT_EQ(loaded->classes()[c].label, model_->classes()[c].label);
    EXPECT_EQ(loaded->classes()[c].mean, model_->classes()[c].mean);
    EXPECT_EQ(loaded->classes()[c].spread, model_->classes()[c].spread);
  }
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

TEST_F(RecognitionModelFile, OtherVersionIsRefused) {
  const auto pos = text_.find("version: 1\n");
  ASSERT_NE(pos, std::string::npos);
  const std::string t = splice(text_, pos, 11, "version: 2\n");
  expect_refused(write("v2.yaml", t), "model version 2, this palpa reads version 1");
}

TEST_F(RecognitionModelFile, TruncatedFilesAreRefused) {
  // Cut at many places, at line ends (still valid YAML) and inside lines.
  int cuts = 0;
  for (std::size_t n = 0; n < text_.size(); n += text_.size() / 97 + 1) {
    auto p = write("cut.yaml", text_.substr(0, n));
    auto m = Recognizer::load(p);
    EXPECT_FALSE(m) << "truncated at " << n << " of " << text_.size() << " accepted";
    if (!m) {
      EXPECT_NE(m.error().message.find(p), std::string::npos);
    }
    ++cuts;
  }
  std::size_t line_end = 0;
  int lines = 0;
  while ((line_end = text_.find('\n', line_end + 1)) != std::string::npos &&
         line_end + 1 < text_.size()) {
    if (++lines % 7 != 0) {
      continue;
    }
    auto m = Recognizer::load(write("cut.yaml", text_.substr(0, line_end + 1)));
    EXPECT_FALSE(m) << "truncated after line " << lines << " accepted";
  }
  EXPECT_GT(cuts, 90);
}

TEST_F(RecognitionModelFile, CorruptFilesAreRefused) {
  expect_refused((dir_ / "missing.yaml").string(), "cannot open");
  expect_refused(write("empty.yaml", ""), "");
  expect_refused(write("garbage.yaml", std::string("\x01\x02{{[[: :]]\n\xff")), "");
  expect_refused(write("other.yaml", "%YAML:1.0\n---\nformat: \"something else\"\nversion: 1\n"),
                 "format is 'something else'");

  // A forest whose split refers to a feature the model does not have.
  std::string t = text_;
  const auto var = t.find("{ var:");
  ASSERT_NE(var, std::string::npos);
  const auto end = t.find_first_of(",\n}", var);
  t = splice(t, var, end - var, "{ var:7");
  auto m = Recognizer::load(write("badvar.yaml", t));
  EXPECT_FALSE(m);

  // A class whose spread does not follow from its statistics.
  t = text_;
  const auto spread = t.find("spread: [ ");
  ASSERT_NE(spread, std::string::npos);
  t = splice(t, spread + 10, 0, "9");
  expect_refused(write("spread.yaml", t), "");

  // A number where a string belongs.
  t = text_;
  const auto method = t.find("method: palpa");
  ASSERT_NE(method, std::string::npos);
  t = splice(t, method, 13, "method: 3");
  expect_refused(write("method.yaml", t), "hyperparameters.method");
}

// Issue 16: OpenCV's YAML parser spins forever on some inputs (the fuzzer's find in
// tests/fuzz/model_file/hang/); the reader refuses anything that is not the form cv::FileStorage
// writes before OpenCV sees it. The file below took that spin; it must be refused at once.
TEST_F(RecognitionModelFile, TextNotInTheWrittenFormIsRefusedBeforeOpenCvParsesIt) {
  expect_refused(PALPA_SOURCE_DIR "/tests/fuzz/model_file/hang/filestorage_open_spins.yaml",
                 "not a model file");
  expect_refused(write("directive.yaml", text_ + "%YAML:1.0\n"), "not a model file");
  expect_refused(write("second.yaml", text_ + "---\nformat: x\n"), "holds one document");
  expect_refused(write("control.yaml", splice(text_, text_.find("format"), 0, "\x07")),
                 "a control character");
  expect_refused(write("latin1.yaml", splice(text_, text_.find("format"), 0, "\xe9")),
                 "not UTF-8 text");
  // Tabs, CR LF line ends and UTF-8 in a comment are text: the model loads.
  std::string crlf;
  for (const char c : text_) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  }
  crlf = splice(crlf, crlf.find("format"), 0, "# Küchenwaage\t\r\n");
  auto m = Recognizer::load(write("crlf.yaml", crlf));
  EXPECT_TRUE(m) << m.error().message;
}

}  // namespace
}  // namespace palpa::recognition
