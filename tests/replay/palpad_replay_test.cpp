// `palpad --config FILE --replay CAPTURE` end to end (issue 10): the captures
// tools/make_test_captures recorded with palpa-sim (tests/data/captures/), replayed by the palpad
// binary, reproduce the stored outcome; edited captures give a clear error; tshark dissects a
// recording.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kCaptures = fs::path(PALPA_SOURCE_DIR) / "tests/data/captures";
const fs::path kPalpad = fs::path(PALPA_BINARY_DIR) / "daemon/palpad";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  const std::string s = slurp(p);
  return {s.begin(), s.end()};
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

struct Outcome {
  int exit_code = -1;  // -1: killed by a signal
  std::string out;
  std::string err;
};

class TempDir {
 public:
  TempDir() {
    std::string t = (fs::temp_directory_path() / "palpad-replay-test.XXXXXX").string();
    path_ = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

Outcome run(const std::string& command, const TempDir& dir) {
  const fs::path out = dir.path() / "stdout";
  const fs::path err = dir.path() / "stderr";
  const int status = std::system((command + " >" + out.string() + " 2>" + err.string()).c_str());
  Outcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = slurp(out);
  o.err = slurp(err);
  return o;
}

Outcome replay(const fs::path& config, const fs::path& capture, const TempDir& dir) {
  return run(kPalpad.string() + " --config " + config.string() + " --replay " + capture.string(),
             dir);
}

// The configuration checked in beside a capture, written elsewhere with absolute calibration paths
// and `edit` applied (a regex replacement).
fs::path config_copy(const std::string& name, const TempDir& dir, const std::string& pattern = {},
                     const std::string& replacement = {}) {
  std::string text = slurp(kCaptures / (name + ".yaml"));
  text = std::regex_replace(text, std::regex("file: \\.\\./\\.\\./\\.\\./config/"),
                            "file: " + (fs::path(PALPA_SOURCE_DIR) / "config").string() + "/");
  if (!pattern.empty()) {
    const std::string before = text;
    text = std::regex_replace(text, std::regex(pattern), replacement);
    EXPECT_NE(text, before) << "the edit " << pattern << " changed nothing";
  }
  const fs::path p = dir.path() / (name + ".yaml");
  std::ofstream(p) << text;
  return p;
}

// The members of a run's result that a replay must reproduce (not its run id, times or capture).
void expect_same_outcome(const json& recorded, const json& replayed) {
  for (const char* key :
       {"status", "reason", "label", "mass", "com", "pad", "stiffness", "friction", "warnings"}) {
    EXPECT_EQ(recorded.at(key), replayed.at(key)) << key;
  }
}

json recorded_result(const std::string& name) {
  return json::parse(slurp(kCaptures / (name + ".json")));
}

// The first `port:` after the line `start` in a capture's configuration.
int yaml_port_of(const std::string& name, const std::string& start) {
  const std::string text = slurp(kCaptures / (name + ".yaml"));
  std::smatch m;
  EXPECT_TRUE(
      std::regex_search(text, m, std::regex("\\n" + start + "\\n(?:  .*\\n)*?  port: ([0-9]+)")))
      << start;
  return m.empty() ? 0 : std::stoi(m[1].str());
}

// pcapng blocks of a capture (palpa writes little-endian): offset and type of each.
struct Block {
  std::size_t offset;
  std::uint32_t type;
  std::uint32_t length;
};
std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}
std::vector<Block> blocks(const std::vector<std::uint8_t>& b) {
  std::vector<Block> out;
  for (std::size_t at = 0; at + 12 <= b.size();) {
    const std::uint32_t length = get32(b, at + 4);
    out.push_back({at, get32(b, at), length});
    at += length;
  }
  return out;
}
// The enhanced packet blocks, numbered from 1 as Wireshark numbers the packets.
std::vector<Block> packets(const std::vector<std::uint8_t>& b) {
  std::vector<Block> out;
  for (const Block& k : blocks(b)) {
    if (k.type == 6) {
      out.push_back(k);
    }
  }
  return out;
}

// Replays capture `name` with its configuration: exit 0 and the stored outcome. Returns the stored
// result for the caller's checks of what the capture is.
json expect_reproduced(const std::string& name) {
  TempDir dir;
  const Outcome o = replay(config_copy(name, dir), kCaptures / (name + ".pcapng"), dir);
  const json recorded = recorded_result(name);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  if (o.exit_code == 0) {
    expect_same_outcome(recorded, json::parse(o.out));
  }
  // palpad compared it with the result recorded in the capture itself.
  EXPECT_NE(o.err.find(": the outcome is the recorded one ("), std::string::npos) << o.err;
  return recorded;
}

// The block holding the recorded result (the capture's last, an interface statistics block whose
// comment is {"palpa_result": 1, ...}): its offset in the file and where the comment's text is.
struct RecordedBlock {
  std::size_t offset = 0;
  std::size_t text = 0;
  std::size_t size = 0;
};
std::optional<RecordedBlock> recorded_block(const std::vector<std::uint8_t>& b) {
  for (const Block& k : blocks(b)) {
    if (k.type == 5 && b[k.offset + 20] == 1 && b[k.offset + 21] == 0) {
      const std::size_t size = static_cast<std::size_t>(b[k.offset + 22] | (b[k.offset + 23] << 8));
      const std::string text(b.begin() + static_cast<std::ptrdiff_t>(k.offset + 24),
                             b.begin() + static_cast<std::ptrdiff_t>(k.offset + 24 + size));
      if (text.find("\"palpa_result\":1") != std::string::npos) {
        return RecordedBlock{k.offset, k.offset + 24, size};
      }
    }
  }
  return std::nullopt;
}

// All four phases: mass and COM (rotate), stiffness (squeeze), friction (slide), each reproduced
// to the last bit.
TEST(PalpadReplay, FullRunReproducesTheEstimates) {
  const json recorded = expect_reproduced("full");
  EXPECT_EQ(recorded.at("status"), "finished");
  // The warnings: the pose planner reduced tilts at this start pose (the joint limits, and the
  // rotate sizing's gravity moment bound, issue 17 item 4), and the recording's fresh store holds
  // no pad calibration (issue 17), so stiffness used the configured pad. Nothing about the COM.
  const json& warnings = recorded.at("warnings");
  ASSERT_GE(warnings.size(), 2u) << warnings;
  for (std::size_t i = 0; i + 1 < warnings.size(); ++i) {
    EXPECT_EQ(warnings[i].get<std::string>().rfind("pose planner: tilt about ", 0), 0u) << warnings;
  }
  EXPECT_EQ(warnings.back().get<std::string>().rfind("no pad calibration: ", 0), 0u) << warnings;
  EXPECT_TRUE(recorded.at("mass").at("value").is_number());
  for (const json& c : recorded.at("com").at("value")) {
    EXPECT_TRUE(c.is_number());
  }
  EXPECT_TRUE(recorded.at("stiffness").at("k").is_number());
  EXPECT_TRUE(recorded.at("friction").at("mu_s").is_number());
  EXPECT_TRUE(recorded.at("friction").at("mu_k").is_number());
}

// The result recorded at the end of the capture is the one the run printed (explore --json).
TEST(PalpadReplay, TheCaptureHoldsTheRunsResult) {
  for (const std::string name : {"full", "quality_drop", "unplugged"}) {
    const std::vector<std::uint8_t> b = bytes_of(kCaptures / (name + ".pcapng"));
    const auto block = recorded_block(b);
    ASSERT_TRUE(block) << name << ": no recorded result";
    EXPECT_EQ(block->offset, blocks(b).back().offset)
        << name << ": the recorded result is not the last block";
    const json in_capture = json::parse(
        std::string(b.begin() + static_cast<std::ptrdiff_t>(block->text),
                    b.begin() + static_cast<std::ptrdiff_t>(block->text + block->size)));
    expect_same_outcome(recorded_result(name), in_capture);
  }
}

// A replay that reproduces every byte but not the recorded outcome fails, naming the first field
// that differs: here the capture's recorded reason was edited (same length, the block stays valid).
TEST(PalpadReplay, AnOutcomeOtherThanTheRecordedOneFails) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  const auto block = recorded_block(b);
  ASSERT_TRUE(block);
  std::string text(b.begin() + static_cast<std::ptrdiff_t>(block->text),
                   b.begin() + static_cast<std::ptrdiff_t>(block->text + block->size));
  const std::string was = "FRI commanding lost";
  const std::size_t at = text.find(was);
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, was.size(), "FRI commanding LOST");
  std::copy(text.begin(), text.end(), b.begin() + static_cast<std::ptrdiff_t>(block->text));
  const fs::path edited = dir.path() / "other_outcome.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1) << o.err;
  const std::string reason = recorded_result("quality_drop").at("reason").get<std::string>();
  std::string edited_reason = reason;
  edited_reason.replace(edited_reason.find(was), was.size(), "FRI commanding LOST");
  EXPECT_NE(o.err.find("palpad: replay of " + edited.string() +
                       ": the outcome differs from the recorded one: reason: "
                       "recorded " +
                       json(edited_reason).dump() + ", replayed " + json(reason).dump()),
            std::string::npos)
      << o.err;
  ASSERT_FALSE(o.out.empty()) << "the replayed result is printed all the same";
  EXPECT_EQ(json::parse(o.out).at("reason"), reason);
}

