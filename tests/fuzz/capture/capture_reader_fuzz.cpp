// libFuzzer target: the capture reader (capture/reader.cpp) on arbitrary files —
// pcapng parsed by palpa, classic pcap through libpcap, then frame parsing and TCP reassembly for a
// cell's links. A bad file must give an error value that names a packet, never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "capture/reader.hpp"

using namespace palpa::capture;

namespace {

Endpoint ep(std::uint8_t last, std::uint16_t port) {
  return Endpoint{{192, 168, 1, last}, port};
}

// The corpus's addresses (corpus/*: 192.168.1.10 palpad, .20 the WSG 50, .147 the controller), and
// a wildcard link so that any TCP traffic goes through reassembly.
const ReadOptions kOptions{{
    {Device::kFri, Link::kUdp, ep(10, 30200), ep(147, 30200)},
    {Device::kWsg50, Link::kTcp, ep(10, 0), ep(20, 1000)},
    {Device::kFinger1, Link::kSerial, {}, {}},
    {Device::kFinger2, Link::kTcp, Endpoint{}, Endpoint{}},
}};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto c = load_capture(std::span<const std::uint8_t>(data, size), "fuzz", kOptions);
  if (c.ok()) {
    if (c->packets.size() != c->records.size()) {
      std::abort();
    }
    for (std::size_t i = 1; i < c->records.size(); ++i) {
      // Each record is timed by the packet that delivered it, and packet times never go back.
      if (c->records[i].time < c->records[i - 1].time) {
        std::abort();
      }
    }
  } else if (c.error().message.empty() || c.error().file != "fuzz") {
    std::abort();
  }
  return 0;
}
