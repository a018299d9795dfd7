// Pads and object in series (physics.md §3.2–3.3).
#include <gtest/gtest.h>

#include <cmath>

#include "tools/sim/world/contact.hpp"

namespace palpa::sim {
namespace {

TEST(SimContact, RigidObjectCompressesOnlyThePads) {
  const PadSpec pad{5.3e6, 2.0, 2500.0};
  const ContactModel c(pad, StiffnessSpec{StiffnessKind::kRigid, 0.0, 1.0}, 0.040, -0.008);
  EXPECT_DOUBLE_EQ(c.contact_width(), 0.048);
  EXPECT_EQ(c.force_at_width(0.0481), 0.0);
  EXPECT_EQ(c.force_at_width(0.048), 0.0);
  // 1 mm of closure: f = k·Δ² = 5.3 N.
  EXPECT_NEAR(c.force_at_width(0.047), 5.3, 1e-9);
  EXPECT_NEAR(c.width_at_force(5.3), 0.047, 1e-12);
}

TEST(SimContact, LinearObjectInSeries) {
  const PadSpec pad{5.3e6, 2.0, 2500.0};
  const ContactModel c(pad, StiffnessSpec{StiffnessKind::kLinear, 3418.0, 1.0}, 0.062, -0.008);
  for (double f : {0.1, 1.0, 5.0, 10.0}) {
    const double closure = std::sqrt(f / 5.3e6) + f / 3418.0;
    EXPECT_NEAR(c.closure(f), closure, 1e-15);
    EXPECT_NEAR(c.force_at_width(0.070 - closure), f, 1e-9 * f);
  }
}

TEST(SimContact, PowerLawObject) {
  const PadSpec pad{5.3e6, 2.0, 2500.0};
  const ContactModel c(pad, StiffnessSpec{StiffnessKind::kPower, 2e5, 1.5}, 0.096, -0.008);
  const double f = 8.0;
  const double closure = std::sqrt(f / 5.3e6) + std::pow(f / 2e5, 1.0 / 1.5);
  EXPECT_NEAR(c.force_at_width(c.contact_width() - closure), f, 1e-8);
}

}  // namespace
}  // namespace palpa::sim
