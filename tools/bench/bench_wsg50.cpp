// WSG 50 figures: stream-parser decode rate, and round-trip time of one request through the client
// session to the emulator on loopback, beside a plain TCP echo of the same request size measured in
// the same run. The server side (emulator, echo) runs on its own thread.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <thread>

#include "drivers/wsg50/session.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace {

using namespace palpa;
using namespace std::chrono_literals;
using ByteVec = std::vector<std::uint8_t>;
namespace ip = asio::ip;

constexpr std::size_t kLoopPayload = 4;  // loop request: 12 bytes, answer: 14 bytes

void BM_DecodeFrames(benchmark::State& state) {
  // A realistic mix: auto-update answers, a pending and a final motion answer, split at odd
  // offsets.
  ByteVec stream;
  for (int i = 0; i < 1000; ++i) {
    const auto f =
        wsg50::encode_response({wsg50::CommandId::kGetOpeningWidth, wsg50::StatusCode::kSuccess,
                                static_cast<float>(i) * 0.1F});
    stream.insert(stream.end(), f.begin(), f.end());
    if (i % 100 == 0) {
      const auto p =
          wsg50::encode_response({wsg50::CommandId::kMove, wsg50::StatusCode::kCmdPending, {}});
      stream.insert(stream.end(), p.begin(), p.end());
    }
  }
  std::int64_t frames = 0;
  for (auto _ : state) {
    wsg50::StreamParser parser;
    for (std::size_t pos = 0; pos < stream.size(); pos += 1400) {  // TCP-segment-sized reads
      parser.feed(std::span(stream).subspan(pos, std::min<std::size_t>(1400, stream.size() - pos)));
      while (auto r = parser.next()) {
        auto decoded = wsg50::decode_response(r->value());
        benchmark::DoNotOptimize(decoded);
        ++frames;
      }
    }
  }
  state.SetItemsProcessed(frames);
  state.SetBytesProcessed(static_cast<std::int64_t>(stream.size()) * state.iterations());
}
BENCHMARK(BM_DecodeFrames)->Unit(benchmark::kMicrosecond);

// The servers: a WSG 50 emulator and a plain echo, both on 127.0.0.1, on one thread.
class Servers {
 public:
  Servers()
      : emulator_(io_, sim::Wsg50EmulatorConfig{}),
        acceptor_(io_, {ip::make_address("127.0.0.1"), 0}) {
    if (!emulator_.start().ok()) {
      std::fprintf(stderr, "bench_wsg50: emulator did not start\n");
      std::exit(1);
    }
    accept();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Servers() {
    io_.stop();
    thread_.join();
  }
  std::uint16_t emulator_port() const { return emulator_.tcp_port(); }
  std::uint16_t echo_port() const { return acceptor_.local_endpoint().port(); }

 private:
  struct Echo : std::enable_shared_from_this<Echo> {
    explicit Echo(ip::tcp::socket s) : socket(std::move(s)) {}
    void read() {
      socket.async_read_some(asio::buffer(buf),
                             [self = shared_from_this()](error_code ec, std::size_t n) {
                               if (ec) {
                                 return;
                               }
                               asio::async_write(self->socket, asio::buffer(self->buf, n),
                                                 [self](error_code ec2, std::size_t) {
                                                   if (!ec2) {
                                                     self->read();
                                                   }
                                                 });
                             });
    }
    ip::tcp::socket socket;
    std::array<std::uint8_t, 256> buf{};
  };
  void accept() {
    acceptor_.async_accept([this](error_code ec, ip::tcp::socket s) {
      if (ec) {
        return;
      }
      s.set_option(ip::tcp::no_delay(true));
      std::make_shared<Echo>(std::move(s))->read();
      accept();
    });
  }

  asio::io_context io_;
  sim::Wsg50Emulator emulator_;
  ip::tcp::acceptor acceptor_;
  std::thread thread_;
};

Servers& servers() {
  static Servers s;
  return s;
}

void BM_RoundTripSessionToEmulator(benchmark::State& state) {
  asio::io_context io;
  wsg50::SessionConfig cfg;
  cfg.transport = transport::TcpOptions{"127.0.0.1", servers().emulator_port(), true};
  cfg.update_period_ms = 0;
  cfg.state_period_ms = 0;
  wsg50::Session session(io, cfg);
  session.start();
  while (session.connection_state() != wsg50::ConnectionState::kConnected) {
    io.run_one_for(10ms);
  }
  const ByteVec payload(kLoopPayload, 0x5A);
  for (auto _ : state) {
    bool done = false;
    bool ok = false;
    session.request(wsg50::req::Loop{payload}, [&](const wsg50::GripperResult<wsg50::Response>& r) {
      done = true;
      ok = r.ok();
    });
    while (!done) {
      io.run_one();
    }
    if (!ok) {
      state.SkipWithError("loop request failed");
      break;
    }
  }
  bool closed = false;
  session.shutdown([&] { closed = true; });
  while (!closed) {
    io.run_one_for(10ms);
  }
}
BENCHMARK(BM_RoundTripSessionToEmulator)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RoundTripTcpEcho(benchmark::State& state) {
  asio::io_context io;
  ip::tcp::socket socket(io);
  socket.connect({ip::make_address("127.0.0.1"), servers().echo_port()});
  socket.set_option(ip::tcp::no_delay(true));
  const ByteVec request = wsg50::encode_request(wsg50::req::Loop{ByteVec(kLoopPayload, 0x5A)});
  ByteVec back(request.size());
  for (auto _ : state) {
    asio::write(socket, asio::buffer(request));
    asio::read(socket, asio::buffer(back));
  }
}
BENCHMARK(BM_RoundTripTcpEcho)->Unit(benchmark::kMicrosecond)->UseRealTime();

// Keeps each run's time per iteration so the ratio can be printed after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.iterations > 0) {
        times_[r.benchmark_name()] = r.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratio() const {
    const auto s = times_.find("BM_RoundTripSessionToEmulator/real_time");
    const auto e = times_.find("BM_RoundTripTcpEcho/real_time");
    if (s == times_.end() || e == times_.end() || e->second <= 0) {
      return;
    }
    std::printf("\nround trip: session→emulator %.1f us, plain TCP echo %.1f us, ratio %.2f\n",
                s->second, e->second, s->second / e->second);
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratio();
  benchmark::Shutdown();
  return 0;
}
