#include <gtest/gtest.h>
#include <pcap/pcap.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "capture/packet.hpp"
#include "capture/pcapng.hpp"
#include "capture/reader.hpp"
#include "capture/recorder.hpp"

namespace palpa::capture {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Endpoint ep(const char* ip, std::uint16_t port) {
  return Endpoint{*parse_ipv4(ip), port};
}

// The cell of protocols.md: FRI on UDP 30200 both sides (§3.1), the WSG 50 on TCP 1000 (§1.1),
// fingertip 1 on a tty, fingertip 2 behind a serial-to-TCP bridge (§5).
std::vector<DeviceLink> cell_links() {
  return {
      {Device::kFri, Link::kUdp, ep("192.168.1.10", 30200), ep("192.168.1.147", 30200)},
      {Device::kWsg50, Link::kTcp, ep("192.168.1.10", 41000), ep("192.168.1.20", 1000)},
      {Device::kFinger1, Link::kSerial, {}, {}},
      {Device::kFinger2, Link::kTcp, ep("192.168.1.10", 41001), ep("192.168.1.30", 5000)},
  };
}

Timestamp at_ns(std::int64_t ns) {
  return Timestamp{std::chrono::nanoseconds(1'765'000'000'000'000'000LL + ns)};
}

Bytes pattern(std::size_t n, int seed) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = static_cast<std::uint8_t>((static_cast<std::size_t>(seed) * 31 + i * 7) & 0xFF);
  }
  return b;
}

