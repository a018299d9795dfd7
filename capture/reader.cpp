#include "capture/reader.hpp"

#include <pcap/pcap.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "capture/packet.hpp"
#include "capture/pcapng.hpp"
#include "palpa/byte_order.hpp"
#include "palpa/errno_text.hpp"

namespace palpa::capture {
namespace {

using Out = Result<void, CaptureError>;

Unexpected<CaptureError> error_at(std::size_t packet, const std::string& message) {
  if (packet == 0) {
    return fail(CaptureError{0, message, {}});
  }
  return fail(CaptureError{packet, "packet " + std::to_string(packet) + ": " + message, {}});
}

bool matches(const Endpoint& e, const Endpoint& pattern) {
  const bool any_address = pattern.address == std::array<std::uint8_t, 4>{};
  return (any_address || e.address == pattern.address) &&
         (pattern.port == 0 || e.port == pattern.port);
}
bool address_matches(const Endpoint& e, const Endpoint& pattern) {
  return pattern.address == std::array<std::uint8_t, 4>{} || e.address == pattern.address;
}

// Turns packets into records: link matching, time order, TCP reassembly.
class Assembler {
 public:
  explicit Assembler(const ReadOptions& options) : options_(options) {}

  Out packet(std::size_t number, std::uint16_t linktype, std::int64_t time_ns,
             std::span<const std::uint8_t> data, std::size_t original_length) {
    if (number > 1 && time_ns < last_time_ns_) {
      return error_at(number, "timestamp " + std::to_string(time_ns) +
                                  " ns is earlier than packet " + std::to_string(number - 1) +
                                  "'s " + std::to_string(last_time_ns_) + " ns");
    }
    last_time_ns_ = time_ns;
    const bool cut = data.size() < original_length;
    const std::string cut_message = "cut to " + std::to_string(data.size()) + " of " +
                                    std::to_string(original_length) +
                                    " bytes (snapshot length too small)";
    const Timestamp time{std::chrono::nanoseconds(time_ns)};
    if (linktype == kLinktypeUser0) {
      if (cut) {
        return error_at(number, cut_message);
      }
      auto s = parse_serial_record(data);
      if (!s) {
        return error_at(number, s.error().message);
      }
      emit(number, s->device, s->direction, time, s->payload, s->end);
      return {};
    }
    auto parsed = parse_frame(linktype, data);
    if (!parsed) {
      return error_at(number, cut ? cut_message : parsed.error().message);
    }
    if (!*parsed) {
      return {};
    }
    const TransportPacket& p = **parsed;
    for (std::size_t i = 0; i < options_.links.size(); ++i) {
      const DeviceLink& link = options_.links[i];
      if (link.link == Link::kSerial || (link.link == Link::kTcp) != p.tcp) {
        continue;
      }
      if (p.fragment) {
        if ((address_matches(p.src, link.local) && address_matches(p.dst, link.remote)) ||
            (address_matches(p.src, link.remote) && address_matches(p.dst, link.local))) {
          return error_at(number, std::string("an IPv4 fragment of ") + to_string(link.device) +
                                      " traffic (fragments are not reassembled)");
        }
        continue;
      }
      std::optional<Direction> dir;
      if (matches(p.src, link.local) && matches(p.dst, link.remote)) {
        dir = Direction::kToDevice;
      } else if (matches(p.src, link.remote) && matches(p.dst, link.local)) {
        dir = Direction::kFromDevice;
      }
      if (!dir) {
        continue;
      }
      if (cut) {
        return error_at(number, cut_message);
      }
      if (!p.tcp) {
        emit(number, link.device, *dir, time, p.payload);
        return {};
      }
      return segment(streams_[{i, *dir}], link.device, *dir, number, time, p);
    }
    return {};
  }

  void comment(std::size_t number, std::string text, bool statistics) {
    out_.comments.push_back({number, std::move(text), statistics});
  }

  Result<Capture, CaptureError> finish() {
    for (const auto& [key, s] : streams_) {
      if (!s.pending.empty()) {
        const auto& [offset, pending] = *s.pending.begin();
        const DeviceLink& link = options_.links[key.first];
        return error_at(pending.packet, std::string("TCP stream of ") + to_string(link.device) +
                                            " (" + to_string(key.second) +
                                            "): " + std::to_string(offset - s.next) +
                                            " bytes before this segment were never captured");
      }
    }
    return std::move(out_);
  }

