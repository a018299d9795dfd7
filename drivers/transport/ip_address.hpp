// What palpa takes as a device's or its own IP address: a numeric IPv4 or IPv6 address
// ("192.168.1.20", "::1"), never a host name (palpad does not wait on name resolution). The one
// check used by the configuration, the cell and the transports.
#pragma once

#include <optional>
#include <string>

#include "palpa/asio.hpp"

namespace palpa::transport {

// The address `text` spells; nullopt when it is not a numeric IPv4 or IPv6 address.
std::optional<asio::ip::address> parse_ip_address(const std::string& text);
inline bool is_ip_address(const std::string& text) { return parse_ip_address(text).has_value(); }

}  // namespace palpa::transport