// A 1 kHz-like exchange: FRI datagram pairs, WSG frames, fingertip requests and 50-byte answers.
std::vector<Record> exchange(int cycles) {
  std::vector<Record> r;
  std::int64_t t = 0;
  for (int i = 0; i < cycles; ++i) {
    r.push_back({Device::kFri, Direction::kFromDevice, at_ns(t += 1000),
                 pattern(380 + static_cast<std::size_t>(i % 7), i)});
    r.push_back({Device::kFri, Direction::kToDevice, at_ns(t += 150'000), pattern(120, i + 1)});
    if (i % 2 == 0) {
      r.push_back({Device::kFinger1, Direction::kToDevice, at_ns(t += 1000), Bytes{'a'}});
      r.push_back(
          {Device::kFinger1, Direction::kFromDevice, at_ns(t += 90'000), pattern(50, i + 2)});
      r.push_back({Device::kFinger2, Direction::kToDevice, at_ns(t += 1000), Bytes{'a'}});
      r.push_back(
          {Device::kFinger2, Direction::kFromDevice, at_ns(t += 90'000), pattern(50, i + 3)});
    }
    if (i % 5 == 0) {
      r.push_back({Device::kWsg50, Direction::kToDevice, at_ns(t += 1000), pattern(8, i + 4)});
      r.push_back(
          {Device::kWsg50, Direction::kFromDevice, at_ns(t += 2'000'000), pattern(17, i + 5)});
    }
    t += 500'000;
  }
  return r;
}

class CaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("palpa_capture_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = dir_ / "run.pcapng";
  }
  void TearDown() override { fs::remove_all(dir_); }

  RecorderOptions options() const {
    RecorderOptions o;
    o.path = file_;
    o.links = cell_links();
    return o;
  }

  void record_all(const std::vector<Record>& records, RecorderOptions o) {
    auto rec = Recorder::open(std::move(o));
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    for (const Record& r : records) {
      ASSERT_TRUE((*rec)->record(r.device, r.direction, r.time, r.bytes));
    }
    ASSERT_TRUE((*rec)->close().ok());
    const RecorderStats st = (*rec)->stats();
    EXPECT_EQ(st.records, records.size());
    EXPECT_EQ(st.dropped_queue_full + st.dropped_size_limit + st.dropped_write_error, 0U);
    EXPECT_EQ(st.bytes_written, fs::file_size(file_));
  }

  Bytes file_bytes() const {
    std::ifstream in(file_, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), {});
  }
  void write_file(const Bytes& b) const {
    std::ofstream out(file_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }

  // Byte offsets of the packet blocks of a palpa capture (little-endian pcapng).
  std::vector<std::size_t> packet_offsets(const Bytes& b) const {
    std::vector<std::size_t> out;
    for (std::size_t off = 0; off + 8 <= b.size();) {
      const auto le32 = [&](std::size_t i) {
        return std::uint32_t{b[i]} | (std::uint32_t{b[i + 1]} << 8) |
               (std::uint32_t{b[i + 2]} << 16) | (std::uint32_t{b[i + 3]} << 24);
      };
      const std::uint32_t type = le32(off);
      const std::uint32_t len = le32(off + 4);
      if (type == pcapng::kBlockEnhancedPacket) {
        out.push_back(off);
      }
      off += len;
    }
    return out;
  }

  fs::path dir_;
  fs::path file_;
};

TEST_F(CaptureTest, RecordedExchangesReadBackIdentical) {
  const std::vector<Record> records = exchange(200);
  record_all(records, options());
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    ASSERT_EQ((*back)[i], records[i]) << "record " << i;
  }
}

TEST_F(CaptureTest, ChunksLongerThanASlotBecomeSeveralPacketsAndStillReassemble) {
  const Bytes big = pattern(4000, 9);
  record_all({{Device::kWsg50, Direction::kFromDevice, at_ns(5), big}}, options());
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 3U);  // 1500 + 1500 + 1000
  Bytes joined;
  for (const Record& r : *back) {
    EXPECT_EQ(r.device, Device::kWsg50);
    EXPECT_EQ(r.time, at_ns(5));
    joined.insert(joined.end(), r.bytes.begin(), r.bytes.end());
  }
  EXPECT_EQ(joined, big);
}

TEST_F(CaptureTest, ReadingFiltersByEndpoint) {
  record_all(exchange(20), options());
  // Only the WSG 50 link given: FRI and fingertip-2 packets are someone else's traffic.
  auto links = cell_links();
  auto back = read_capture(file_, ReadOptions{{links[1]}});
  ASSERT_TRUE(back.ok()) << back.error().message;
  std::size_t wsg = 0, serial = 0;
  for (const Record& r : *back) {
    wsg += r.device == Device::kWsg50 ? 1U : 0U;
    serial += r.device == Device::kFinger1 ? 1U : 0U;
  }
  EXPECT_EQ(wsg, 8U);      // 4 exchanges of 2
  EXPECT_EQ(serial, 20U);  // serial records carry their device and are always read
  EXPECT_EQ(back->size(), wsg + serial);
}

TEST_F(CaptureTest, AFullQueueIsCountedAndTheRestIsWritten) {
  RecorderOptions o = options();
  o.queue_slots = 4;
  o.drain_period = std::chrono::seconds(60);  // the writer drains only at close
  auto rec = Recorder::open(o);
  ASSERT_TRUE(rec.ok());
  int accepted = 0;
  for (int i = 0; i < 100; ++i) {
    accepted +=
        (*rec)->record(Device::kFri, Direction::kFromDevice, at_ns(i), pattern(100, i)) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 4);
  ASSERT_TRUE((*rec)->close().ok());
  const RecorderStats st = (*rec)->stats();
  EXPECT_EQ(st.records, 4U);
  EXPECT_EQ(st.dropped_queue_full, 96U);
  EXPECT_EQ(st.packets_written, 4U);
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 4U);
  EXPECT_EQ((*back)[3].bytes, pattern(100, 3));
}

TEST_F(CaptureTest, TheFileStopsAtItsSizeBoundAndStaysReadable) {
  RecorderOptions o = options();
  o.max_bytes = 8192;
  auto rec = Recorder::open(o);
  ASSERT_TRUE(rec.ok());
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE((*rec)->record(Device::kFri, Direction::kFromDevice, at_ns(i), pattern(200, i)));
  }
  ASSERT_TRUE((*rec)->close().ok());
  const RecorderStats st = (*rec)->stats();
  EXPECT_TRUE(st.size_limit_reached);
  EXPECT_LE(fs::file_size(file_), 8192U);
  EXPECT_GT(fs::file_size(file_), 8192U - 300);
  EXPECT_EQ(st.packets_written + st.dropped_size_limit, 100U);
  EXPECT_GT(st.dropped_size_limit, 0U);
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), st.packets_written);
  for (std::size_t i = 0; i < back->size(); ++i) {
    EXPECT_EQ((*back)[i].bytes, pattern(200, static_cast<int>(i)));
  }
}

TEST_F(CaptureTest, AFullDiskIsReportedAndCountedNotWaitedFor) {
  if (!fs::exists("/dev/full")) {
    GTEST_SKIP() << "no /dev/full";
  }
  RecorderOptions o = options();
  o.path = "/dev/full";
  auto rec = Recorder::open(o);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  for (int i = 0; i < 10; ++i) {
    EXPECT_TRUE((*rec)->record(Device::kFri, Direction::kFromDevice, at_ns(i), pattern(200, i)));
  }
  auto closed = (*rec)->close();
  ASSERT_FALSE(closed.ok());
  EXPECT_EQ(closed.error().message, "capture /dev/full: write failed: No space left on device");
  const RecorderStats st = (*rec)->stats();
  EXPECT_EQ(st.write_errors, 1U);
  EXPECT_EQ(st.last_errno, ENOSPC);
  EXPECT_EQ(st.packets_written, 0U);
  EXPECT_EQ(st.dropped_write_error, 10U);
  EXPECT_FALSE((*rec)->close().ok());  // idempotent, same answer
}

TEST_F(CaptureTest, AClockGoingBackIsClampedSoTheFileStaysInOrder) {
  auto rec = Recorder::open(options());
  ASSERT_TRUE(rec.ok());
  EXPECT_TRUE((*rec)->record(Device::kFri, Direction::kFromDevice, at_ns(1000), pattern(10, 1)));
  EXPECT_TRUE((*rec)->record(Device::kFri, Direction::kToDevice, at_ns(400), pattern(10, 2)));
  ASSERT_TRUE((*rec)->close().ok());
  EXPECT_EQ((*rec)->stats().timestamps_clamped, 1U);
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 2U);
  EXPECT_EQ((*back)[1].time, at_ns(1000));
}

TEST_F(CaptureTest, ATruncatedFileNamesThePacketItEndsIn) {
  record_all(exchange(10), options());
  Bytes b = file_bytes();
  const auto offsets = packet_offsets(b);
  ASSERT_GT(offsets.size(), 5U);
  b.resize(offsets[5] + 20);  // inside the sixth packet block
  write_file(b);
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 6U);
  EXPECT_NE(back.error().message.find("packet 6: truncated file"), std::string::npos)
      << back.error().message;
}