 private:
  struct Pending {
    std::size_t packet = 0;
    std::vector<std::uint8_t> bytes;
  };
  struct Stream {
    bool started = false;
    std::uint32_t base = 0;  // sequence number of stream offset 0
    std::uint64_t next = 0;  // offset of the next byte to deliver
    std::map<std::uint64_t, Pending> pending;
    bool ended = false;                   // this connection's FIN or RST was delivered
    const char* end_what = "";            // "FIN" or "RST": the first seen of this connection
    std::size_t end_packet = 0;           // and its packet
    std::optional<std::uint64_t> fin_at;  // a FIN's offset, delivered once the bytes before it are
    std::size_t fin_packet = 0;
  };

  void emit(std::size_t number, Device device, Direction dir, Timestamp time,
            std::span<const std::uint8_t> bytes, LinkEnd end = LinkEnd::kNone) {
    out_.records.push_back(Record{device, dir, time, {bytes.begin(), bytes.end()}, end});
    out_.packets.push_back(number);
  }

  // A FIN whose bytes before it have all been delivered ends the stream there (once).
  void deliver_fin(Stream& s, Device device, Direction dir, Timestamp time) {
    if (!s.ended && s.fin_at && *s.fin_at <= s.next) {
      s.ended = true;
      emit(s.fin_packet, device, dir, time, {}, LinkEnd::kClosed);
    }
  }

  Out segment(Stream& s, Device device, Direction dir, std::size_t number, Timestamp time,
              const TransportPacket& p) {
    std::uint32_t seq = p.tcp_fields.seq;
    const std::uint8_t flags = p.tcp_fields.flags;
    if ((flags & kTcpSyn) != 0) {
      // A new connection (the first, or a reconnect): its stream starts after the SYN.
      s = Stream{};
      s.started = true;
      s.base = seq + 1;
      seq += 1;
    }
    if ((flags & kTcpRst) != 0) {
      // The connection is gone at once (bytes still missing before it are reported by finish()).
      if (!s.ended) {
        s.ended = true;
        if (s.end_packet == 0) {
          s.end_what = "RST";
          s.end_packet = number;
        }
        emit(number, device, dir, time, {}, LinkEnd::kReset);
      }
      return {};
    }
    if (!s.started && (!p.payload.empty() || (flags & kTcpFin) != 0)) {
      // The capture began mid-connection: the stream starts at the first byte seen.
      s.started = true;
      s.base = seq;
    }
    if ((flags & kTcpFin) != 0 && !s.fin_at) {
      const auto fin_delta =
          static_cast<std::int32_t>(seq + static_cast<std::uint32_t>(p.payload.size()) -
                                    (s.base + static_cast<std::uint32_t>(s.next)));
      s.fin_at = static_cast<std::uint64_t>(
          std::max<std::int64_t>(0, static_cast<std::int64_t>(s.next) + fin_delta));
      s.fin_packet = number;
      if (s.end_packet == 0) {
        s.end_what = "FIN";
        s.end_packet = number;
      }
    }
    if (p.payload.empty()) {
      deliver_fin(s, device, dir, time);
      return {};
    }
    // Offsets relative to what is expected next, within ±2 GiB as TCP's own window rules allow.
    const auto delta =
        static_cast<std::int32_t>(seq - (s.base + static_cast<std::uint32_t>(s.next)));
    const std::int64_t start = static_cast<std::int64_t>(s.next) + delta;
    const std::int64_t end = start + static_cast<std::int64_t>(p.payload.size());
    const auto next = static_cast<std::int64_t>(s.next);
    if (end <= next) {
      deliver_fin(s, device, dir, time);
      return {};  // a retransmission of bytes already delivered
    }
    if (s.ended || (s.fin_at && end > static_cast<std::int64_t>(*s.fin_at))) {
      // A connection carries nothing after its end; a new one starts with a SYN.
      return error_at(number, std::string("TCP stream of ") + to_string(device) + " (" +
                                  to_string(dir) +
                                  "): bytes after the end of its connection (the " + s.end_what +
                                  " of packet " + std::to_string(s.end_packet) + ")");
    }
    if (start > next) {
      auto& slot = s.pending[static_cast<std::uint64_t>(start)];
      if (slot.bytes.size() < p.payload.size()) {
        slot = Pending{number, {p.payload.begin(), p.payload.end()}};
      }
      return {};
    }
    emit(number, device, dir, time, p.payload.subspan(static_cast<std::size_t>(next - start)));
    s.next = static_cast<std::uint64_t>(end);
    while (!s.pending.empty() && s.pending.begin()->first <= s.next) {
      const auto node = s.pending.extract(s.pending.begin());
      const std::uint64_t pend = node.key() + node.mapped().bytes.size();
      if (pend > s.next) {
        emit(node.mapped().packet, device, dir, time,
             std::span<const std::uint8_t>(node.mapped().bytes).subspan(s.next - node.key()));
        s.next = pend;
      }
    }
    deliver_fin(s, device, dir, time);
    return {};
  }

