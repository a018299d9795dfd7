#include "capture/link_end.hpp"

namespace palpa::capture {

LinkEnd link_end_of(const error_code& ec) {
  if (!ec || ec == asio::error::operation_aborted) {
    return LinkEnd::kNone;
  }
  return ec == asio::error::eof ? LinkEnd::kClosed : LinkEnd::kReset;
}

}  // namespace palpa::capture
