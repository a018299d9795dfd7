// Calibration files of protocols.md §2.7: the linear 6×25 matrix and NET_FILE.txt.
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 at -O3: a false -Wrestrict inside std::string's operator+ (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/linear_calibration.hpp"
#include "drivers/tactile/network_calibration.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include "tests/common/counting_new.hpp"

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace {

using namespace palpa::tactile;

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) {
    s += l;
    s += '\n';
  }
  return s;
}

std::string repeat(const std::string& v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    s += (i == 0 ? "" : " ") + v;
  }
  return s;
}

// A small network, one record field per line (line numbers in the comments):
//   record 1, line 1: PCA 25 → 2, mean = 0.5 at slot 0, U[0][0] = 1, U[1][1] = 2, else 0
//                     → y0 = x0 − 0.5, y1 = 2·x1
//   record 2, line 28: map-min-max, min (−1, 0), max (1, 4) → z0 = y0, z1 = y1/2 − 1
//   record 3, line 31: fully connected 2 → 2 tansig, W = [[1, 0], [0.5, −1]], b = (0, 0.25)
//   record 4, line 35: fully connected 2 → 6 linear, W rows (1,0) (0,1) (1,1) (2,0) (0,−3) (.5,.5),
//                      b = (0, 0, 0, 0, 0, 1)
//   record 5, line 43: reverse map-min-max, min (−10, −10, −20, 0, −1, −1), max (10, 10, 20, 2, 1,
//   1) line 46: end marker
std::vector<std::string> small_network_lines() {
  std::vector<std::string> l;
  l.push_back("1 25 2");
  l.push_back("0.5 " + repeat("0", 24));
  l.push_back("1 0");
  l.push_back("0 2");
  for (int i = 2; i < 25; ++i) {
    l.push_back("0 0");
  }
  l.push_back("2 2");
  l.push_back("-1 0");
  l.push_back("1 4");
  l.push_back("4.0000000000E+00 2 2 1");  // written by %.10E: codes are read as reals
  l.push_back("1 0");
  l.push_back("0.5 -1");
  l.push_back("0 0.25");
  l.push_back("4 2 6 2");
  for (const char* row : {"1 0", "0 1", "1 1", "2 0", "0 -3", "5.0000000000E-01 +0.5"}) {
    l.push_back(row);
  }
  l.push_back("0 0 0 0 0 1");
  l.push_back("3 6");
  l.push_back("-10 -10 -20 0 -1 -1");
  l.push_back("10 10 20 2 1 1");
  l.push_back("0");
  return l;
}

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::temp_directory_path() /
             ("palpa_tactile_calib_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(TactileNetwork, WrittenReadBackAndEvaluatedAgainstHandComputedValues) {
  const auto lines = small_network_lines();
  ASSERT_EQ(lines.size(), 46U);
  const auto path = temp_dir() / "NET_FILE.txt";
  {
    std::ofstream out(path);
    out << join(lines);
  }
  auto calibration = load_calibration(path.string());
  ASSERT_TRUE(calibration.ok()) << calibration.error().message;
  EXPECT_EQ((*calibration)->kind(), "network");

  Volts v = Volts::Constant(0.37);  // slots 2..24 do not reach the output (zero PCA rows)
  v(0) = 1.5;
  v(1) = 1.0;
  Wrench w;
  (*calibration)->evaluate(v, w);
  // By hand: y = (1, 2); z = (1, 0); h0 = tanh(1) = 0.76159415595576488812,
  // h1 = tanh(0.5·1 − 0 + 0.25) = tanh(0.75) = 0.63514895238728731921;
  // o = (h0, h1, h0 + h1, 2·h0, −3·h1, (h0 + h1)/2 + 1);
  // out_i = (max − min)/2 · (o_i + 1) + min = (10·o0, 10·o1, 20·o2, 2·h0 + 1, −3·h1, o5).
  EXPECT_NEAR(w(0), 7.6159415595576488812, 1e-12);
  EXPECT_NEAR(w(1), 6.3514895238728731921, 1e-12);
  EXPECT_NEAR(w(2), 27.934862166861044147, 1e-12);
  EXPECT_NEAR(w(3), 2.5231883119115297762, 1e-12);
  EXPECT_NEAR(w(4), -1.9054468571618619576, 1e-12);
  EXPECT_NEAR(w(5), 1.6983715541715261037, 1e-12);
  std::filesystem::remove_all(path.parent_path());
}

