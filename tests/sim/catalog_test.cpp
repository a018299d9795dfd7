// The catalog loader: the shipped catalog, and clear errors that name the key path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {
namespace {

using ::testing::HasSubstr;

const std::string kCatalogPath = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";

constexpr const char* kMinimal = R"(version: 1
pad: {model: power, k: 5.3e6, n: 2.0, shear_stiffness: 2500.0}
sensor: {noise_force: 0.03, noise_moment: 0.0005, bias_force: 0.3, bias_moment: 0.003,
         crosstalk: 0.03, drift_force: 0.01, rate: 500}
objects:
  - name: cube
    mass: 0.2
    com: [0.001, 0.002, 0.003]
    width: 0.05
    stiffness: {model: linear, k: 1000.0}
    friction: {mu_s: 0.8, mu_k: 0.6, sigma: 0.4}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string error_of(const std::string& text) {
  auto c = parse_catalog(text, "test.yaml");
  EXPECT_FALSE(c.ok());
  return c.ok() ? std::string() : c.error().message;
}

TEST(SimCatalog, ShippedCatalogLoads) {
  auto c = load_catalog(kCatalogPath);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->objects.size(), 17u);
  EXPECT_DOUBLE_EQ(c->pad.k, 5.3e6);
  EXPECT_DOUBLE_EQ(c->pad.n, 2.0);
  EXPECT_DOUBLE_EQ(c->pad.shear_stiffness, 2500.0);
  EXPECT_DOUBLE_EQ(c->sensor.rate, 500.0);
  auto resin = c->object("resin_block");
  ASSERT_TRUE(resin.ok());
  EXPECT_EQ(resin->stiffness.kind, StiffnessKind::kRigid);
  EXPECT_DOUBLE_EQ(resin->mass, 0.348);
  auto denkmit = c->object("denkmit_m");
  ASSERT_TRUE(denkmit.ok());
  EXPECT_EQ(denkmit->stiffness.kind, StiffnessKind::kLinear);
  EXPECT_DOUBLE_EQ(denkmit->stiffness.k, 3418.0);
  EXPECT_DOUBLE_EQ(denkmit->com[2], 0.0016);
  EXPECT_DOUBLE_EQ(denkmit->friction.mu_s, 0.82);
  auto ball = c->object("ycb_054_softball");
  ASSERT_TRUE(ball.ok());
  EXPECT_EQ(ball->stiffness.kind, StiffnessKind::kPower);
  EXPECT_DOUBLE_EQ(ball->stiffness.n, 1.5);
}

TEST(SimCatalog, UnknownObjectNamesTheKnownOnes) {
  auto c = parse_catalog(kMinimal);
  ASSERT_TRUE(c.ok()) << c.error().message;
  auto o = c->object("sphere");
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error().message, HasSubstr("unknown object 'sphere'"));
  EXPECT_THAT(o.error().message, HasSubstr("cube"));
}

TEST(SimCatalog, BadValuesNameTheKeyPath) {
  EXPECT_THAT(error_of(replaced(kMinimal, "k: 1000.0", "k: -5")),
              HasSubstr("test.yaml: objects[0].stiffness.k: must be > 0"));
  EXPECT_THAT(error_of(replaced(kMinimal, "mass: 0.2", "mass: heavy")),
              HasSubstr("objects[0].mass: must be a number, got 'heavy'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "mu_k: 0.6", "mu_k: 0.9")),
              HasSubstr("objects[0].friction.mu_k: must not exceed mu_s"));
  EXPECT_THAT(error_of(replaced(kMinimal, "[0.001, 0.002, 0.003]", "[0.001, 0.002]")),
              HasSubstr("objects[0].com: must be a list of 3 numbers"));
  EXPECT_THAT(error_of(replaced(kMinimal, "model: linear", "model: squishy")),
              HasSubstr("objects[0].stiffness.model: must be 'rigid', 'linear' or 'power'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "rate: 500", "rate: .nan")),
              HasSubstr("sensor.rate: must be finite"));
  EXPECT_THAT(error_of(replaced(kMinimal, "version: 1", "version: 2")),
              HasSubstr("version: unsupported"));
}

TEST(SimCatalog, MissingAndUnknownKeys) {
  EXPECT_THAT(error_of(replaced(kMinimal, "    width: 0.05\n", "")),
              HasSubstr("objects[0].width: missing"));
  EXPECT_THAT(error_of(replaced(kMinimal, "mu_k: 0.6", "mu_kk: 0.6")),
              HasSubstr("objects[0].friction.mu_kk: unknown key"));
  EXPECT_THAT(error_of(replaced(kMinimal, "version: 1", "version: 1\ncolour: red")),
              HasSubstr("colour: unknown key"));
}

TEST(SimCatalog, DuplicateNames) {
  const std::string text = std::string(kMinimal) + R"(  - name: cube
    mass: 0.1
    com: [0, 0, 0]
    width: 0.03
    stiffness: {model: rigid}
    friction: {mu_s: 0.5, mu_k: 0.4, sigma: 0.1}
)";
  EXPECT_THAT(error_of(text), HasSubstr("objects[1].name: duplicate object name 'cube'"));
}

TEST(SimCatalog, SyntaxErrorGivesTheLine) {
  EXPECT_THAT(error_of("version: 1\npad: {model: power\nsensor: [\n"),
              HasSubstr("test.yaml: line "));
  EXPECT_THAT(error_of("version: 1\npad: {model: power\nsensor: [\n"),
              HasSubstr("YAML syntax error"));
  EXPECT_THAT(error_of(""), HasSubstr("empty document"));
}

TEST(SimCatalog, MissingFile) {
  auto c = load_catalog("/nonexistent/catalog.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.error().message, HasSubstr("/nonexistent/catalog.yaml: cannot open"));
}

}  // namespace
}  // namespace palpa::sim
