// A configured IP address as Asio's address type, for the cell and the transports. Which texts are
// addresses is palpa::is_ip_address (common/palpa/ip_address.hpp), the configuration's check too.
#pragma once

#include <optional>
#include <string>

#include "palpa/asio.hpp"

namespace palpa::transport {

// The address `text` spells; nullopt when palpa::is_ip_address refuses it.
std::optional<asio::ip::address> parse_ip_address(const std::string& text);

}  // namespace palpa::transport
