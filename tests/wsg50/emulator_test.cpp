// The emulator's answers to raw bytes: exact frames for bad CRC, unknown id and format errors.
#include <gtest/gtest.h>

#include <optional>
#include <thread>

#include "drivers/wsg50/messages.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace palpa::sim {
namespace {

using namespace std::chrono_literals;
using ByteVec = std::vector<std::uint8_t>;

class Wsg50EmulatorRaw : public ::testing::Test {
 protected:
  void SetUp() override {
    Wsg50EmulatorConfig cfg;
    cfg.start_referenced = true;
    emulator_ = std::make_unique<Wsg50Emulator>(io_, cfg);
    ASSERT_TRUE(emulator_->start().ok());
    socket_.connect({asio::ip::make_address("127.0.0.1"), emulator_->tcp_port()});
    thread_ = std::thread([this] { io_.run(); });
  }
  void TearDown() override {
    asio::post(io_, [this] { emulator_->stop(); });
    io_.stop();
    thread_.join();
  }
  // Sends bytes and reads one whole frame back (blocking on this thread; the emulator runs on
  // thread_).
  wsg50::Frame exchange(const ByteVec& bytes) {
    asio::write(socket_, asio::buffer(bytes));
    return read_frame();
  }
  wsg50::Frame read_frame() {
    while (true) {
      if (auto r = parser_.next()) {
        EXPECT_TRUE(r->ok());
        return r->ok() ? r->value() : wsg50::Frame{};
      }
      std::array<std::uint8_t, 256> buf{};
      const std::size_t n = socket_.read_some(asio::buffer(buf));
      parser_.feed(std::span(buf).first(n));
    }
  }

  asio::io_context io_;
  std::unique_ptr<Wsg50Emulator> emulator_;
  asio::io_context client_io_;
  asio::ip::tcp::socket socket_{client_io_};
  wsg50::StreamParser parser_;
  std::thread thread_;
};

TEST_F(Wsg50EmulatorRaw, AnswersABadCrcWithChecksumErrorUnderTheReceivedId) {
  ByteVec homing = {0xAA, 0xAA, 0xAA, 0x20, 0x01,
                    0x00, 0x00, 0x8F, 0x84};  // CRC high byte off by one
  const auto reply = exchange(homing);
  EXPECT_EQ(wsg50::encode_frame(reply), wsg50::encode_frame(0x20, ByteVec{0x0B, 0x00}));
}

TEST_F(Wsg50EmulatorRaw, AnswersAnUnknownIdWithCmdUnknown) {
  const auto reply = exchange(wsg50::encode_frame(0x99, ByteVec{}));
  EXPECT_EQ(reply, (wsg50::Frame{0x99, {0x0E, 0x00}}));
  // §1.2.2's literal for 0xB0 without a script.
  const auto script = exchange(wsg50::encode_request(wsg50::req::ScriptRead{}));
  EXPECT_EQ(wsg50::encode_frame(script),
            (ByteVec{0xAA, 0xAA, 0xAA, 0xB0, 0x02, 0x00, 0x0E, 0x00, 0xA9, 0x58}));
}

TEST_F(Wsg50EmulatorRaw, AnswersAWrongLengthWithFormatError) {
  const auto reply = exchange(wsg50::encode_frame(0x21, ByteVec{0x00, 0x01}));
  EXPECT_EQ(reply, (wsg50::Frame{0x21, {0x0F, 0x00}}));
}

TEST_F(Wsg50EmulatorRaw, MotionAnswersPendingThenFinal) {
  const auto pending =
      exchange(wsg50::encode_request(wsg50::req::Move{false, false, 54.0F, 400.0F}));
  EXPECT_EQ(wsg50::encode_frame(pending), wsg50::encode_frame(0x21, ByteVec{0x1A, 0x00}));
  const auto final_answer = read_frame();
  EXPECT_EQ(final_answer, (wsg50::Frame{0x21, {0x00, 0x00}}));
}

TEST_F(Wsg50EmulatorRaw, HandlesGarbageAndTwoRequestsInOneWrite) {
  // Two requests in one write, the second one split from a garbage prefix.
  ByteVec both = wsg50::encode_request(wsg50::req::Loop{{1, 2, 3, 4}});
  both.insert(both.begin(), {0x13, 0x37});
  const auto temp = wsg50::encode_request(wsg50::req::GetTemperature{});
  both.insert(both.end(), temp.begin(), temp.end());
  asio::write(socket_, asio::buffer(both));
  using wsg50::CommandId;
  using wsg50::StatusCode;
  EXPECT_EQ(
      wsg50::encode_frame(read_frame()),
      wsg50::encode_response({CommandId::kLoop, StatusCode::kSuccess, wsg50::Bytes{{1, 2, 3, 4}}}));
  EXPECT_EQ(read_frame(),
            (wsg50::Frame{0x46, {0x00, 0x00, 0x38, 0x01}}));  // 31.2 °C as int16 tenths
}

}  // namespace
}  // namespace palpa::sim