TEST(TactileNetwork, FormatThenParseGivesTheSameNetwork) {
  auto net = NetworkCalibration::parse(join(small_network_lines()), "net.txt");
  ASSERT_TRUE(net.ok()) << net.error().message;
  auto again = NetworkCalibration::parse(NetworkCalibration::format(net->layers()), "again.txt");
  ASSERT_TRUE(again.ok()) << again.error().message;
  Volts v = Volts::LinSpaced(0.0, 1.0);
  Wrench a, b;
  net->evaluate(v, a);
  again->evaluate(v, b);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(TactileNetwork, EvaluationAllocatesNothing) {
  auto net = NetworkCalibration::parse(join(small_network_lines()), "net.txt");
  ASSERT_TRUE(net.ok());
  LinearMatrix k = LinearMatrix::Random();
  LinearCalibration lin(k);
  Volts v = Volts::LinSpaced(-0.2, 0.3);
  Wrench w;
  {  // the counter does see heap allocations
    const std::uint64_t start = palpa::test::allocations();
    auto probe = std::make_unique<int>(1);
    ASSERT_GT(palpa::test::allocations(), start);
  }
  const std::uint64_t before = palpa::test::allocations();
  for (int i = 0; i < 1000; ++i) {
    net->evaluate(v, w);
    lin.evaluate(v, w);
  }
  EXPECT_EQ(palpa::test::allocations(), before);
}

struct Malformed {
  const char* what;
  std::string text;
  std::string message;
};

std::vector<std::string> with_line(std::vector<std::string> lines, std::size_t line_no,
                                   const std::string& text) {
  lines[line_no - 1] = text;
  return lines;
}

TEST(TactileNetwork, MalformedFilesAreRejectedWithTheRightMessage) {
  const auto good = small_network_lines();
  std::vector<std::string> no_end(good.begin(), good.end() - 1);
  std::vector<std::string> trailing = good;
  trailing.push_back("5");
  const std::string mins24 = repeat("-1", 24);
  const std::string maxs24 = repeat("1", 24);
  const std::vector<Malformed> cases = {
      {"no end marker", join(no_end),
       "net.txt: record 6: file ends before the end marker (code 0)"},
      {"empty", "", "net.txt: record 1: file ends before the end marker (code 0)"},
      {"only the end marker", "0\n", "net.txt: no layer before the end marker (code 0)"},
      {"unknown code", "7\n0\n", "net.txt: record 1 (line 1): unknown layer code 7"},
      {"code not whole", "2.5\n",
       "net.txt: record 1 (line 1): layer code '2.5' is not a whole number"},
      {"nan weight", join(with_line(good, 32, "1 nan")),
       "net.txt: record 3 (fully connected, line 31): W: value 2 of 4 (line 32): not a finite "
       "number 'nan'"},
      {"text weight", join(with_line(good, 33, "0.5 minus-one")),
       "net.txt: record 3 (fully connected, line 31): W: value 4 of 4 (line 33): not a number "
       "'minus-one'"},
      {"size above the limit", "4 25 100000 1\n",
       "net.txt: record 1 (fully connected, line 1): nNeurons 100000 out of range 1..1024"},
      {"size not whole", join(with_line(good, 1, "1 25.5 2")),
       "net.txt: record 1 (pca, line 1): nIn '25.5' is not a whole number"},
      {"unknown activation", join(with_line(good, 31, "4 2 2 3")),
       "net.txt: record 3 (fully connected, line 31): activation 3 out of range 1..2"},
      {"truncated record", "1 25 2\n0.5\n",
       "net.txt: record 1 (pca, line 1): mean: value 2 of 25: file ends inside the record"},
      {"max not above min", join(with_line(good, 30, "1 0")),
       "net.txt: record 2 (map-min-max, line 28): element 2: max 0 not above min 0"},
      {"data after the end", join(trailing),
       "net.txt: line 47: data after the end marker (code 0)"},
      {"wrong input size", "2 24\n" + mins24 + "\n" + maxs24 + "\n0\n",
       "net.txt: record 1 (map-min-max, line 1): 24 inputs, the network input is 25 taxels"},
      {"sizes do not chain",
       "2 25\n" + repeat("-1", 25) + "\n" + repeat("1", 25) + "\n" + "4 24 6 2\n" +
           repeat("0", 144) + "\n" + repeat("0", 6) + "\n0\n",
       "net.txt: record 2 (fully connected, line 4): 24 inputs do not match the 25 outputs of "
       "record 1"},
      {"wrong output size", "2 25\n" + repeat("-1", 25) + "\n" + repeat("1", 25) + "\n0\n",
       "net.txt: the network ends with 25 outputs, expected 6 (Fx Fy Fz Mx My Mz)"},
  };
  for (const auto& c : cases) {
    auto net = NetworkCalibration::parse(c.text, "net.txt");
    ASSERT_FALSE(net.ok()) << c.what;
    EXPECT_EQ(net.error().message, c.message) << c.what;
  }
}

TEST(TactileNetwork, MissingFileNamesThePath) {
  auto c = load_calibration("/nonexistent-palpa/NET_FILE.txt");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message,
            "/nonexistent-palpa/NET_FILE.txt: cannot open: No such file or directory");
}

