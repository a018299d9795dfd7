// palpactl's lines for a pad calibration (tools/palpactl/calibration_text.hpp): `status`'s section
// with a calibration in use, without one, and of a shape palpactl does not expect.
#include "tools/palpactl/calibration_text.hpp"

#include <gtest/gtest.h>

namespace palpactl {
namespace {

using nlohmann::json;

TEST(CalibrationText, TheCalibrationInUseWithItsRunDateAgeAndSpread) {
  const json section = json::parse(R"({"in_use": {"id": 3, "run_id": 12,
      "date": "2026-12-24T10:00:00.000Z", "age_s": 7265,
      "pad": {"model": "quadratic", "k": 5310000.0, "n": 2.0, "std": 21240.0, "n_std": null}},
      "configured": {"k": 4000000.0, "n": 2.0, "rel_std": 0.2}})");
  EXPECT_EQ(pad_calibration_line(section),
            "pad calibration 3 from run 12, 2026-12-24T10:00:00.000Z (2h 1m ago): quadratic k "
            "5.31e+06 ± 0.4 %, n 2");
}

TEST(CalibrationText, NoneSaysWhatIsUsedInsteadAndHowToCalibrate) {
  EXPECT_EQ(pad_calibration_line(json::parse(
                R"({"in_use": null, "configured": {"k": 4000000.0, "n": 2, "rel_std": 0.2}})")),
            "pad calibration: none: the configured explorer.pad_k 4e+06 ± 20 % (palpactl "
            "calibrate pads)");
  EXPECT_EQ(pad_calibration_line(json::parse(
                R"({"in_use": null, "configured": {"k": null, "n": 2, "rel_std": 0.2}})")),
            "pad calibration: none, and no explorer.pad_k: stiffness needs one (palpactl "
            "calibrate pads)");
}

TEST(CalibrationText, AnUnexpectedShapeNeverThrows) {
  EXPECT_EQ(pad_calibration_line(json("x")), "pad calibration: unknown (palpad did not say)");
  EXPECT_NO_THROW(pad_calibration_line(json::parse(R"({"in_use": {"pad": {"model": 3}}})")));
  EXPECT_NO_THROW(pad_calibration_line(json::parse(R"({"in_use": null, "configured": 5})")));
}

TEST(CalibrationText, AgesInTheirTwoLargestUnits) {
  EXPECT_EQ(age_text(5), "5s");
  EXPECT_EQ(age_text(125), "2m 5s");
  EXPECT_EQ(age_text(7265), "2h 1m");
  EXPECT_EQ(age_text(2 * 86400 + 3 * 3600), "2d 3h");
  EXPECT_EQ(age_text(-4), "0s");
}

}  // namespace
}  // namespace palpactl
