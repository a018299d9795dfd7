#include "drivers/transport/can_transport.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "palpa/errno_text.hpp"

namespace palpa::transport {

std::shared_ptr<CanTransport> CanTransport::create(asio::io_context& io, CanOptions options) {
  return std::make_shared<CanTransport>(io, std::move(options));
}

CanTransport::CanTransport(asio::io_context& io, CanOptions options)
    : io_(io), options_(std::move(options)) {}

std::string CanTransport::describe() const {
  char id[16];
  std::snprintf(id, sizeof id, "0x%03X", options_.ids.tx);
  return "can " + options_.interface + " tx " + id;
}

void CanTransport::close() {
  if (stream_) {
    error_code ignored;
    stream_->close(ignored);
  }
  rx_bytes_.clear();
}

void CanTransport::do_connect(ConnectHandler handler) {
  close();
  stream_.reset();
  error_code ec;
  const auto failed = [&](const char* step, int err) {
    last_error_ = std::string(step) + ": " + palpa::errno_text(err);
    ec = error_code(err, boost::system::system_category());
  };
  if (auto valid = validate(options_.ids); !valid) {
    last_error_ = valid.error().message;
    ec = asio::error::invalid_argument;
  } else {
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
      failed("socket(PF_CAN)", errno);
    } else {
      const unsigned index = ::if_nametoindex(options_.interface.c_str());
      sockaddr_can addr{};
      addr.can_family = AF_CAN;
      addr.can_ifindex = static_cast<int>(index);
      if (index == 0) {
        failed(("interface " + options_.interface).c_str(), errno);
      } else if (options_.ids.rx) {
        can_filter filter{};
        filter.can_id = *options_.ids.rx | (options_.ids.extended ? CAN_EFF_FLAG : 0U);
        filter.can_mask =
            (options_.ids.extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
        if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0) {
          failed("setsockopt(CAN_RAW_FILTER)", errno);
        }
      }
      if (!ec && ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        failed("bind", errno);
      }
      if (ec) {
        ::close(fd);
      } else {
        stream_.emplace(io_, fd);
        last_error_.clear();
      }
    }
  }
  asio::post(io_, [h = std::move(handler), ec] { h(ec); });
}

void CanTransport::do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  if (!rx_bytes_.empty()) {
    const std::size_t n = std::min(buffer.size(), rx_bytes_.size());
    std::memcpy(buffer.data(), rx_bytes_.data(), n);
    rx_bytes_.erase(rx_bytes_.begin(), rx_bytes_.begin() + static_cast<std::ptrdiff_t>(n));
    asio::post(io_, [h = std::move(handler), n] { h(error_code{}, n); });
    return;
  }
  if (!stream_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::bad_descriptor, 0); });
    return;
  }
  auto self = std::static_pointer_cast<CanTransport>(shared_from_this());
  // A raw CAN socket delivers one whole struct can_frame per read.
  stream_->async_read_some(asio::buffer(rx_raw_), [self, buffer, h = std::move(handler)](
                                                      error_code ec, std::size_t n) mutable {
    if (ec) {
      h(ec, 0);
      return;
    }
    if (n == kLinuxCanFrameSize) {
      if (auto frame = from_linux_frame(self->rx_raw_)) {
        const auto bytes = stream_bytes(*frame, self->options_.ids);
        self->rx_bytes_.insert(self->rx_bytes_.end(), bytes.begin(), bytes.end());
      }
    }
    self->do_read_some(buffer, std::move(h));
  });
}

void CanTransport::write_next(const std::shared_ptr<std::vector<CanFrame>>& frames,
                              std::size_t index, std::size_t total, IoHandler handler) {
  if (index == frames->size()) {
    asio::post(io_, [h = std::move(handler), total] { h(error_code{}, total); });
    return;
  }
  tx_raw_ = to_linux_frame((*frames)[index]);
  auto self = std::static_pointer_cast<CanTransport>(shared_from_this());
  asio::async_write(
      *stream_, asio::buffer(tx_raw_),
      [self, frames, index, total, h = std::move(handler)](error_code ec, std::size_t) mutable {
        if (ec) {
          h(ec, 0);
          return;
        }
        self->write_next(frames, index + 1, total + (*frames)[index].dlc, std::move(h));
      });
}

void CanTransport::do_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  if (!stream_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::bad_descriptor, 0); });
    return;
  }
  write_next(std::make_shared<std::vector<CanFrame>>(split_into_can_frames(bytes, options_.ids)), 0,
             0, std::move(handler));
}

}  // namespace palpa::transport
