// When a gripper command's completion reaches the explorer
// (daemon/exploration/gripper_completions.hpp): at the cycle the order of the recorded exchange
// fixes, whichever way the io_context interleaved the completion's posted handler with the next FRI
// cycle. The two orders below are the ones a live palpad shows (the next monitoring datagram read
// in a later turn, or already waiting in the same one: then its cycle runs before the posted
// handler); the capture holds the same order of records for both, and a replay shows the second
// (its pump, posted with the read handler's delivery, delivers the datagram before the handler's
// own posts run).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/exploration/gripper_completions.hpp"
#include "palpa/asio.hpp"

namespace {

using palpa::daemon::GripperCompletions;
namespace asio = palpa::asio;

// A cell on one io_context: WSG 50 reads (each posts the completion of the command it answers, as
// wsg50::Session does) and FRI cycles (each hands over what is due, as the cycle bridge's on_cycle
// does).
struct Rig {
  asio::io_context io;
  std::uint64_t reads = 0;
  std::uint64_t cycles = 0;
  GripperCompletions completions;
  bool direct = false;  // hand over in the posted handler (what palpad did before)
  std::vector<std::pair<std::uint32_t, std::uint64_t>> handed;  // (id, cycle it was seen at)
  std::uint64_t seen_at_cycle = 0;  // the explorer sees what was handed over at its next cycle

  // The read handler: the answer parsed, its completion posted.
  void answer_read(std::uint32_t id) {
    ++reads;
    asio::post(io, [this, id] {
      if (direct) {
        handed.emplace_back(id, cycles + 1);  // the explorer's next cycle sees it
      } else {
        ASSERT_TRUE(completions.add(id, true, {}, reads));
      }
    });
  }
  void cycle() {
    ++cycles;
    completions.cycle_started(cycles, reads);
    completions.take_due(cycles, [this](const GripperCompletions::Completion& c) {
      handed.emplace_back(c.id, cycles);
    });
  }
  std::uint64_t cycle_of(std::uint32_t id) const {
    for (const auto& [i, c] : handed) {
      if (i == id) {
        return c;
      }
    }
    return 0;
  }
};

// Records: cycles 1..3, the answer to command 7, cycles 4..6. `order` says how the completion's
// handler falls: 0 before cycle 4 (the datagram read in a later turn), 1 after cycle 4 (the
// datagram waiting in the same turn, or a replay).
std::uint64_t handed_at(int order, bool direct) {
  Rig r;
  r.direct = direct;
  for (int i = 0; i < 3; ++i) {
    r.cycle();
  }
  switch (order) {
    case 0:
      asio::post(r.io, [&r] { r.answer_read(7); });
      r.io.run();
      r.io.restart();
      asio::post(r.io, [&r] { r.cycle(); });
      break;
    case 1:
      asio::post(r.io, [&r] { r.answer_read(7); });
      asio::post(r.io, [&r] { r.cycle(); });  // already completed in the same reactor pass
      break;
  }
  r.io.run();
  r.io.restart();
  for (int i = 0; i < 2; ++i) {
    r.cycle();
  }
  EXPECT_EQ(r.completions.pending(), 0u);
  return r.cycle_of(7);
}

TEST(GripperCompletions, TheSameCycleWhicheverTurnTheHandlerRan) {
  EXPECT_EQ(handed_at(0, false), 5u) << "the second cycle after the answer";
  EXPECT_EQ(handed_at(1, false), 5u);
}

TEST(GripperCompletions, HandedOverAtOnceTheCycleDependsOnTheTurn) {
  // What made two of five fresh recordings of a four-phase run diverge in their replay: the
  // explorer saw the completion at cycle 4 or 5 for one and the same capture.
  EXPECT_EQ(handed_at(0, true), 4u);
  EXPECT_EQ(handed_at(1, true), 5u);
}

TEST(GripperCompletions, AnAnswerReadBeforeTheLatestCycle) {
  GripperCompletions c;
  c.cycle_started(1, 0);
  c.cycle_started(2, 1);  // one chunk (the answer) read between cycles 1 and 2
  ASSERT_TRUE(c.add(3, true, {}, 1));
  std::vector<std::uint64_t> at;
  for (std::uint64_t n = 3; n <= 4; ++n) {
    c.cycle_started(n, 1);
    c.take_due(n, [&](const GripperCompletions::Completion& done) {
      EXPECT_EQ(done.id, 3u);
      at.push_back(n);
    });
  }
  EXPECT_EQ(at, std::vector<std::uint64_t>{3});
  EXPECT_EQ(c.late(), 0u);
}

TEST(GripperCompletions, AHandlerLaterThanACycleIsCountedAndHandedOverNext) {
  GripperCompletions c;
  c.cycle_started(1, 0);
  c.cycle_started(2, 1);
  c.cycle_started(3, 1);  // the answer (chunk 1) came before cycle 2; its handler after cycle 3
  ASSERT_TRUE(c.add(9, false, "grasp: E_CMD_FAILED", 1));
  EXPECT_EQ(c.late(), 1u);
  c.cycle_started(4, 1);
  std::string message;
  bool ok = true;
  c.take_due(4, [&](const GripperCompletions::Completion& done) {
    message = std::string(done.text());
    ok = done.ok;
  });
  EXPECT_FALSE(ok);
  EXPECT_EQ(message, "grasp: E_CMD_FAILED");
  EXPECT_EQ(c.pending(), 0u);
}

TEST(GripperCompletions, InOrderCutToFitAndBounded) {
  GripperCompletions c;
  c.cycle_started(1, 0);
  const std::string longer(300, 'x');
  for (std::uint32_t id = 1; id <= GripperCompletions::kCapacity; ++id) {
    ASSERT_TRUE(c.add(id, true, id == 1 ? longer : std::string(), 0));
  }
  EXPECT_FALSE(c.add(99, true, {}, 0)) << "full: the caller hands it over at once";
  std::vector<std::uint32_t> ids;
  std::size_t first_length = 0;
  c.cycle_started(2, 0);
  c.take_due(2, [&](const GripperCompletions::Completion& done) {
    if (done.id == 1) {
      first_length = done.text().size();
    }
    ids.push_back(done.id);
  });
  ASSERT_EQ(ids.size(), GripperCompletions::kCapacity);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(ids[i], i + 1);
  }
  EXPECT_EQ(first_length, 160u);
}

}  // namespace