std::string linear_text(int rows, int cols) {
  std::string s;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      s += (c == 0 ? "" : " ") + std::to_string(r == c ? 1.5 * (r + 1) : 0.0);
    }
    s += '\n';
  }
  return s;
}

TEST(TactileLinear, ParsesSixRowsOfTwentyFiveAndMultiplies) {
  auto lin = LinearCalibration::parse("\n" + linear_text(6, 25) + "\n", "K.txt");
  ASSERT_TRUE(lin.ok()) << lin.error().message;
  Volts v = Volts::Zero();
  for (int i = 0; i < 6; ++i) {
    v(i) = 0.1 * (i + 1);
  }
  v(20) = 9.0;  // column 20 is zero in every row
  Wrench w;
  lin->evaluate(v, w);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(w(i), 1.5 * (i + 1) * 0.1 * (i + 1), 1e-12) << i;
  }
  auto again = LinearCalibration::parse(LinearCalibration::format(lin->matrix()), "K2.txt");
  ASSERT_TRUE(again.ok());
  EXPECT_LT((again->matrix() - lin->matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TactileLinear, MalformedFilesNameTheRow) {
  std::string inf_text = linear_text(6, 25);
  inf_text.replace(inf_text.find("0.000000"), 8, "inf");
  const std::vector<Malformed> cases = {
      {"short row", linear_text(2, 25) + linear_text(1, 24) + linear_text(3, 25),
       "K.txt: line 3: row 3: 24 numbers, expected 25"},
      {"long row", linear_text(1, 26), "K.txt: line 1: row 1: more than 25 numbers"},
      {"five rows", linear_text(5, 25), "K.txt: 5 rows, expected 6 (Fx Fy Fz Mx My Mz)"},
      {"seven rows", linear_text(7, 25), "K.txt: line 7: more than 6 rows"},
      {"infinite", inf_text, "K.txt: line 1: row 1, column 2: not a finite number 'inf'"},
      {"text", "1 2 x\n", "K.txt: line 1: row 1, column 3: not a number 'x'"},
  };
  for (const auto& c : cases) {
    auto lin = LinearCalibration::parse(c.text, "K.txt");
    ASSERT_FALSE(lin.ok()) << c.what;
    EXPECT_EQ(lin.error().message, c.message) << c.what;
  }
}

TEST(TactileLinear, ShippedSimulatedFingerFilesLoad) {
  const std::string dir = std::string(PALPA_SOURCE_DIR) + "/config/fingers/";
  for (const char* file : {"sim1/K_sim1.txt", "sim2/K_sim2.txt", "sim2/NET_FILE.txt"}) {
    auto c = load_calibration(dir + file);
    EXPECT_TRUE(c.ok()) << file << ": " << (c.ok() ? "" : c.error().message);
  }
  // sim2's network computes the same as its linear matrix (docs/tactile.md).
  auto lin = load_calibration(dir + "sim2/K_sim2.txt");
  auto net = load_calibration(dir + "sim2/NET_FILE.txt");
  ASSERT_TRUE(lin.ok() && net.ok());
  Volts v = Volts::LinSpaced(-0.3, 0.4);
  Wrench a, b;
  (*lin)->evaluate(v, a);
  (*net)->evaluate(v, b);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
