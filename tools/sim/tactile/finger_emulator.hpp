// A simulated UniCampania fingertip (protocols.md §2.3) on a pseudo-terminal and on TCP:
// 'z' → 'x', 'a' → 50 bytes of counts from the forward model, anything else ignored.
// Runs on the io_context it is given; reads the time only from its SimClock.
#pragma once

#include "drivers/tactile/types.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"
#include "tools/sim/tactile/finger_model.hpp"
#include "tools/sim/tactile/sim_clock.hpp"
#include "tools/sim/tactile/wrench_source.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace palpa::sim::tactile {

struct EmulatorOptions {
  std::string name = "finger";
  bool pty = true;
  // If set, a symbolic link to the pty's slave: a stable path across restarts, as a udev rule gives
  // a real finger. Replaced on start, removed on close.
  std::string pty_link;
  bool tcp = true;
  std::string tcp_address = "127.0.0.1";
  std::uint16_t tcp_port = 0;  // 0: chosen by the OS
};

struct EmulatorStats {
  std::uint64_t frames = 0;       // answers to 'a'
  std::uint64_t handshakes = 0;   // answers to 'z'
  std::uint64_t ignored = 0;      // other bytes
  std::uint64_t connections = 0;  // TCP clients accepted
};

class FingerEmulator : public std::enable_shared_from_this<FingerEmulator> {
 public:
  // Called for every frame served: its number (1, 2, …), the true wrench, the counts sent.
  using FrameHook = std::function<void(std::uint64_t, const Wrench&, const Counts&)>;

  static Result<std::shared_ptr<FingerEmulator>> create(asio::io_context& io, FingerModel model,
                                                        std::shared_ptr<WrenchSource> source,
                                                        std::shared_ptr<const SimClock> clock,
                                                        EmulatorOptions options);
  FingerEmulator(const FingerEmulator&) = delete;
  FingerEmulator& operator=(const FingerEmulator&) = delete;
  ~FingerEmulator();

  // "Unplugs" the finger: closes the pty (the other side sees a hang-up), the listening socket and
  // every TCP connection.
  void close();
  // Stays connected but stops answering (a hung finger).
  void set_silent(bool silent) { silent_ = silent; }

  const std::string& pty_path() const noexcept;  // the link if configured, else the slave's name
  const std::string& pty_slave() const noexcept { return slave_name_; }
  std::uint16_t tcp_port() const noexcept { return port_; }
  const EmulatorStats& stats() const noexcept { return stats_; }
  // The firmware's answer to one 'a' now (§2.3): what the pty and TCP serve, and what a WSG 50's
  // script reads from this fingertip on its finger port (§1.9). Counted in stats().frames.
  palpa::tactile::Frame frame_now();
  void on_frame(FrameHook hook) { on_frame_ = std::move(hook); }

 private:
  class Port;
  template <class Stream>
  class StreamPort;

  FingerEmulator(asio::io_context& io, FingerModel model, std::shared_ptr<WrenchSource> source,
                 std::shared_ptr<const SimClock> clock, EmulatorOptions options);
  Status open_pty();
  Status open_tcp();
  void accept();
  // The firmware's answer to the bytes received, appended to `out`.
  void answer(const std::uint8_t* bytes, std::size_t n, std::vector<std::uint8_t>& out);

  asio::io_context& io_;
  FingerModel model_;
  std::shared_ptr<WrenchSource> source_;
  std::shared_ptr<const SimClock> clock_;
  EmulatorOptions options_;
  asio::ip::tcp::acceptor acceptor_;
  std::vector<std::shared_ptr<Port>> ports_;
  int slave_fd_ = -1;  // kept open so that the master does not see a hang-up between clients
  std::string slave_name_;
  std::uint16_t port_ = 0;
  bool silent_ = false;
  bool closed_ = false;
  EmulatorStats stats_;
  FrameHook on_frame_;
};

}  // namespace palpa::sim::tactile
