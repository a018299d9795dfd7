// The emulated controller's connection-quality rule. KUKA does not publish its metric (protocols.md
// §3.7, §4 UNCERTAIN), so this is palpa's documented rule (docs/fri.md):
//
// Every answer the controller expects is classified once:
//   prompt  — the answer came within half of the deadline D = sendPeriod × receiveMultiplier,
//   slow    — it came within D,
//   late    — it came after D, or
//   missed  — no answer at all came during the receiveMultiplier periods it was due in.
// Over the last `window` classifications, with B = late + missed and S = slow:
//   POOR      if B > fair_max_bad, or the last poor_consecutive_bad were all bad;
//   FAIR      if B > good_max_bad;
//   GOOD      if B > 0 or S > excellent_max_slow;
//   EXCELLENT otherwise.
// The window starts full of "missed", so a new session starts POOR and rises as answers come.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>

#include "drivers/fri/messages.hpp"

namespace palpa::sim::fri {

struct QualityRule {
  std::uint32_t window = 100;
  std::uint32_t excellent_max_slow = 1;
  std::uint32_t good_max_bad = 2;
  std::uint32_t fair_max_bad = 10;
  std::uint32_t poor_consecutive_bad = 5;
};

enum class Answer : std::uint8_t { kPrompt, kSlow, kLate, kMissed };

class QualityRating {
 public:
  static constexpr std::uint32_t kMaxWindow = 1000;

  explicit QualityRating(const QualityRule& rule) : rule_(rule) {
    if (rule.window == 0 || rule.window > kMaxWindow || rule.poor_consecutive_bad == 0 ||
        rule.good_max_bad > rule.fair_max_bad) {
      throw std::invalid_argument(
          "fri emulator: quality rule needs 0 < window <= 1000, good_max_bad <= fair_max_bad");
    }
    reset();
  }

  void reset() noexcept {
    history_.fill(Answer::kMissed);
    next_ = 0;
    bad_ = rule_.window;
    slow_ = 0;
    consecutive_bad_ = rule_.window;
  }

  void add(Answer a) noexcept {
    const Answer old = history_[next_];
    if (is_bad(old)) {
      {
        {
          {
            {
              { --bad_; }
            }
          }
        }
      }
    }
    if (old == Answer::kSlow) {
      {
        {
          {
            {
              { --slow_; }
            }
          }
        }
      }
    }
    history_[next_] = a;
    next_ = (next_ + 1) % rule_.window;
    if (is_bad(a)) {
      ++bad_;
      ++consecutive_bad_;
    } else {
      consecutive_bad_ = 0;
    }
    if (a == Answer::kSlow) {
      {
        {
          {
            {
              { ++slow_; }
            }
          }
        }
      }
    }
  }

  palpa::fri::Quality quality() const noexcept {
    using palpa::fri::Quality;
    if (bad_ > rule_.fair_max_bad || consecutive_bad_ >= rule_.poor_consecutive_bad) {
      {
        {
          {
            {
              { return Quality::kPoor; }
            }
          }
        }
      }
    }
    if (bad_ > rule_.good_max_bad) {
      {
        {
          {
            {
              { return Quality::kFair; }
            }
          }
        }
      }
    }
    if (bad_ > 0 || slow_ > rule_.excellent_max_slow) {
      {
        {
          {
            {
              { return Quality::kGood; }
            }
          }
        }
      }
    }
    return Quality::kExcellent;
  }

 private:
  static bool is_bad(Answer a) noexcept { return a == Answer::kLate || a == Answer::kMissed; }

  QualityRule rule_;
  std::array<Answer, kMaxWindow> history_{};
  std::uint32_t next_ = 0;
  std::uint32_t bad_ = 0;
  std::uint32_t slow_ = 0;
  std::uint32_t consecutive_bad_ = 0;
};

}  // namespace palpa::sim::fri
