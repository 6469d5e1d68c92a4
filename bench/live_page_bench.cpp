// What the live page costs the simulation loop: the headless closed loop (sim step, control, logging) with
// the web server running and 0 or 20 pages connected, against the same loop with no server (the baseline).
// Each page is a real WebSocket client on loopback reading every frame, in a thread of its own, so the loop
// competes with the server and the clients for the machine as it would with browsers on it.
// BM_LiveLoopFlood/R: one page connected while another sends R commands a second of wall time for the whole
// run (R = 0: as fast as the connection takes them); the server's rate limit drops all but 20 a second and
// the loop applies those as `coopmanip run` does. Compare with BM_LiveLoop/1 (the same page, no flood).

#include <benchmark/benchmark.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "bench_scene.hpp"
#include "io/live_channel.hpp"
#include "io/live_setting.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "web/scene_description.hpp"
#include "web/web_server.hpp"

namespace {

using namespace coopmanip;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

// n pages: WebSocket clients reading and discarding every message.
class Pages {
 public:
  Pages(int port, const std::string& token, int n) {
    for (int i = 0; i < n; ++i) {
      auto page = std::make_unique<Page>(io_);
      beast::get_lowest_layer(page->ws).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
      page->ws.handshake("127.0.0.1", "/ws?token=" + token);
      pages_.push_back(std::move(page));
    }
    for (auto& p : pages_) read(*p);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Pages() {
    io_.stop();
    thread_.join();
  }
  std::uint64_t bytes() const { return bytes_; }

 private:
  struct Page {
    explicit Page(asio::io_context& io) : ws(io) {}
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer buffer;
  };
  void read(Page& p) {
    p.ws.async_read(p.buffer, [this, &p](beast::error_code ec, std::size_t n) {
      if (ec) return;
      bytes_ += n;
      p.buffer.consume(p.buffer.size());
      read(p);
    });
  }
  asio::io_context io_;
  std::vector<std::unique_ptr<Page>> pages_;
  std::thread thread_;
  std::atomic<std::uint64_t> bytes_{0};
};

// A page that sends valid commands at `rate` a second (0: as fast as the connection takes them), never
// reading, on a thread of its own.
class Flood {
 public:
  Flood(int port, const std::string& token, double rate) : ws_(io_) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.handshake("127.0.0.1", "/ws?token=" + token);
    ws_.text(true);
    thread_ = std::thread([this, rate] {
      const std::string command = R"({"type": "set", "path": "controller.internal_tension", "value": -15})";
      const auto start = std::chrono::steady_clock::now();
      beast::error_code ec;
      while (!stop_ && !ec) {
        ws_.write(asio::buffer(command), ec);
        ++sent_;
        if (rate > 0 && sent_ % 100 == 0)  // paced in bursts of 100
          std::this_thread::sleep_until(start +
                                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                            std::chrono::duration<double>(sent_ / rate)));
      }
    });
  }
  ~Flood() {
    stop_ = true;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    thread_.join();
  }
  std::uint64_t sent() const { return sent_; }

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
};

// Arg -1: no server (the baseline); 0 or more: the server with that many pages.
void liveLoop(benchmark::State& state, int pages, double flood_rate) {
  bench::Scene s(false);
  const std::string path = (std::filesystem::temp_directory_path() / "coopmanip_bench_live_log.csv").string();
  io::RunLog log(path, io::SignalSchema::of(*s.model));
  io::RunSummary summary;
  auto channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(*s.model));
  std::unique_ptr<web::WebServer> server;
  std::unique_ptr<Pages> clients;
  std::unique_ptr<Flood> flooder;
  std::uint64_t applied = 0;
  if (pages >= 0) {
    web::ServerOptions options;
    options.port = 0;
    options.root = COOPMANIP_WEB_BUILD_DIR;
    options.token = web::newToken();
    server = std::make_unique<web::WebServer>(options, *channel, s.scenario,
                                              web::sceneDescription(s.model->world.mj.get()));
    clients = std::make_unique<Pages>(server->port(), options.token, pages);
    if (flood_rate >= 0) flooder = std::make_unique<Flood>(server->port(), options.token, flood_rate);
  }
  auto frame = std::make_unique<io::LiveFrame>();
  long k = 0;
  for (auto _ : state) {
    s.next(state);
    sim::cycle(*s.model, *s.data);
    log.append(s.data->sample);
    summary.add(s.data->sample);
    if (server) {  // what `coopmanip run` does for the page: commands, and a frame every 10 ms of sim time
      io::LiveCommand command;
      while (channel->poll(command)) {
        io::applyLiveSetting(s.scenario, *s.data, command.assignment.data(), s.data->world.mj->time);
        ++applied;
      }
      channel->sim_time.store(s.data->sample.t, std::memory_order_relaxed);
      if (++k % 10 == 0) {
        channel->fill(*s.model, *s.data, 0, *frame);
        channel->publish(*frame);
      }
    }
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(s.model->control_period, benchmark::Counter::kIsIterationInvariantRate);
  if (server) {
    state.counters["page_MB_per_s"] = benchmark::Counter(clients->bytes() / 1e6, benchmark::Counter::kIsRate);
    state.counters["frames_dropped_by_pages"] = static_cast<double>(server->framesDropped());
    state.counters["frames_refused_by_queue"] = static_cast<double>(channel->frames_dropped.load());
    if (flooder) {
      state.counters["commands_sent_per_s"] =
          benchmark::Counter(static_cast<double>(flooder->sent()), benchmark::Counter::kIsRate);
      state.counters["commands_dropped"] = static_cast<double>(server->commandsDropped());
      state.counters["commands_applied"] = static_cast<double>(applied);
    }
    flooder.reset();
    clients.reset();
    server->stop();
  }
}

void BM_LiveLoop(benchmark::State& state) { liveLoop(state, static_cast<int>(state.range(0)), -1.0); }
void BM_LiveLoopFlood(benchmark::State& state) { liveLoop(state, 1, static_cast<double>(state.range(0))); }

}  // namespace

BENCHMARK(BM_LiveLoop)
    ->Arg(-1)
    ->Arg(0)
    ->Arg(1)
    ->Arg(20)
    ->MinTime(2.0)
    ->UseRealTime()
    ->ComputeStatistics("max", bench::worst);
BENCHMARK(BM_LiveLoopFlood)
    ->Arg(5000)
    ->Arg(0)
    ->MinTime(2.0)
    ->UseRealTime()
    ->ComputeStatistics("max", bench::worst);