TEST_F(CaptureTest, ACorruptedPacketIsAnErrorNamingIt) {
  record_all(exchange(10), options());
  const Bytes good = file_bytes();
  const auto offsets = packet_offsets(good);
  // Packet 2 is an FRI datagram: flip a bit of its IPv4 source address.
  Bytes b = good;
  b[offsets[1] + 28 + 14 + 12] ^= 0x01;
  write_file(b);
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 2U);
  EXPECT_EQ(back.error().message, "packet 2: malformed packet: IPv4 header checksum mismatch");

  // A block length that cannot be.
  b = good;
  b[offsets[4] + 4] = 0xFF;
  b[offsets[4] + 5] = 0xFF;
  b[offsets[4] + 6] = 0xFF;
  b[offsets[4] + 7] = 0x7F;
  write_file(b);
  back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 5U);
  EXPECT_NE(back.error().message.find("impossible length"), std::string::npos)
      << back.error().message;

  // A captured length beyond its block.
  b = good;
  b[offsets[1] + 20 + 2] = 0x01;
  write_file(b);
  back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().message.rfind("packet 2: corrupted packet: captured length", 0), 0U)
      << back.error().message;

  // Garbage.
  write_file(Bytes{'n', 'o', 't', ' ', 'a', ' ', 'c', 'a', 'p', 't', 'u', 'r',
                   'e', '!', '!', '!', '!', '!', '!', '!', '!', '!', '!', '!'});
  back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 0U);
}

TEST_F(CaptureTest, TimestampsGoingBackAreAnErrorNamingThePacket) {
  Bytes b;
  pcapng::append_header(b);
  const Bytes ser = {1, 2, 1, 0, 'x'};
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1000, ser);
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 2000, ser);
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1500, ser);
  write_file(b);
  auto back = read_capture(file_, ReadOptions{});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 3U);
  EXPECT_EQ(back.error().message, "packet 3: timestamp 1500 ns is earlier than packet 2's 2000 ns");
}