// A capture without a recorded result (one recorded before palpad wrote it) replays as before and
// says that the outcome was not checked.
TEST(PalpadReplay, WithoutARecordedResultTheOutcomeIsNotChecked) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  const auto block = recorded_block(b);
  ASSERT_TRUE(block);
  b.resize(block->offset);
  const fs::path edited = dir.path() / "no_result.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.err.find("palpad: replay of " + edited.string() +
                       ": the capture holds no recorded result; the outcome was not checked"),
            std::string::npos)
      << o.err;
}

TEST(PalpadReplay, FriQualityDropReproducesTheAbortAndItsReason) {
  const json recorded = expect_reproduced("quality_drop");
  EXPECT_EQ(recorded.at("status"), "aborted");
  EXPECT_NE(recorded.at("reason").get<std::string>().find("FRI commanding lost"),
            std::string::npos);
}

// Fingertip 1's cable cut during the squeeze (tools/make_test_captures unplugged): the capture ends
// its TCP stream with the device's FIN where palpad's session read the end of file, and the replay
// delivers it there: the same abort, for the same reason.
TEST(PalpadReplay, UnpluggedFingerReproducesTheAbortAndItsReason) {
  const json recorded = expect_reproduced("unplugged");
  EXPECT_EQ(recorded.at("status"), "aborted");
  EXPECT_EQ(recorded.at("reason"), "finger 1: no data or faulted");
}