  const ReadOptions& options_;
  Capture out_;
  std::int64_t last_time_ns_ = std::numeric_limits<std::int64_t>::min();
  std::map<std::pair<std::size_t, Direction>, Stream> streams_;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// A pcapng reader of its own: libpcap 1.10 refuses a section whose interfaces have different link
// types, which palpa's captures have.
class PcapngReader {
 public:
  PcapngReader(std::FILE* f, Assembler& out) : f_(f), out_(out) {}

  Out run() {
    for (;;) {
      const long offset = std::ftell(f_);
      std::uint8_t head[8];
      const std::size_t n = std::fread(head, 1, sizeof head, f_);
      if (n == 0 && std::feof(f_)) {
        return {};
      }
      const std::string where = "block at byte " + std::to_string(offset);
      if (n < sizeof head) {
        return error_at(packets_ + 1, "truncated file: " + where + " cut short in its header");
      }
      std::uint32_t type = get32(head);
      if (!have_section_ && type != pcapng::kBlockSectionHeader) {
        return error_at(0, "not a pcapng file: it does not start with a section header block");
      }
      std::vector<std::uint8_t>& body = body_;
      if (type == pcapng::kBlockSectionHeader) {
        std::uint8_t magic[4];
        if (std::fread(magic, 1, 4, f_) != 4) {
          return error_at(packets_ + 1, "truncated file: " + where + " cut short in its header");
        }
        const std::uint32_t m = load_le32(magic);
        if (m == pcapng::kByteOrderMagic) {
          swap_ = false;
        } else if (m == 0x4D3C2B1A) {
          swap_ = true;
        } else {
          return error_at(packets_ + 1, "corrupted file: " + where +
                                            ": section header byte-order magic is wrong");
        }
        have_section_ = true;
        interfaces_.clear();
      }
      const std::uint32_t length = get32(head + 4);
      if (length < 12 || length % 4 != 0 || length > kMaxBlockBytes ||
          (type == pcapng::kBlockSectionHeader && length < 28)) {
        return error_at(packets_ + 1, "corrupted file: " + where + " has an impossible length " +
                                          std::to_string(length));
      }
      const std::size_t already = type == pcapng::kBlockSectionHeader ? 4 : 0;
      body.assign(length - 8 - already, 0);
      const std::size_t got = std::fread(body.data(), 1, body.size(), f_);
      if (got < body.size()) {
        return error_at(packets_ + 1, "truncated file: " + where + " needs " +
                                          std::to_string(length) + " bytes, the file ends after " +
                                          std::to_string(got + 8 + already));
      }
      if (get32(body.data() + body.size() - 4) != length) {
        return error_at(packets_ + 1,
                        "corrupted file: " + where + ": its trailing length does not match");
      }
      const std::span<const std::uint8_t> b(body.data(), body.size() - 4);
      switch (type) {
        case pcapng::kBlockSectionHeader:
          if (get16(b.data()) != 1) {
            return error_at(
                0, "pcapng major version " + std::to_string(get16(b.data())) + " is not 1");
          }
          break;
        case pcapng::kBlockInterface:
          if (auto st = interface(b, where); !st) {
            return st;
          }
          break;
        case pcapng::kBlockEnhancedPacket:
        case pcapng::kBlockObsoletePacket:
          if (auto st = packet(type, b, where); !st) {
            return st;
          }
          break;
        case pcapng::kBlockSimplePacket:
          return error_at(packets_ + 1, "a simple packet block has no timestamp");
        case pcapng::kBlockInterfaceStatistics:
          // Only its comment (palpad's recorded result): interface id, timestamp, then options.
          if (b.size() >= 12) {
            if (auto st = comments(b, 12, packets_, true); !st) {
              return st;
            }
          }
          break;
        default:
          break;  // name resolution, custom blocks: not needed
      }
    }
  }

 private:
  static constexpr std::uint32_t kMaxBlockBytes = 16u << 20;

  struct Interface {
    std::uint16_t linktype = 0;
    std::uint8_t tsresol = 6;  // microseconds unless said otherwise
    std::int64_t offset_s = 0;
  };