// Comments come from packets and from interface statistics blocks (palpad's recorded result), each
// with the packet it belongs to or follows; the block's other options are skipped.
TEST_F(CaptureTest, CommentsOfPacketsAndOfStatisticsBlocksAreRead) {
  Bytes b;
  pcapng::append_header(b);
  const Bytes ser = {1, 2, 1, 0, 'x'};
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1000, ser, "the run note");
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 2000, ser);
  pcapng::append_statistics_block(b, pcapng::kNetworkInterface, 3000, "the result");
  write_file(b);
  auto back = load_capture(file_, ReadOptions{});
  ASSERT_TRUE(back.ok()) << back.error().describe();
  EXPECT_EQ(back->records.size(), 2U);
  ASSERT_EQ(back->comments.size(), 2U);
  EXPECT_EQ(back->comments[0].packet, 1U);
  EXPECT_EQ(back->comments[0].text, "the run note");
  EXPECT_FALSE(back->comments[0].statistics);
  EXPECT_EQ(back->comments[1].packet, 2U);
  EXPECT_EQ(back->comments[1].text, "the result");
  EXPECT_TRUE(back->comments[1].statistics);
  // An option running past the statistics block is an error, not a crash.
  Bytes bad = b;
  bad[bad.size() - 18] = 0xFF;  // isb_endtime's length (its option starts 20 bytes before the end)
  write_file(bad);
  back = load_capture(file_, ReadOptions{});
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.error().message.find("corrupted statistics block: an option runs past its block"),
            std::string::npos)
      << back.error().message;
  // The largest such block is the bound the recorder leaves room for.
  Bytes largest;
  pcapng::append_statistics_block(largest, pcapng::kNetworkInterface, 3000,
                                  std::string(0xFFFF, 'r'));
  EXPECT_EQ(largest.size(), pcapng::kStatisticsBlockMaxBytes);
}

TEST_F(CaptureTest, ABadSerialHeaderIsAnError) {
  Bytes b;
  pcapng::append_header(b);
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1000, Bytes{1, 9, 0, 0, 'x'});
  write_file(b);
  auto back = read_capture(file_, ReadOptions{});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().message, "packet 1: malformed packet: serial record device 9 unknown");
}

TEST_F(CaptureTest, ASerialCloseRecordWithBytesOrAnUnknownEndIsAnError) {
  Bytes b;
  pcapng::append_header(b);
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1000,
                              Bytes{1, 2, 1, 1});  // a close: fine
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 2000,
                              Bytes{1, 2, 1, 2, 'x'});  // a close with bytes
  write_file(b);
  auto back = read_capture(file_, ReadOptions{});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().message,
            "packet 2: malformed packet: a serial close record with 1 bytes (it carries none)");
  b.clear();
  pcapng::append_header(b);
  pcapng::append_packet_block(b, pcapng::kSerialInterface, 1000, Bytes{1, 2, 1, 3});
  write_file(b);
  back = read_capture(file_, ReadOptions{});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().message,
            "packet 1: malformed packet: serial record byte 3 is 3, expected 0 (bytes), 1 or 2 "
            "(the link ended)");
}

// The end of a link (docs/capture.md): the WSG 50 closed by the device (FIN), reconnected, then
// reset (RST); fingertip 1's tty broken (a close record); fingertip 2's bridge closed (FIN).
std::vector<Record> links_ending() {
  std::vector<Record> r;
  r.push_back({Device::kWsg50, Direction::kToDevice, at_ns(1000), pattern(8, 1)});
  r.push_back({Device::kWsg50, Direction::kFromDevice, at_ns(2000), pattern(17, 2)});
  r.push_back({Device::kFinger1, Direction::kToDevice, at_ns(2500), Bytes{'a'}});
  r.push_back({Device::kFinger1, Direction::kFromDevice, at_ns(2600), pattern(50, 3)});
  r.push_back({Device::kWsg50, Direction::kFromDevice, at_ns(3000), {}, LinkEnd::kClosed});
  r.push_back({Device::kFinger2, Direction::kToDevice, at_ns(3500), Bytes{'a'}});
  r.push_back({Device::kFinger2, Direction::kFromDevice, at_ns(3600), pattern(20, 4)});
  r.push_back({Device::kFinger1, Direction::kFromDevice, at_ns(3700), {}, LinkEnd::kReset});
  r.push_back(
      {Device::kWsg50, Direction::kToDevice, at_ns(4000), pattern(8, 5)});  // a new connection
  r.push_back({Device::kWsg50, Direction::kFromDevice, at_ns(5000), pattern(17, 6)});
  r.push_back({Device::kFinger2, Direction::kFromDevice, at_ns(5500), {}, LinkEnd::kClosed});
  r.push_back({Device::kWsg50, Direction::kFromDevice, at_ns(6000), {}, LinkEnd::kReset});
  return r;
}