// The TCP segments of a palpad capture (Ethernet, IPv4 without options): where their flags are.
struct Segment {
  std::size_t flags_at;  // offset of the TCP flags byte in the file
  std::uint16_t src_port;
  std::uint16_t dst_port;
  std::size_t payload;
};
std::vector<Segment> tcp_segments(const std::vector<std::uint8_t>& b) {
  std::vector<Segment> out;
  for (const Block& k : packets(b)) {
    const std::size_t frame = k.offset + 28;
    const std::size_t caplen = get32(b, k.offset + 20);
    if (get32(b, k.offset + 8) != 0 || caplen < 54 || b[frame + 14 + 9] != 6) {
      continue;  // not on the network interface, or not TCP
    }
    const std::size_t tcp = frame + 34;
    const auto port = [&](std::size_t at) {
      return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
    };
    out.push_back({tcp + 13, port(tcp), port(tcp + 2), caplen - 54});
  }
  return out;
}
std::uint16_t finger1_port() {
  return static_cast<std::uint16_t>(yaml_port_of("unplugged", "- name: finger1"));
}

// Without the device's FIN (its flags edited to a plain ACK) the replayed finger never sees its
// link end: the replay does not reproduce the abort (it departs from the capture, or the run ends
// otherwise: the FRI stream is missed while the replay waits for the finger).
TEST(PalpadReplay, WithoutTheFinTheUnpluggedRunIsNotReproduced) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "unplugged.pcapng");
  std::size_t fins = 0;
  for (const Segment& s : tcp_segments(b)) {
    if (s.src_port == finger1_port() && (b[s.flags_at] & 0x01) != 0) {
      b[s.flags_at] = 0x10;
      ++fins;
    }
  }
  ASSERT_EQ(fins, 1U);
  const fs::path edited = dir.path() / "no_fin.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("unplugged", dir), edited, dir);
  const json recorded = recorded_result("unplugged");
  if (o.exit_code == 0) {
    EXPECT_NE(json::parse(o.out).at("reason"), recorded.at("reason")) << o.out;
  } else {
    EXPECT_EQ(o.exit_code, 1) << o.err;
    EXPECT_NE(o.err.find("palpad: replay "), std::string::npos) << o.err;
  }
}

