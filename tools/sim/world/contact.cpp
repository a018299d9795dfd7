#include "tools/sim/world/contact.hpp"

#include <cmath>

namespace palpa::sim {

ContactModel::ContactModel(const PadSpec& pad, const StiffnessSpec& object, double object_width,
                           double d_offset)
    : pad_(pad), object_(object), object_width_(object_width), d_offset_(d_offset) {}

double ContactModel::pad_compression(double force) const {
  return force > 0.0 ? std::pow(force / pad_.k, 1.0 / pad_.n) : 0.0;
}

double ContactModel::object_compression(double force) const {
  if (force <= 0.0 || object_.kind == StiffnessKind::kRigid) {
    return 0.0;
  }
  return std::pow(force / object_.k, 1.0 / object_.n);
}

double ContactModel::force_at_width(double width) const {
  const double delta = contact_width() - width;
  if (!(delta > 0.0)) {
    return 0.0;
  }
  // closure(f) is continuous and strictly increasing from 0; the pads alone give an upper bound of
  // the force (the object's compliance can only lower it). Bisection on that bracket converges for
  // every model, including n < 1 where Newton's method is not safe near f = 0.
  double lo = 0.0;
  double hi = pad_.k * std::pow(delta, pad_.n);
  for (int i = 0; i < 200 && hi - lo > 1e-12 * (1.0 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (closure(mid) < delta ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ContactModel::width_at_force(double force) const {
  return contact_width() - closure(force);
}

}  // namespace palpa::sim
