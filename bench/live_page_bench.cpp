// What the live page costs the simulation loop: the headless closed loop (sim step, control, logging) with
// the web server running and 0 or 20 pages connected, against the same loop with no server (the baseline).
// Each page is a real WebSocket client on loopback reading every frame, in a thread of its own, so the loop
// competes with the server and the clients for the machine as it would with browsers on it.

#include <benchmark/benchmark.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "bench_scene.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/live_channel.hpp"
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
  Pages(int port, int n) {
    for (int i = 0; i < n; ++i) {
      auto page = std::make_unique<Page>(io_);
      beast::get_lowest_layer(page->ws).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
      page->ws.handshake("127.0.0.1", "/ws");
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

// Arg -1: no server (the baseline); 0 or more: the server with that many pages.
void BM_LiveLoop(benchmark::State& state) {
  const int pages = static_cast<int>(state.range(0));
  bench::Scene s(false);
  const std::string path = (std::filesystem::temp_directory_path() / "coopmanip_bench_live_log.csv").string();
  io::CsvLog log(path);
  io::RunSummary summary;
  auto channel = std::make_unique<io::LiveChannel>();
  std::unique_ptr<web::WebServer> server;
  std::unique_ptr<Pages> clients;
  if (pages >= 0) {
    web::ServerOptions options;
    options.port = 0;
    options.root = COOPMANIP_WEB_BUILD_DIR;
    server = std::make_unique<web::WebServer>(options, *channel, s.scenario,
                                              web::sceneDescription(s.model->world.mj.get()));
    clients = std::make_unique<Pages>(server->port(), pages);
  }
  auto frame = std::make_unique<io::LiveFrame>();
  long k = 0;
  for (auto _ : state) {
    s.next(state);
    sim::cycle(*s.model, *s.data);
    log.append(s.data->sample);
    summary.add(s.data->sample);
    if (server) {  // what `coopmanip run` does for the page: a frame every 10 ms of sim time
      channel->sim_time.store(s.data->sample.t, std::memory_order_relaxed);
      if (++k % 10 == 0) {
        io::fillFrame(*s.model, *s.data, 0, *frame);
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
    clients.reset();
    server->stop();
  }
}

}  // namespace

BENCHMARK(BM_LiveLoop)
    ->Arg(-1)
    ->Arg(0)
    ->Arg(20)
    ->MinTime(2.0)
    ->UseRealTime()
    ->ComputeStatistics("max", bench::worst);
