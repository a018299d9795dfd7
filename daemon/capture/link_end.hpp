// Where a device's link ended, for the capture (docs/capture.md, "The end of a link"): the WSG 50's
// transport tells it through ByteTransport::set_end_tap; a fingertip's link goes through
// EndWatchFingerLink, which watches the link's reads and writes for the same. The cell hands the
// end to the recorder (Recorder::record_end), and a replay ends the stream at that point.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "drivers/tactile/link.hpp"
#include "drivers/transport/capture_format.hpp"
#include "palpa/asio.hpp"

namespace palpa::capture {

// End of file: kClosed (the device closed its end, a tty hang-up); any other failure: kReset;
// operation_aborted (palpad's own cancel or close) and success: kNone.
LinkEnd link_end_of(const error_code& ec);

using EndHook = std::function<void(LinkEnd, std::chrono::steady_clock::time_point)>;

// A fingertip link that reports, once per opening, the first read or write (asynchronous or tried)
// that ends with EOF or fails while the link is open (not after the session's own close()).
// Everything else is passed on.
class EndWatchFingerLink final : public tactile::FingerLink {
 public:
  EndWatchFingerLink(std::unique_ptr<tactile::FingerLink> inner, EndHook hook);

  void async_open(std::function<void(Status)> handler) override;
  void async_write(std::span<const std::uint8_t> bytes, tactile::IoHandler handler) override;
  std::size_t try_write(std::span<const std::uint8_t> bytes, error_code& ec) override;
  void async_read_some(std::span<std::uint8_t> bytes, tactile::IoHandler handler) override;
  std::size_t try_read(std::span<std::uint8_t> bytes, error_code& ec) override;
  void idle() override { inner_->idle(); }
  void cancel() override { inner_->cancel(); }
  void flush() override { inner_->flush(); }
  void close() override;
  bool is_open() const override { return inner_->is_open(); }
  std::string describe() const override { return inner_->describe(); }
  std::string open_note() const override { return inner_->open_note(); }

 private:
  void observe(const error_code& ec);

  std::unique_ptr<tactile::FingerLink> inner_;
  EndHook hook_;
  bool open_ = false;  // opened and neither closed by the session nor ended
};

}  // namespace palpa::capture