TEST_F(CaptureTest, TheEndOfALinkIsWrittenAsFinRstOrACloseRecordAndReadBack) {
  const std::vector<Record> records = links_ending();
  {
    auto rec = Recorder::open(options());
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    for (const Record& r : records) {
      ASSERT_TRUE(r.end == LinkEnd::kNone
                      ? (*rec)->record(r.device, r.direction, r.time, r.bytes)
                      : (*rec)->record_end(r.device, r.direction, r.time, r.end));
    }
    // FRI is UDP: no end to write.
    EXPECT_FALSE(
        (*rec)->record_end(Device::kFri, Direction::kFromDevice, at_ns(7000), LinkEnd::kClosed));
    ASSERT_TRUE((*rec)->close().ok());
    EXPECT_EQ((*rec)->stats().records, records.size());
    EXPECT_EQ((*rec)->stats().dropped_queue_full, 0U);
  }
  auto back = read_capture(file_, ReadOptions{cell_links()});
  ASSERT_TRUE(back.ok()) << back.error().message;
  // A device's FIN is followed by palpad's (its session closes at once): read as palpad's end.
  std::vector<Record> expected;
  for (const Record& r : records) {
    expected.push_back(r);
    if (r.end == LinkEnd::kClosed && r.device != Device::kFinger1) {
      expected.push_back({r.device, Direction::kToDevice, r.time, {}, LinkEnd::kClosed});
    }
  }
  ASSERT_EQ(back->size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ((*back)[i], expected[i]) << "record " << i;
  }
}

// A capture as tcpdump takes it on the cell's network: classic pcap written by libpcap, other
// traffic around palpa's, TCP segments retransmitted, overlapping and out of order.
class TcpdumpCapture {
 public:
  explicit TcpdumpCapture(const fs::path& path) {
    dead_ = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_MICRO);
    dumper_ = pcap_dump_open(dead_, path.c_str());
  }
  ~TcpdumpCapture() { close(); }
  void close() {
    if (dumper_ != nullptr) {
      pcap_dump_close(dumper_);
      dumper_ = nullptr;
    }
    if (dead_ != nullptr) {
      pcap_close(dead_);
      dead_ = nullptr;
    }
  }
  bool ok() const { return dumper_ != nullptr; }
  void frame(std::int64_t us, const Bytes& f) {
    pcap_pkthdr h{};
    h.ts.tv_sec = 1765000000 + us / 1000000;
    h.ts.tv_usec = us % 1000000;
    h.caplen = static_cast<bpf_u_int32>(f.size());
    h.len = static_cast<bpf_u_int32>(f.size());
    pcap_dump(reinterpret_cast<u_char*>(dumper_), &h, f.data());
  }
  void udp(std::int64_t us, const Endpoint& s, const Endpoint& d, const Bytes& payload) {
    Bytes f(2000);
    f.resize(build_udp_frame(f, s, d, 1, payload));
    frame(us, f);
  }
  void tcp(std::int64_t us, const Endpoint& s, const Endpoint& d, std::uint32_t seq,
           std::uint8_t flags, const Bytes& payload) {
    Bytes f(2000);
    f.resize(build_tcp_frame(f, s, d, 1, TcpFields{seq, 0, flags}, payload));
    frame(us, f);
  }

 private:
  pcap_t* dead_ = nullptr;
  pcap_dumper_t* dumper_ = nullptr;
};

Bytes slice(const Bytes& b, std::size_t from, std::size_t to) {
  return Bytes(b.begin() + static_cast<std::ptrdiff_t>(from),
               b.begin() + static_cast<std::ptrdiff_t>(to));
}

