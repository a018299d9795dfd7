#include "drivers/tactile/finger_pipeline.hpp"

#include <utility>

namespace palpa::tactile {

FingerPipeline::FingerPipeline(std::shared_ptr<const Calibration> calibration,
                               const PipelineOptions& options)
    : calibration_(std::move(calibration)),
      options_(options),
      bias_(options.bias_discard, options.bias_average),
      filter_(options.filter_threshold, options.filter_max_rejections) {}

FrameOutcome FingerPipeline::process(std::span<const std::uint8_t> frame, Wrench& wrench) noexcept {
  auto counts = decode_frame(frame);
  if (!counts) {
    error_ = counts.error();
    return FrameOutcome::kBadFrame;
  }
  Volts volts;
  counts_to_volts(*counts, volts);
  return process_volts(volts, wrench);
}

FrameOutcome FingerPipeline::process_volts(const Volts& volts, Wrench& wrench) noexcept {
  volts_ = volts;
  bool forced = false;
  if (options_.logic_filter) {
    switch (filter_.process(volts)) {
      case FilterVerdict::kRejected:
        return FrameOutcome::kGlitch;
      case FilterVerdict::kForced:
        forced = true;
        break;
      case FilterVerdict::kAccepted:
        break;
    }
  }
  if (!bias_.process(volts, debiased_)) {
    return FrameOutcome::kBiasing;
  }
  calibration_->evaluate(debiased_, wrench);
  return forced ? FrameOutcome::kWrenchForced : FrameOutcome::kWrench;
}

void FingerPipeline::reset() noexcept {
  bias_.reset();
  filter_.reset();
}

}  // namespace palpa::tactile