  // In the section's byte order: a big-endian writer's section (swap_) reads big-endian.
  std::uint16_t get16(const std::uint8_t* p) const { return swap_ ? load_be16(p) : load_le16(p); }
  std::uint32_t get32(const std::uint8_t* p) const { return swap_ ? load_be32(p) : load_le32(p); }

  Out interface(std::span<const std::uint8_t> b, const std::string& where) {
    if (b.size() < 8) {
      return error_at(packets_ + 1, "corrupted file: " + where + ": interface block too short");
    }
    Interface i;
    i.linktype = get16(b.data());
    std::string unsupported;
    const Options o =
        for_each_option(b, 8, [&](std::uint16_t code, std::span<const std::uint8_t> v) {
          if (code == 9 && v.size() == 1) {
            i.tsresol = v[0];
            const unsigned r = i.tsresol & 0x7Fu;
            if ((i.tsresol & 0x80u) != 0 ? r > 63 : r > 18) {
              unsupported =
                  "interface timestamp resolution " + std::to_string(i.tsresol) + " not supported";
              return false;
            }
          } else if (code == 14 && v.size() == 8) {
            i.offset_s =
                static_cast<std::int64_t>((std::uint64_t{get32(v.data() + (swap_ ? 0 : 4))} << 32) |
                                          get32(v.data() + (swap_ ? 4 : 0)));
          }
          return true;
        });
    if (o == Options::kRunsPast) {
      return error_at(packets_ + 1,
                      "corrupted file: " + where + ": an interface option runs past its block");
    }
    if (!unsupported.empty()) {
      return error_at(packets_ + 1, unsupported);
    }
    interfaces_.push_back(i);
    return {};
  }

  Out packet(std::uint32_t type, std::span<const std::uint8_t> b, const std::string& where) {
    const std::size_t number = ++packets_;
    if (b.size() < 20) {
      return error_at(number, "corrupted file: " + where + ": packet block too short");
    }
    const std::uint32_t iface =
        type == pcapng::kBlockEnhancedPacket ? get32(b.data()) : get16(b.data());
    const std::uint64_t ts = (std::uint64_t{get32(b.data() + 4)} << 32) | get32(b.data() + 8);
    const std::uint32_t captured = get32(b.data() + 12);
    const std::uint32_t original = get32(b.data() + 16);
    if (iface >= interfaces_.size()) {
      return error_at(
          number, "corrupted packet: interface " + std::to_string(iface) + " was never described");
    }
    if (captured > b.size() - 20) {
      return error_at(number, "corrupted packet: captured length " + std::to_string(captured) +
                                  " runs past its block");
    }
    const Interface& i = interfaces_[iface];
    const unsigned v = i.tsresol & 0x7Fu;
    std::int64_t ns = 0;
    if ((i.tsresol & 0x80u) != 0) {
      ns = static_cast<std::int64_t>(
          std::ldexp(static_cast<long double>(ts), -static_cast<int>(v)) * 1e9L);
    } else if (v <= 9) {
      std::uint64_t scale = 1;
      for (unsigned k = v; k < 9; ++k) {
        scale *= 10;
      }
      if (ts > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) / scale) {
        return error_at(number, "timestamp out of range");
      }
      ns = static_cast<std::int64_t>(ts * scale);
    } else {
      std::uint64_t scale = 1;
      for (unsigned k = 9; k < v; ++k) {
        scale *= 10;
      }
      ns = static_cast<std::int64_t>(ts / scale);
    }
    ns += i.offset_s * 1000000000LL;
    // Options after the padded data.
    if (type == pcapng::kBlockEnhancedPacket) {
      if (auto st =
              comments(b, 20 + ((std::size_t{captured} + 3u) & ~std::size_t{3}), number, false);
          !st) {
        return st;
      }
    }
    return out_.packet(number, i.linktype, ns, b.subspan(20, captured), original);
  }

  // A block's options from `off` on: opt_comment (1) is kept, the rest skipped. `number`: the
  // packet the block is (or, for statistics, the last one before it).
  Result<void, CaptureError> comments(std::span<const std::uint8_t> b, std::size_t off,
                                      std::size_t number, bool statistics) {
    const Options o =
        for_each_option(b, off, [&](std::uint16_t code, std::span<const std::uint8_t> v) {
          if (code == 1) {
            out_.comment(number, std::string(reinterpret_cast<const char*>(v.data()), v.size()),
                         statistics);
          }
          return true;
        });
    if (o == Options::kRunsPast) {
      return error_at(number,
                      std::string(statistics ? "corrupted statistics block" : "corrupted packet") +
                          ": an option runs past its block");
    }
    return {};
  }

