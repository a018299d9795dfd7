#include "daemon/capture/link_end.hpp"

#include <utility>

namespace palpa::capture {

LinkEnd link_end_of(const error_code& ec) {
  if (!ec || ec == asio::error::operation_aborted) {
    return LinkEnd::kNone;
  }
  return ec == asio::error::eof ? LinkEnd::kClosed : LinkEnd::kReset;
}

EndWatchFingerLink::EndWatchFingerLink(std::unique_ptr<tactile::FingerLink> inner, EndHook hook)
    : inner_(std::move(inner)), hook_(std::move(hook)) {}

// The handlers capture `this`: the link lives in its session, which the session's own handlers
// (passed in here) keep alive until they ran.
void EndWatchFingerLink::async_open(std::function<void(Status)> handler) {
  open_ = false;
  inner_->async_open([this, h = std::move(handler)](Status status) {
    open_ = static_cast<bool>(status);
    h(std::move(status));
  });
}

void EndWatchFingerLink::async_write(std::span<const std::uint8_t> bytes, tactile::IoHandler handler) {
  inner_->async_write(bytes, [this, h = std::move(handler)](error_code ec, std::size_t n) {
    observe(ec);
    h(ec, n);
  });
}

void EndWatchFingerLink::async_read_some(std::span<std::uint8_t> bytes, tactile::IoHandler handler) {
  inner_->async_read_some(bytes, [this, h = std::move(handler)](error_code ec, std::size_t n) {
    observe(ec);
    h(ec, n);
  });
}

std::size_t EndWatchFingerLink::try_write(std::span<const std::uint8_t> bytes, error_code& ec) {
  const std::size_t n = inner_->try_write(bytes, ec);
  observe(ec);
  return n;
}

std::size_t EndWatchFingerLink::try_read(std::span<std::uint8_t> bytes, error_code& ec) {
  const std::size_t n = inner_->try_read(bytes, ec);
  observe(ec);
  return n;
}

void EndWatchFingerLink::close() {
  open_ = false;
  inner_->close();
}

void EndWatchFingerLink::observe(const error_code& ec) {
  const LinkEnd end = link_end_of(ec);
  if (end == LinkEnd::kNone || !open_ || !inner_->is_open()) {
    return;
  }
  open_ = false;
  if (hook_) {
    hook_(end, std::chrono::steady_clock::now());
  }
}

}  // namespace palpa::capture
