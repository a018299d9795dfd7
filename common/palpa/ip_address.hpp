// What palpa takes as a device's or its own IP address: a numeric IPv4 or IPv6 address
// ("192.168.1.20", "::1"), never a host name (palpad does not wait on name resolution) and no IPv6
// scope ("fe80::1%eth0": the configuration names the interface nowhere else). The one check, used
// by the configuration (config/checks.cpp) and, through transport::parse_ip_address, by the cell
// and the transports. Header-only and without Asio so that the configuration links no driver.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>

#include <string>

namespace palpa {

inline bool is_ip_address(const std::string& text) {
  in6_addr buffer{};  // large enough for either family
  return inet_pton(AF_INET, text.c_str(), &buffer) == 1 ||
         inet_pton(AF_INET6, text.c_str(), &buffer) == 1;
}

}  // namespace palpa
