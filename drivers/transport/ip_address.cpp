#include "drivers/transport/ip_address.hpp"

#include "palpa/ip_address.hpp"

namespace palpa::transport {

std::optional<asio::ip::address> parse_ip_address(const std::string& text) {
  if (!is_ip_address(text)) {
    return std::nullopt;
  }
  error_code ec;
  const asio::ip::address address = asio::ip::make_address(text, ec);
  if (ec) {
    return std::nullopt;
  }
  return address;
}

}  // namespace palpa::transport
