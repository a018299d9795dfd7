// The features recognition works on (physics.md §3.5): mass, stiffness, μ_s and μ_k of one
// exploration, each with its spread, and their scaling into the vector the forest and the open-set
// distance see. The COM is left out: it depends on where the object was grasped.
#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <optional>
#include <string_view>

#include "palpa/result.hpp"

namespace palpa::recognition {

// A measured quantity and its 1-sigma spread (same unit). std = +∞ where the estimate gave no
// spread: the feature is then left out of the open-set distance (and of its class's estimate
// spread in training), never taken as exact.
struct Measured {
  double value = 0.0;
  double std = 0.0;
};
inline constexpr double kUnknownSpread = std::numeric_limits<double>::infinity();

// What recognition needs from one exploration. A quantity the exploration could not support is
// empty. A rigid object has `rigid` set and no stiffness.
struct Features {
  std::optional<Measured> mass;  // kg
  bool rigid = false;
  std::optional<Measured> stiffness;  // N/m: linear k, or effective_stiffness() of a power law
  std::optional<Measured> mu_s;
  std::optional<Measured> mu_k;
};

// Scaled feature vector: [log mass, log stiffness, rigid, μ_s, μ_k].
//  - mass and stiffness enter as natural logs, so that their spreads are relative (a 1 % spread
//    is 0.01 whatever the object) and augmentation noise cannot make them negative;
//  - a rigid object has no stiffness: its log-stiffness is the constant kRigidLogStiffness (far
//    above any compliant object the pads can resolve) with zero spread, and the indicator is 1;
//    the open-set distance never compares a rigid exploration with a compliant class (infinite
//    distance), and leaves the log-stiffness term out between two rigid ones;
//  - μ_s and μ_k enter as they are (absolute spreads).
inline constexpr int kFeatureCount = 5;
enum FeatureIndex : int { kLogMass = 0, kLogStiffness = 1, kRigid = 2, kMuS = 3, kMuK = 4 };
inline constexpr std::array<std::string_view, kFeatureCount> kFeatureNames = {
    "log_mass", "log_stiffness", "rigid", "mu_s", "mu_k"};
// How each raw quantity becomes its feature; written into the model file and checked on load.
inline constexpr std::array<std::string_view, kFeatureCount> kFeatureScaling = {
    "ln(kg)", "ln(N/m); rigid: constant", "0 or 1", "identity", "identity"};
// ln(1e7 N/m): ten times the stiffest compliant object the silicone pads (≈ 5e6 N/m²) can tell
// from rigid at exploration forces.
inline constexpr double kRigidLogStiffness = 16.11809565095832;
// Reference force at which a power-law object's effective (secant) stiffness is taken.
inline constexpr double kReferenceForce = 5.0;  // N

using FeatureVector = Eigen::Matrix<double, kFeatureCount, 1>;

struct ScaledFeatures {
  FeatureVector value = FeatureVector::Zero();
  FeatureVector std = FeatureVector::Zero();  // per-estimate spread in scaled units
};

// Scales one exploration's features. Fails, saying which, when a quantity is missing, not finite,
// non-positive where a log is taken, or has a negative or NaN spread (+∞ is an unknown spread); a
// rigid exploration with a stiffness, too. Recognition does not guess a missing friction or mass:
// an exploration without them cannot be recognised (the caller says why instead).
Result<ScaledFeatures> scale(const Features& features);

// The secant stiffness F/d of f = k·dⁿ at kReferenceForce, with its spread from k's and n's and
// their correlation: ln S = (1 − 1/n) ln F + ln k / n, so var ln S = (σ_k/k)²/n² +
// (ln(F/k)/n²)²σ_n²
// + 2ρ(σ_k/k)σ_n ln(F/k)/n³. For n = 1 (σ_n = 0) this is k itself with k's spread. Where the
// correlation is unknown the worse sign is taken (the widest spread the two stds allow).
Measured effective_stiffness(double k, double n, double k_std, double n_std = 0.0,
                             std::optional<double> correlation = 0.0);

}  // namespace palpa::recognition
