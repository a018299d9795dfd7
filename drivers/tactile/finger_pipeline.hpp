// One finger's processing chain, frame bytes to wrench (protocols.md §2.5–§2.7):
//   50 bytes → counts → volts → logic filter → bias removal → calibration → wrench.
// Pure and allocation-free per frame; the sessions and the benchmark run the same code.
#pragma once

#include "drivers/tactile/bias_remover.hpp"
#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/frame_codec.hpp"
#include "drivers/tactile/logic_filter.hpp"

#include <memory>
#include <span>

namespace palpa::tactile {

struct PipelineOptions {
  bool logic_filter = true;
  double filter_threshold = LogicFilter::kDefaultThreshold;  // V
  int filter_max_rejections = LogicFilter::kDefaultMaxRejections;
  int bias_discard = BiasRemover::kDefaultDiscard;
  int bias_average = BiasRemover::kDefaultAverage;
};

enum class FrameOutcome {
  kWrench,        // a calibrated wrench was written
  kWrenchForced,  // likewise, accepted by the logic filter only after a run of rejections
  kBiasing,       // good frame, bias not known yet: no wrench
  kBadFrame,      // the bytes are not a frame (last_frame_error() says why)
  kGlitch,        // rejected by the logic filter
};

class FingerPipeline {
 public:
  FingerPipeline(std::shared_ptr<const Calibration> calibration, const PipelineOptions& options);

  FrameOutcome process(std::span<const std::uint8_t> frame, Wrench& wrench) noexcept;
  FrameOutcome process_volts(const Volts& volts, Wrench& wrench) noexcept;

  BiasRemover& bias() noexcept { return bias_; }
  const BiasRemover& bias() const noexcept { return bias_; }
  LogicFilter& filter() noexcept { return filter_; }
  const Volts& last_volts() const noexcept { return volts_; }  // raw volts of the last good frame
  const FrameError& last_frame_error() const noexcept { return error_; }
  const Calibration& calibration() const noexcept { return *calibration_; }
  // Forget bias and filter history (a re-plugged finger has a new bias).
  void reset() noexcept;

 private:
  std::shared_ptr<const Calibration> calibration_;
  PipelineOptions options_;
  BiasRemover bias_;
  LogicFilter filter_;
  Volts volts_ = Volts::Zero();
  Volts debiased_ = Volts::Zero();
  FrameError error_{FrameErrorCode::kWrongLength, 0};
};

}  // namespace palpa::tactile