TEST_F(CaptureTest, ATcpdumpCaptureIsFilteredAndItsTcpReassembledInOrder) {
  const fs::path path = dir_ / "cell.pcap";
  const Endpoint host = ep("192.168.1.10", 45123), gripper = ep("192.168.1.20", 1000);
  const Endpoint fri_host = ep("192.168.1.10", 30200), robot = ep("192.168.1.147", 30200);
  const Bytes reply = pattern(100, 1);   // gripper → host, sent in pieces
  const std::uint32_t isn = 0xFFFFFFC0;  // wraps around 2^32 inside the stream
  {
    TcpdumpCapture cap(path);
    ASSERT_TRUE(cap.ok());
    Bytes arp(42, 0xFF);
    arp[12] = 0x08;
    arp[13] = 0x06;
    cap.frame(1, arp);                                      // 1 ARP: skipped
    cap.tcp(2, host, gripper, 5000, kTcpSyn, {});           // 2
    cap.tcp(3, gripper, host, isn, kTcpSyn | kTcpAck, {});  // 3
    cap.udp(4, fri_host, robot, pattern(30, 2));            // 4 FRI to robot
    cap.udp(5, ep("192.168.1.10", 5353), ep("224.0.0.251", 5353),
            pattern(40, 3));                                                   // 5 mDNS: skipped
    cap.tcp(6, host, gripper, 5001, kTcpAck | kTcpPsh, pattern(8, 4));         // 6 command
    cap.tcp(7, gripper, host, isn + 1 + 40, kTcpAck, slice(reply, 40, 70));    // 7 out of order
    cap.tcp(8, gripper, host, isn + 1, kTcpAck, slice(reply, 0, 40));          // 8 fills the gap
    cap.tcp(9, gripper, host, isn + 1, kTcpAck, slice(reply, 0, 40));          // 9 retransmission
    cap.tcp(10, gripper, host, isn + 1 + 60, kTcpAck, slice(reply, 60, 100));  // 10 overlaps 60..70
    cap.udp(11, robot, fri_host, pattern(300, 5));                             // 11 FRI from robot
  }
  ReadOptions o;
  o.links = {{Device::kFri, Link::kUdp, fri_host, robot},
             {Device::kWsg50, Link::kTcp, Endpoint{{}, 0}, gripper}};  // any local address and port
  auto back = read_capture(path, o);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 6U);
  const auto us = [](std::int64_t u) {
    return Timestamp{std::chrono::microseconds(1765000000LL * 1000000 + u)};
  };
  EXPECT_EQ((*back)[0], (Record{Device::kFri, Direction::kToDevice, us(4), pattern(30, 2)}));
  EXPECT_EQ((*back)[1], (Record{Device::kWsg50, Direction::kToDevice, us(6), pattern(8, 4)}));
  EXPECT_EQ((*back)[2],
            (Record{Device::kWsg50, Direction::kFromDevice, us(8), slice(reply, 0, 40)}));
  EXPECT_EQ((*back)[3],
            (Record{Device::kWsg50, Direction::kFromDevice, us(8), slice(reply, 40, 70)}));
  EXPECT_EQ((*back)[4],
            (Record{Device::kWsg50, Direction::kFromDevice, us(10), slice(reply, 70, 100)}));
  EXPECT_EQ((*back)[5], (Record{Device::kFri, Direction::kFromDevice, us(11), pattern(300, 5)}));
}

TEST_F(CaptureTest, BytesMissingFromATcpStreamAreAnErrorNamingThePacketAfterTheGap) {
  const fs::path path = dir_ / "gap.pcap";
  const Endpoint host = ep("10.0.0.1", 40000), gripper = ep("10.0.0.2", 1000);
  {
    TcpdumpCapture cap(path);
    cap.tcp(1, host, gripper, 100, kTcpAck, pattern(10, 1));
    cap.tcp(2, host, gripper, 120, kTcpAck, pattern(10, 2));  // 110..120 never captured
  }
  auto back = read_capture(path, ReadOptions{{{Device::kWsg50, Link::kTcp, host, gripper}}});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 2U);
  EXPECT_EQ(back.error().message,
            "packet 2: TCP stream of wsg50 (to device): 10 bytes before this segment were never "
            "captured");
}

TEST_F(CaptureTest, BytesAfterTheFinOfTheirConnectionAreAnError) {
  const fs::path path = dir_ / "after_fin.pcap";
  const Endpoint host = ep("10.0.0.1", 40000), gripper = ep("10.0.0.2", 1000);
  {
    TcpdumpCapture cap(path);
    cap.tcp(1, gripper, host, 100, kTcpSyn | kTcpAck, {});
    cap.tcp(2, gripper, host, 101, kTcpAck | kTcpFin, pattern(10, 1));  // the last bytes, then FIN
    cap.tcp(3, gripper, host, 101, kTcpAck, pattern(10, 1));            // a retransmission: fine
    cap.tcp(4, gripper, host, 112, kTcpAck, pattern(5, 2));             // past the FIN
  }
  auto back = read_capture(path, ReadOptions{{{Device::kWsg50, Link::kTcp, host, gripper}}});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 4U);
  EXPECT_EQ(back.error().message,
            "packet 4: TCP stream of wsg50 (from device): bytes after the end of its connection "
            "(the FIN of packet 2)");
}

