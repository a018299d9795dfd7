#include "estimation/recognition/from_estimate.hpp"

namespace palpa::recognition {

Features features_from(const estimation::Estimate& e) {
  Features f;
  if (e.mass) {
    f.mass = Measured{e.mass->value, e.mass->std};
  }
  if (e.stiffness) {
    const auto& s = *e.stiffness;
    if (s.model == estimation::StiffnessModel::kRigid) {
      f.rigid = true;
    } else if (s.k) {
      // A missing spread is unknown, not zero (features.hpp).
      const double k_std = s.std.value_or(kUnknownSpread);
      if (s.model == estimation::StiffnessModel::kLinear) {
        f.stiffness = Measured{*s.k, k_std};
      } else if (s.n) {
        // With n's spread but no correlation (an estimate from elsewhere) the widest spread.
        f.stiffness = effective_stiffness(*s.k, *s.n, k_std, s.n_std.value_or(0.0),
                                          s.n_std ? s.k_n_correlation : std::optional<double>(0.0));
      }
    }
  }
  if (e.friction) {
    const auto& fr = *e.friction;
    if (fr.mu_s) {
      f.mu_s = Measured{*fr.mu_s, fr.mu_s_std.value_or(kUnknownSpread)};
    }
    if (fr.mu_k) {
      f.mu_k = Measured{*fr.mu_k, fr.mu_k_std.value_or(kUnknownSpread)};
    }
  }
  return f;
}

TraceFeatures features_of_trace(const estimation::Trace& trace, const std::string& name,
                                const estimation::EstimationOptions& options) {
  TraceFeatures out;
  out.label = trace.header.label;
  out.estimate = estimation::estimate_trace(trace, name, options);
  out.features = features_from(out.estimate);
  return out;
}

}  // namespace palpa::recognition
