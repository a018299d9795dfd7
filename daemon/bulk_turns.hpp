// The socket's bulk turns (ApiServer): one client at a time writes an answer of more than
// kBulkBytes (an export: megabytes); the others wait in order. Every event-loop turn that finds a
// bulk client's socket writable copies up to a socket buffer into it, on the thread that answers
// FRI: fifty such clients made one turn milliseconds long and the FRI datagram waited behind it
// (tools/bench/socket_load). Smaller answers never take a turn. What a turn copies is bounded by
// the connection's send buffer (kBulkSendBuffer).
//
// A template over the connection (connected(), start_write()) so that it needs nothing of the
// server. io_context thread only.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>

namespace palpa::daemon {

// Queued output above this is a bulk answer.
inline constexpr std::size_t kBulkBytes = std::size_t{64} * 1024;

// SO_SNDBUF of every client connection (the kernel doubles it for its bookkeeping): what one turn
// can copy. With the default 208 KiB, copying a turn's share of an export took the io thread
// 0.2-0.4 ms (perf: unix_stream_sendmsg), enough, beside the other handlers, for the FRI datagram
// to wait past half a 1 ms period (tools/bench/socket_load).
inline constexpr int kBulkSendBuffer = 32 * 1024;

template <class Connection>
class BulkTurns {
 public:
  // True: the connection's turn is now. Otherwise it waits; end() calls its start_write() when
  // the turn comes.
  bool take(const std::shared_ptr<Connection>& connection) {
    if (writer_ == nullptr) {
      writer_ = connection.get();
      return true;
    }
    waiting_.push_back(connection);
    return false;
  }
  // The connection's bulk write ended, or it closed: the turn goes to the next one waiting that
  // is still connected. Nothing when it is not the connection's turn.
  void end(const Connection* connection) {
    if (writer_ != connection) {
      return;
    }
    writer_ = nullptr;
    while (!waiting_.empty()) {
      const std::shared_ptr<Connection> next = waiting_.front().lock();
      waiting_.pop_front();
      if (next && next->connected()) {  // a client that went while it waited is skipped
        writer_ = next.get();
        next->start_write();
        return;
      }
    }
  }
  // Nothing more is written (the server stops): no turn is handed on while the clients close.
  void clear() {
    waiting_.clear();
    writer_ = nullptr;
  }

 private:
  const Connection* writer_ = nullptr;             // whose turn it is
  std::deque<std::weak_ptr<Connection>> waiting_;  // waiting for a turn, in order
};

}  // namespace palpa::daemon