// A FIN in a wrong place — on an earlier segment of the finger's stream, with bytes after it on the
// same connection — is a clear error naming the packet.
TEST(PalpadReplay, AFinBeforeTheEndOfTheStreamIsAClearError) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "unplugged.pcapng");
  const std::vector<Segment> segments = tcp_segments(b);
  std::size_t data = 0;
  std::size_t edited_packet = 0;
  std::size_t number = 0;
  for (const Block& k : packets(b)) {
    ++number;
    for (const Segment& s : segments) {
      if (s.flags_at == k.offset + 28 + 34 + 13 && s.src_port == finger1_port() &&
          s.payload == 50 && ++data == 100) {
        b[s.flags_at] |= 0x01;  // FIN: the device's last bytes, it says
        edited_packet = number;
      }
    }
  }
  ASSERT_NE(edited_packet, 0U);
  const fs::path edited = dir.path() / "early_fin.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("unplugged", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("capture " + edited.string() + ": packet "), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("TCP stream of finger1 (from device): bytes after the end of its connection "
                       "(the FIN of packet " +
                       std::to_string(edited_packet) + ")"),
            std::string::npos)
      << o.err;
  EXPECT_TRUE(o.out.empty());
}

// Another explorer setting makes palpad command the gripper differently from the recording: the
// replay stops at the first difference and names it.
TEST(PalpadReplay, ADifferentSessionStopsAtTheFirstDifference) {
  TempDir dir;
  const fs::path config =
      config_copy("full", dir, "squeeze_step: 0\\.0003", "squeeze_step: 0.0004");
  const Outcome o = replay(config, kCaptures / "full.pcapng", dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("replay diverged from " + (kCaptures / "full.pcapng").string() +
                       ": wsg50 to device: packet "),
            std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("expected "), std::string::npos) << o.err;
}

TEST(PalpadReplay, TruncatedCaptureIsAClearError) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  b.resize(b.size() / 2 + 3);  // inside a block
  const fs::path edited = dir.path() / "truncated.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("capture " + edited.string() + ": packet "), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("truncated file"), std::string::npos) << o.err;
  EXPECT_TRUE(o.out.empty());
}

TEST(PalpadReplay, CorruptedPacketIsAClearError) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  const std::vector<Block> p = packets(b);
  ASSERT_GT(p.size(), 100u);
  // Packet 100's IPv4 TTL (Ethernet header 14 bytes, TTL at 8): its header checksum no longer fits.
  const std::size_t data = p[99].offset + 28;
  ASSERT_EQ(get32(b, p[99].offset + 8), 0u) << "packet 100 is not on the network interface";
  b[data + 14 + 8] ^= 0x01;
  const fs::path edited = dir.path() / "corrupted.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("capture " + edited.string() + ": packet 100: "), std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("checksum"), std::string::npos) << o.err;
}

TEST(PalpadReplay, OutOfOrderTimestampsAreAClearError) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  const std::vector<Block> p = packets(b);
  ASSERT_GT(p.size(), 200u);
  // Packet 200 one second before packet 199.
  const auto ts = [&](const Block& k) {
    return (std::uint64_t{get32(b, k.offset + 12)} << 32) | get32(b, k.offset + 16);
  };
  const std::uint64_t earlier = ts(p[198]) - 1'000'000'000ULL;
  put32(b, p[199].offset + 12, static_cast<std::uint32_t>(earlier >> 32));
  put32(b, p[199].offset + 16, static_cast<std::uint32_t>(earlier));
  const fs::path edited = dir.path() / "reordered.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("packet 200: timestamp"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("is earlier than packet 199"), std::string::npos) << o.err;
}

// A replay never talks to a device. With the WSG 50 configured on a tty (a pseudo-terminal here,
// standing for the cell's RS-232 port) the replay serves the gripper from the capture's serial
// records — this capture has none, its gripper was on TCP, so the run cannot start — and not one
// byte reaches the tty (before, the session opened it and sent its homing command).
TEST(PalpadReplay, AGripperOnATtyIsReplayedNeverOpened) {
  TempDir dir;
  int master = -1;
  int slave = -1;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  const std::string tty = ttyname(slave);
  const fs::path config =
      // The gripper's link (a finger's transport is followed by its calibration, not a host).
      config_copy("full", dir, "\n  transport: tcp\n  host: 127\\.0\\.0\\.1\n  port: \\d+",
                  "\n  transport: serial\n  device: " + tty);
  const Outcome o = replay(config, kCaptures / "full.pcapng", dir);
  EXPECT_EQ(o.exit_code, 1) << o.err;
  ASSERT_EQ(fcntl(master, F_SETFL, O_NONBLOCK), 0);
  std::uint8_t buffer[256];
  const ssize_t n = read(master, buffer, sizeof buffer);
  EXPECT_EQ(n, -1) << "palpad --replay wrote " << n << " bytes to the gripper's tty " << tty;
  close(slave);
  close(master);
}