TEST_F(CaptureTest, ATruncatedTcpdumpCaptureIsAnErrorNamingThePacket) {
  const fs::path path = dir_ / "cut.pcap";
  const Endpoint a = ep("10.0.0.1", 30200), b = ep("10.0.0.2", 30200);
  {
    TcpdumpCapture cap(path);
    for (int i = 0; i < 4; ++i) {
      cap.udp(i, a, b, pattern(50, i));
    }
  }
  fs::resize_file(path, fs::file_size(path) - 30);
  auto back = read_capture(path, ReadOptions{{{Device::kFri, Link::kUdp, a, b}}});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().packet, 4U);
  EXPECT_NE(back.error().message.find("packet 4: truncated or corrupted file"), std::string::npos)
      << back.error().message;
}

// Runs a shell command, returns its standard output.
std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) {
    return out;
  }
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) {
    out.append(buf, n);
  }
  ::pclose(p);
  return out;
}

std::size_t count_lines(const std::string& text, const std::string& line) {
  std::size_t n = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::size_t stop = end == std::string::npos ? text.size() : end;
    n += text.compare(pos, stop - pos, line) == 0 ? 1U : 0U;
    pos = stop + 1;
  }
  return n;
}

TEST_F(CaptureTest, TsharkDissectsFriAsUdpOnItsPortAndTheWsgStreamAsTcpOnItsPort) {
  const char* tshark = "/usr/bin/tshark";
  if (!fs::exists(tshark)) {
    GTEST_SKIP() << "tshark is not installed: skipped";
  }
  const std::vector<Record> records = exchange(50);
  record_all(records, options());
  std::size_t fri = 0, wsg = 0, finger1 = 0, finger2 = 0;
  for (const Record& r : records) {
    fri += r.device == Device::kFri ? 1U : 0U;
    wsg += r.device == Device::kWsg50 ? 1U : 0U;
    finger1 += r.device == Device::kFinger1 ? 1U : 0U;
    finger2 += r.device == Device::kFinger2 ? 1U : 0U;
  }
  const std::string base = std::string(tshark) + " -r " + file_.string();
  const std::string fields = run(base +
                                 " -T fields -e frame.interface_id -e udp.dstport -e tcp.dstport "
                                 "-e tcp.srcport -e tcp.len 2>/dev/null");
  // Both FRI ends use port 30200 (protocols.md §3.1).
  EXPECT_EQ(count_lines(fields, "0\t30200\t\t\t"), fri) << fields.substr(0, 2000);
  // WSG 50 data segments to and from its port 1000, after a handshake of 3 empty segments.
  EXPECT_EQ(count_lines(fields, "0\t\t1000\t41000\t8"), wsg / 2);
  EXPECT_EQ(count_lines(fields, "0\t\t41000\t1000\t17"), wsg / 2);
  EXPECT_EQ(count_lines(fields, "0\t\t1000\t41000\t0") + count_lines(fields, "0\t\t41000\t1000\t0"),
            3U);
  EXPECT_EQ(count_lines(fields, "0\t\t5000\t41001\t1"), finger2 / 2);
  EXPECT_EQ(count_lines(fields, "1\t\t\t\t"), finger1);
  // No TCP analysis warning (lost segment, retransmission, bad ACK...), every checksum good.
  EXPECT_EQ(run(base + " -Y tcp.analysis.flags 2>/dev/null"), "");
  const std::string good =
      run(base +
          " -o ip.check_checksum:TRUE -o udp.check_checksum:TRUE -o tcp.check_checksum:TRUE"
          " -Y 'ip.checksum.status==1 && (udp.checksum.status==1 || tcp.checksum.status==1)' -T "
          "fields -e frame.number 2>/dev/null");
  EXPECT_EQ(static_cast<std::size_t>(std::count(good.begin(), good.end(), '\n')),
            fri + wsg + finger2 + std::size_t{2} * 3);
  // The serial records, with the DLT_USER0 mapping of docs/capture.md.
  const std::string serial =
      run(base +
          " -o 'uat:user_dlts:\"User 0 (DLT=147)\",\"data\",\"4\",\"\",\"0\",\"\"'"
          " -Y frame.interface_id==1 -T fields -e data.len 2>/dev/null");
  EXPECT_EQ(count_lines(serial, "4,1") + count_lines(serial, "4,50"), finger1)
      << serial.substr(0, 500);
}