  enum class Options { kAll, kRunsPast, kStopped };
  // Calls f(code, value) for each option of a block from `off` on, up to opt_endofopt; f returns
  // false to stop. kRunsPast: an option's length goes past the block.
  template <class F>
  Options for_each_option(std::span<const std::uint8_t> b, std::size_t off, F&& f) const {
    while (off + 4 <= b.size()) {
      const std::uint16_t code = get16(b.data() + off);
      const std::uint16_t len = get16(b.data() + off + 2);
      off += 4;
      if (code == 0) {
        break;
      }
      if (off + len > b.size()) {
        return Options::kRunsPast;
      }
      if (!f(code, b.subspan(off, len))) {
        return Options::kStopped;
      }
      off += (len + 3u) & ~3u;
    }
    return Options::kAll;
  }

  std::FILE* f_;
  Assembler& out_;
  std::vector<std::uint8_t> body_;
  std::vector<Interface> interfaces_;
  bool have_section_ = false;
  bool swap_ = false;
  std::size_t packets_ = 0;
};

// Classic pcap (tcpdump's format): libpcap reads it, nanosecond or microsecond, either byte order.
// libpcap takes the FILE over and closes it.
Out read_pcap(std::FILE* file, Assembler& out) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* p = pcap_fopen_offline_with_tstamp_precision(file, PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (p == nullptr) {
    std::fclose(file);
    return error_at(0, errbuf);
  }
  std::unique_ptr<pcap_t, void (*)(pcap_t*)> guard(p, pcap_close);
  const int dlt = pcap_datalink(p);
  const auto linktype = static_cast<std::uint16_t>(dlt);
  std::size_t number = 0;
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(p, &header, &data);
    if (rc == PCAP_ERROR_BREAK) {
      return {};
    }
    ++number;
    if (rc != 1) {
      return error_at(number, std::string("truncated or corrupted file: ") + pcap_geterr(p));
    }
    const std::int64_t ns =
        static_cast<std::int64_t>(header->ts.tv_sec) * 1000000000LL + header->ts.tv_usec;
    if (auto st = out.packet(number, linktype, ns, {data, header->caplen}, header->len); !st) {
      return st;
    }
  }
}

Result<Capture, CaptureError> load(std::unique_ptr<std::FILE, FileCloser> f,
                                   const std::string& name, const ReadOptions& options) {
  auto named = [&](CaptureError e) {
    e.file = name;
    return fail(std::move(e));
  };
  std::uint8_t magic[4] = {};
  const std::size_t n = std::fread(magic, 1, 4, f.get());
  if (n < 4) {
    return named({0, "too short to be a capture file", {}});
  }
  std::rewind(f.get());
  Assembler assembler(options);
  if (magic[0] == 0x0A && magic[1] == 0x0D && magic[2] == 0x0D && magic[3] == 0x0A) {
    PcapngReader reader(f.get(), assembler);
    if (auto st = reader.run(); !st) {
      return named(st.error());
    }
  } else if (auto st = read_pcap(f.release(), assembler); !st) {
    return named(st.error());
  }
  auto done = assembler.finish();
  if (!done) {
    return named(done.error());
  }
  return std::move(done).value();
}

}  // namespace

std::string CaptureError::describe() const {
  return file.empty() ? message : "capture " + file + ": " + message;
}

Result<Capture, CaptureError> load_capture(const std::filesystem::path& path,
                                           const ReadOptions& options) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) {
    return fail(CaptureError{0, palpa::errno_text(errno), path.string()});
  }
  return load(std::move(f), path.string(), options);
}

Result<Capture, CaptureError> load_capture(std::span<const std::uint8_t> bytes,
                                           const std::string& name, const ReadOptions& options) {
  if (bytes.size() < 4) {
    return fail(CaptureError{0, "too short to be a capture file", name});
  }
  // fmemopen only reads the buffer; the const_cast does not lead to a write ("rb").
  std::unique_ptr<std::FILE, FileCloser> f(
      fmemopen(const_cast<std::uint8_t*>(bytes.data()), bytes.size(), "rb"));
  if (!f) {
    return fail(CaptureError{0, palpa::errno_text(errno), name});
  }
  return load(std::move(f), name, options);
}

Result<std::vector<Record>, CaptureError> read_capture(const std::filesystem::path& path,
                                                       const ReadOptions& options) {
  auto c = load_capture(path, options);
  if (!c) {
    return fail(std::move(c).error());
  }
  return std::move(c->records);
}

}  // namespace palpa::capture
