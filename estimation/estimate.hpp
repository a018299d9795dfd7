// What one exploration's estimation found: the values with their spread, and what could not be
// estimated (null, with the reason in `warnings`). The shape follows interfaces.md ("Result of
// estimate / explore / run with --json"); estimate_json.hpp converts it to and from that JSON.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace palpa::estimation {

// Which variant of the methods of physics.md §3 produced an estimate.
enum class Method { kPalpa, kThesis };

struct MassEstimate {
  double value = 0.0;  // kg
  double std = 0.0;    // kg, one standard deviation
};

// Centre of mass in the grasp frame (physics.md §1) of the trace's grasp.
struct ComEstimate {
  // m; null where the component is not observable (its std above the configured bound).
  std::array<std::optional<double>, 3> value{};
  std::array<double, 3> std{};  // m, reported even for a component that is not observable
  std::array<bool, 3> observable{};
};

// Pad model of the pair of pads, f = k·dⁿ (physics.md §3.2); "quadratic" means n = 2.
struct PadEstimate {
  std::string model = "quadratic";  // "quadratic" | "power"
  double k = 0.0;                   // N/mⁿ
  double n = 2.0;
  std::optional<double> std;    // std of k; null when the model came from the trace header
  std::optional<double> n_std;  // std of n; null when n was fixed
};

enum class StiffnessModel { kRigid, kLinear, kPower };

// Object stiffness, f = k·δⁿ with δ the object's own compression (physics.md §3.3).
struct StiffnessEstimate {
  StiffnessModel model = StiffnessModel::kRigid;
  std::optional<double> k;    // N/mⁿ; null for a rigid object
  std::optional<double> n;    // 1 for linear; null for a rigid object
  std::optional<double> std;  // std of k; null for a rigid object
  std::optional<double> n_std;
  // Correlation of ln k and n in the power-law fit (strongly positive with δ in metres, ln δ < 0:
  // the data fix f within their range, not k and n apart); null for a linear or rigid object. The
  // secant stiffness's spread needs it (recognition/features.hpp).
  std::optional<double> k_n_correlation;
  std::optional<double> contact_width;  // m, gripper width where the object is first touched
};

// Friction between pads and object (physics.md §3.4). The thesis method has no μ_k.
struct FrictionEstimate {
  std::optional<double> mu_s;
  std::optional<double> mu_k;
  std::optional<double> sigma;  // viscous coefficient per finger, N·s/m
  std::optional<double> mu_s_std;
  std::optional<double> mu_k_std;
  std::optional<double> sigma_std;
};

struct Estimate {
  std::string trace;                 // path or run id
  std::optional<std::string> label;  // the object's name where the trace carries one
  Method method = Method::kPalpa;
  std::optional<MassEstimate> mass;
  std::optional<ComEstimate> com;
  std::optional<double> condition_number;  // column-scaled, of the rotate-phase LS
  std::optional<PadEstimate> pad;
  std::optional<StiffnessEstimate> stiffness;
  std::optional<FrictionEstimate> friction;
  std::vector<std::string> warnings;
};

const char* to_string(Method method);
const char* to_string(StiffnessModel model);

}  // namespace palpa::estimation