TEST_F(CaptureTest, TsharkSeesTheEndsOfTheConnectionsWithoutAnalysisFlags) {
  const char* tshark = "/usr/bin/tshark";
  if (!fs::exists(tshark)) {
    GTEST_SKIP() << "tshark is not installed: skipped";
  }
  {
    auto rec = Recorder::open(options());
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    for (const Record& r : links_ending()) {
      ASSERT_TRUE(r.end == LinkEnd::kNone
                      ? (*rec)->record(r.device, r.direction, r.time, r.bytes)
                      : (*rec)->record_end(r.device, r.direction, r.time, r.end));
    }
    ASSERT_TRUE((*rec)->close().ok());
  }
  const std::string base = std::string(tshark) + " -r " + file_.string();
  // Two WSG 50 connections and one to fingertip 2's bridge, each opened by a SYN.
  EXPECT_EQ(
      count_lines(
          run(base +
              " -Y 'tcp.flags.syn==1 && tcp.flags.ack==0' -T fields -e tcp.dstport 2>/dev/null"),
          "1000"),
      2U);
  // The WSG 50's first connection and fingertip 2's: the device's FIN, palpad's, the last ACK.
  const std::string fins =
      run(base + " -Y tcp.flags.fin==1 -T fields -e tcp.srcport -e tcp.dstport 2>/dev/null");
  EXPECT_EQ(count_lines(fins, "1000\t41000"), 1U) << fins;
  EXPECT_EQ(count_lines(fins, "41000\t1000"), 1U) << fins;
  EXPECT_EQ(count_lines(fins, "5000\t41001"), 1U) << fins;
  EXPECT_EQ(count_lines(fins, "41001\t5000"), 1U) << fins;
  const std::string resets =
      run(base + " -Y tcp.flags.reset==1 -T fields -e tcp.srcport 2>/dev/null");
  EXPECT_EQ(resets, "1000\n");
  // Sequence numbers right across the ends and the reconnection: nothing flagged but the note that
  // the second connection has the first one's ports (the configured endpoints).
  EXPECT_EQ(run(base + " -Y 'tcp.analysis.flags && !tcp.analysis.reused_ports' 2>/dev/null"), "");
  EXPECT_EQ(run(base + " -Y tcp.analysis.reused_ports -T fields -e frame.number 2>/dev/null"),
            "17\n");
  // Fingertip 1's close record: the header only, byte 3 = 2 (broken).
  const std::string serial =
      run(base +
          " -o 'uat:user_dlts:\"User 0 (DLT=147)\",\"data\",\"4\",\"\",\"0\",\"\"'"
          " -Y 'frame.interface_id==1 && frame.len==4' -T fields -e data.data 2>/dev/null");
  EXPECT_EQ(serial, "01020102\n") << serial;
}

TEST(CapturePacket, FramesCarryCorrectChecksumsAndParseBack) {
  const Endpoint s = ep("192.168.1.10", 30200), d = ep("192.168.1.147", 30200);
  const Bytes payload = pattern(33, 7);
  Bytes f(200);
  f.resize(build_udp_frame(f, s, d, 7, payload));
  ASSERT_EQ(f.size(), 14U + 20 + 8 + 33);
  EXPECT_EQ(internet_checksum({f.data() + 14, 20}), 0);
  auto p = parse_frame(kLinktypeEthernet, f);
  ASSERT_TRUE(p.ok() && p->has_value());
  EXPECT_FALSE((*p)->tcp);
  EXPECT_EQ((*p)->src, s);
  EXPECT_EQ((*p)->dst, d);
  EXPECT_EQ(Bytes((*p)->payload.begin(), (*p)->payload.end()), payload);
  Bytes small(40);
  EXPECT_EQ(build_udp_frame(small, s, d, 7, payload), 0U);
  EXPECT_FALSE(parse_frame(kLinktypeEthernet, {f.data(), 30}).ok());
  EXPECT_EQ(parse_ipv4("256.1.1.1"), std::nullopt);
  EXPECT_EQ(parse_ipv4("1.2.3"), std::nullopt);
  EXPECT_EQ(to_string(ep("10.0.0.2", 1000)), "10.0.0.2:1000");
}

}  // namespace
}  // namespace palpa::capture