TEST(PalpadReplay, CaptureWithoutARunNoteIsRefused) {
  TempDir dir;
  std::vector<std::uint8_t> b = bytes_of(kCaptures / "quality_drop.pcapng");
  // The note is the opt_comment of the first packet: turn its option code into one nobody reads
  // (pcapng custom-option range), the block stays well-formed.
  const std::vector<Block> p = packets(b);
  const std::size_t caplen = get32(b, p[0].offset + 20);
  const std::size_t options = p[0].offset + 28 + ((caplen + 3) / 4) * 4;
  ASSERT_EQ(b[options], 1) << "the first packet carries no comment";
  b[options] = 0x99;
  const fs::path edited = dir.path() / "no_note.pcapng";
  write_bytes(edited, b);
  const Outcome o = replay(config_copy("quality_drop", dir), edited, dir);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("no palpad run note"), std::string::npos) << o.err;
}

std::optional<std::string> tshark() {
  if (std::system("command -v tshark >/dev/null 2>&1") != 0) {
    return std::nullopt;
  }
  return "tshark";
}

int yaml_port(const std::string& name, const std::string& section) {
  const std::string text = slurp(kCaptures / (name + ".yaml"));
  std::smatch m;
  EXPECT_TRUE(
      std::regex_search(text, m, std::regex("\\n" + section + ":\\n(?:  .*\\n)*?  port: ([0-9]+)")))
      << section;
  return std::stoi(m[1].str());
}

// Wireshark's dissectors see the FRI datagrams as UDP on their port and the WSG 50 stream as TCP on
// its port (docs/capture.md).
TEST(PalpadReplay, TsharkListsFriOnItsUdpPortAndTheWsg50OnItsTcpPort) {
  const auto t = tshark();
  if (!t) {
    GTEST_SKIP()
        << "tshark is not installed (Debian package tshark): the dissection check is skipped";
  }
  TempDir dir;
  const fs::path capture = kCaptures / "full.pcapng";
  const int fri_port = yaml_port("full", "fri");
  const int wsg_port = yaml_port("full", "gripper");
  const Outcome fri =
      run(*t + " -r " + capture.string() + " -Y 'udp.port==" + std::to_string(fri_port) +
              "' -T fields -e udp.srcport -e udp.dstport -e ip.src",
          dir);
  ASSERT_EQ(fri.exit_code, 0) << fri.err;
  std::size_t from_controller = 0;
  std::size_t to_controller = 0;
  std::istringstream fri_lines(fri.out);
  for (std::string line; std::getline(fri_lines, line);) {
    const std::string port = std::to_string(fri_port);
    EXPECT_EQ(line.rfind(port + "\t" + port + "\t", 0), 0u)
        << line;  // both ends on the FRI port (§3.1)
    if (line.find("\t127.0.0.2") != std::string::npos) {
      ++from_controller;
    } else {
      ++to_controller;
    }
  }
  EXPECT_GT(from_controller, 100u);
  EXPECT_EQ(from_controller, to_controller);  // every monitoring message answered
  const Outcome wsg =
      run(*t + " -r " + capture.string() + " -Y 'tcp.port==" + std::to_string(wsg_port) +
              " && tcp.len>0' -T fields -e tcp.dstport -e tcp.payload",
          dir);
  ASSERT_EQ(wsg.exit_code, 0) << wsg.err;
  std::istringstream wsg_lines(wsg.out);
  std::size_t commands = 0;
  std::size_t lines = 0;
  for (std::string line; std::getline(wsg_lines, line); ++lines) {
    // Every segment carries WSG 50 frames (preamble AA AA AA, protocols.md §1.2).
    EXPECT_NE(line.find("\taaaaaa"), std::string::npos) << line;
    if (line.rfind(std::to_string(wsg_port) + "\t", 0) == 0) {
      ++commands;
    }
  }
  EXPECT_GT(commands, 5u);
  EXPECT_GT(lines, commands);
  // (The fingertips' raw bytes are no protocol Wireshark knows; a heuristic dissector may take one
  // for its own and call it malformed, so only the FRI and WSG 50 packets are judged.)
  const Outcome bad =
      run(*t + " -r " + capture.string() + " -Y '(udp.port==" + std::to_string(fri_port) +
              " || tcp.port==" + std::to_string(wsg_port) +
              ") && (_ws.malformed || tcp.analysis.flags)' -T fields -e frame.number",
          dir);
  ASSERT_EQ(bad.exit_code, 0) << bad.err;
  EXPECT_EQ(bad.out, "") << "malformed or flagged packets";
}

}  // namespace
