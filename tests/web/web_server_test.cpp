// The live page's server against real clients (Beast HTTP and WebSocket over loopback) and the real scene.

#include "web/web_server.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "io/live_channel.hpp"
#include "io/run_log.hpp"
#include "io/scenario.hpp"
#include "support/cell_yaml.hpp"
#include "support/reference_scene.hpp"
#include "web/scene_description.hpp"

namespace coopmanip::web {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using nlohmann::json;

struct Response {
  unsigned status = 0;
  std::string type, body;
};

using Headers = std::vector<std::pair<http::field, std::string>>;

Response get(int port, const std::string& target, http::verb verb = http::verb::get,
             const Headers& headers = {}) {
  asio::io_context io;
  beast::tcp_stream stream(io);
  stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, "127.0.0.1");
  for (const auto& [field, value] : headers) req.set(field, value);
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.skip(verb == http::verb::head);  // a HEAD response has a length but no body
  http::read(stream, buffer, parser);
  const auto& res = parser.get();
  return {res.result_int(), std::string(res[http::field::content_type]), res.body()};
}

// The status a WebSocket handshake to `target` is answered with (101: accepted), sent with these Host and
// Origin headers (no Origin header when empty, as from a program rather than a browser).
unsigned handshakeStatus(int port, const std::string& target, const std::string& origin,
                         const std::string& host = "127.0.0.1", const Headers& headers = {}) {
  asio::io_context io;
  websocket::stream<beast::tcp_stream> ws(io);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  ws.set_option(websocket::stream_base::decorator([origin, headers](websocket::request_type& req) {
    if (!origin.empty()) req.set(http::field::origin, origin);
    for (const auto& [field, value] : headers) req.set(field, value);
  }));
  websocket::response_type res;
  beast::error_code ec;
  ws.handshake(res, host, target, ec);
  return res.result_int();
}

// A WebSocket client that reads messages synchronously with a deadline.
class Client {
 public:
  explicit Client(int port, int receive_buffer = 0, const std::string& target = "/ws") : ws_(io_) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    if (receive_buffer > 0) socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.handshake("127.0.0.1", target);
  }

  // The next text message of that type (binary ones are skipped; text ones of other types are kept for
  // later).
  json nextText(const std::string& type = "") {
    for (auto it = backlog_.begin(); it != backlog_.end(); ++it)
      if (type.empty() || it->value("type", "") == type) {
        json j = *it;
        backlog_.erase(it);
        return j;
      }
    for (;;) {
      beast::flat_buffer buffer;
      ws_.read(buffer);
      if (!ws_.got_text()) {
        ++binaries;
        last_binary = beast::buffers_to_string(buffer.data());
        continue;
      }
      json j = json::parse(beast::buffers_to_string(buffer.data()));
      if (type.empty() || j.value("type", "") == type) return j;
      if (j.value("type", "") != "status") backlog_.push_back(std::move(j));
    }
  }

  std::string nextBinary() {
    for (;;) {
      beast::flat_buffer buffer;
      ws_.read(buffer);
      if (!ws_.got_text()) return beast::buffers_to_string(buffer.data());
    }
  }

  void sendText(const std::string& s) {
    ws_.text(true);
    ws_.write(asio::buffer(s));
  }
  json command(const json& j) {
    sendText(j.dump());
    return nextText("reply");
  }

  websocket::stream<beast::tcp_stream>& ws() { return ws_; }
  int binaries = 0;
  std::string last_binary;

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_;
  std::vector<json> backlog_;
};

class WebServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new io::Scenario(test::referenceScenario());
    model_ = new sim::LoopModel(scenario_->loop);
  }
  static void TearDownTestSuite() {
    delete model_;
    delete scenario_;
  }

  void SetUp() override {
    channel_ = std::make_unique<io::LiveChannel>(io::SignalSchema::of(*model_));
    ServerOptions options;
    options.port = 0;
    options.root = COOPMANIP_WEB_BUILD_DIR;
    server_ =
        std::make_unique<WebServer>(options, *channel_, *scenario_, sceneDescription(model_->world.mj.get()));
  }

  // Runs the real loop for n cycles, publishing a frame every 10 as `coopmanip run` does.
  void publishCycles(sim::LoopData& data, int n) {
    auto frame = std::make_unique<io::LiveFrame>();
    for (int k = 0; k < n; ++k) {
      sim::cycle(*model_, data);
      if (k % 10 == 9) {
        channel_->fill(*model_, data, 0, *frame);
        channel_->publish(*frame);
      }
    }
  }

  static io::Scenario* scenario_;
  static sim::LoopModel* model_;
  std::unique_ptr<io::LiveChannel> channel_;
  std::unique_ptr<WebServer> server_;
};
io::Scenario* WebServerTest::scenario_ = nullptr;
sim::LoopModel* WebServerTest::model_ = nullptr;

TEST_F(WebServerTest, ServesThePageWithItsTypes) {
  const int port = server_->port();
  ASSERT_GT(port, 0);
  Response index = get(port, "/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.type, "text/html; charset=utf-8");
  EXPECT_NE(index.body.find("importmap"), std::string::npos);
  EXPECT_EQ(get(port, "/app.js").type, "text/javascript; charset=utf-8");
  EXPECT_EQ(get(port, "/style.css").type, "text/css; charset=utf-8");
  const Response three = get(port, "/vendor/three/three.module.js");
  EXPECT_EQ(three.status, 200u);
  EXPECT_GT(three.body.size(), 1000u);
  EXPECT_EQ(get(port, "/index.html?x=1").status, 200u);
  EXPECT_EQ(get(port, "/", http::verb::head).status, 200u);
  EXPECT_EQ(get(port, "/", http::verb::post).status, 405u);
  EXPECT_STREQ(mimeType("a/b.png"), "image/png");
  EXPECT_STREQ(mimeType("x.unknown"), "application/octet-stream");
}

TEST_F(WebServerTest, UnknownPathsAndTraversalGet404) {
  const int port = server_->port();
  for (const char* target :
       {"/nope.html", "/../CMakeCache.txt", "/vendor/../../CMakeCache.txt", "/%2e%2e/CMakeCache.txt",
        "/..%2fCMakeCache.txt", "/vendor/..\\..\\CMakeCache.txt", "//etc/passwd", "/vendor",
        "/./../web/index.html"}) {
    const Response r = get(port, target);
    EXPECT_EQ(r.status, 404u) << target;
    EXPECT_EQ(r.body.find("coopmanip"), std::string::npos) << target;
  }
  // A symlink inside the root that points out of it is not followed.
  const fs::path link = fs::path(COOPMANIP_WEB_BUILD_DIR) / "escape-test-link";
  fs::remove(link);
  fs::create_symlink("/etc/hostname", link);
  EXPECT_EQ(get(port, "/escape-test-link").status, 404u);
  fs::remove(link);
}

TEST_F(WebServerTest, ServesTheRunLogUpToTheLastWholeRow) {
  const fs::path log = fs::temp_directory_path() / "coopmanip-web-log.csv";
  {
    std::ofstream f(log);
    f << "t,x\n0,1\n0.001,1.5\n0.002,";  // the writer thread is mid-row
  }
  channel_->setLogPath(log.string());
  const Response r = get(server_->port(), "/api/log.csv");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.type, "text/csv; charset=utf-8");
  EXPECT_EQ(r.body, "t,x\n0,1\n0.001,1.5\n");
}

// The page draws a cell's supports: fixed geoms of the world body, in the scene it is sent.
TEST(SceneDescription, CarriesTheSupportsOfTheEnvironment) {
  const io::Scenario s = test::referenceScenario(
      {"environment=[{name: table, position: [0.6, 0, 0.1], size: [0.4, 0.4, 0.2]}]"});
  const sim::LoopModel model(s.loop);
  const json scene = sceneDescription(model.world.mj.get());
  const auto table = std::find_if(scene["geoms"].begin(), scene["geoms"].end(),
                                  [](const json& g) { return g["name"] == "table"; });
  ASSERT_NE(table, scene["geoms"].end());
  EXPECT_EQ((*table)["body"], 0);
  EXPECT_EQ((*table)["type"], "box");
  EXPECT_EQ((*table)["size"], json({0.2, 0.2, 0.1}));
  EXPECT_EQ((*table)["pos"], json({0.6, 0.0, 0.1}));
}

// Download CSV of a run whose log is HDF5: its rows written so far, as CSV, the mode by name.
TEST_F(WebServerTest, ServesAnHdf5RunLogAsCsv) {
  const fs::path log = fs::temp_directory_path() / "coopmanip-web-log.h5";
  sim::LoopData data(*model_);
  data.setpoint = scenario_->setpoint;
  sim::reset(*model_, data);
  const io::SignalSchema schema = io::SignalSchema::of(*model_);
  {
    io::RunLog file(log.string(), schema, io::LogSelection(schema), io::LogFormat::kHdf5);
    for (int k = 0; k < 50; ++k) {
      sim::cycle(*model_, data);
      file.append(data.sample);
    }
  }
  channel_->setLogPath(log.string());
  const Response r = get(server_->port(), "/api/log.csv");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.type, "text/csv; charset=utf-8");
  std::string header;
  for (const std::string& c : schema.columns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(r.body.substr(0, r.body.find('\n')), header);
  EXPECT_EQ(std::count(r.body.begin(), r.body.end(), '\n'), 51);
  EXPECT_NE(r.body.find("\n0.049,stabilising,"), std::string::npos) << r.body.substr(r.body.rfind("\n", r.body.size() - 2));
  EXPECT_EQ(r.body, io::csvText(io::readLog(log.string())));
}

TEST_F(WebServerTest, HelloDescribesTheSceneAndFramesCarryTheLoopsState) {
  sim::LoopData data(*model_);
  data.setpoint = scenario_->setpoint;
  sim::reset(*model_, data);
  Client client(server_->port());
  const json hello = client.nextText("hello");
  EXPECT_EQ(hello["scenario"], "two_puma_box");
  const std::size_t width = channel_->schema().width();
  EXPECT_EQ(hello["columns"].size(), width);
  EXPECT_EQ(hello["columns"][3], "obj_y");
  EXPECT_EQ(hello["arms"], json({"robot1", "robot2"}));
  EXPECT_EQ(hello["members"], json::parse("[[1, 2]]"));
  int torques = 0;
  for (const json& signal : hello["signals"]) {
    std::size_t columns = signal["columns"].size();
    EXPECT_GE(columns, 1u) << signal;
    torques += signal["name"] == "arm.torque";
  }
  EXPECT_EQ(torques, 2);
  EXPECT_EQ(hello["scene"]["bodies"].size(), static_cast<std::size_t>(model_->world.mj->nbody));
  EXPECT_GE(hello["scene"]["geoms"].size(), 10u);
  std::vector<std::string> cameras;
  for (const json& c : hello["scene"]["cameras"]) cameras.push_back(c["name"]);
  EXPECT_EQ(cameras, (std::vector<std::string>{"front", "three_quarter", "top"}));
  EXPECT_EQ(hello["settings"]["controller.internal_tension"], -15.0);
  EXPECT_EQ(hello["settings"]["trajectory.type"], "sine");

  publishCycles(data, 100);
  // Frames go out at 60 Hz of wall time: the one with the last published sample may be the second or third.
  std::vector<double> f;
  for (int k = 0; k < 20; ++k) {
    const std::string bytes = client.nextBinary();
    ASSERT_EQ(bytes.size() % sizeof(double), 0u);
    f.resize(bytes.size() / sizeof(double));
    std::memcpy(f.data(), bytes.data(), bytes.size());
    if (f[2 + (static_cast<int>(f[0]) - 1) * width] == data.sample.t) break;
  }
  const int rows = static_cast<int>(f[0]);
  ASSERT_EQ(f[1], width);
  ASSERT_GE(rows, 1);
  const std::size_t poses = 2 + rows * width;
  ASSERT_EQ(f[poses], model_->world.mj->nbody);
  const std::size_t grasps = poses + 1 + 7 * model_->world.mj->nbody;
  ASSERT_EQ(f[grasps], 2);
  ASSERT_EQ(f.size(), grasps + 1 + 18 * 2);
  // The latest row is the latest published sample; the object's body pose is the world's.
  const double* last = f.data() + 2 + (rows - 1) * width;
  EXPECT_NEAR(last[0], data.sample.t, 1e-12);
  EXPECT_NEAR(last[3], data.sample.object.p_WC.y(), 1e-12);
  const int box = model_->world.object_body;
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(f[poses + 1 + 7 * box + k], data.world.mj->xpos[3 * box + k], 1e-12);
}

// A cell of three arms: the hello names them, a torque signal each and a tension per member; a frame carries
// every grasp, and its sample is the loop's by column name.
TEST(WebServerCells, AThreeArmCellIsDescribedAndFramedByName) {
  const io::Scenario scenario = io::loadScenario(test::sourcePath("scenarios/three_puma_table.yaml"), {});
  const sim::LoopModel model(scenario.loop);
  auto channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(model));
  ServerOptions options;
  options.port = 0;
  options.root = COOPMANIP_WEB_BUILD_DIR;
  WebServer server(options, *channel, scenario, sceneDescription(model.world.mj.get()));
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  Client client(server.port());
  const json hello = client.nextText("hello");
  EXPECT_EQ(hello["arms"], json({"left", "right", "far"}));
  EXPECT_EQ(hello["members"], json::parse("[[1, 2], [1, 3], [2, 3]]"));
  std::vector<std::string> torque_columns;
  for (const json& signal : hello["signals"])
    if (signal["name"] == "arm.torque") torque_columns.push_back(signal["columns"][0]);
  EXPECT_EQ(torque_columns, (std::vector<std::string>{"tau1_1", "tau2_1", "tau3_1"}));
  const std::vector<std::string> columns = hello["columns"];
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  ASSERT_LT(column("tension_meas_3"), columns.size());
  ASSERT_LT(column("friction_use_3"), columns.size());
  ASSERT_LT(column("grip_3"), columns.size());
  EXPECT_EQ(hello["internal_forces"], "fixed");
  EXPECT_DOUBLE_EQ(hello["friction_margin"].get<double>(), 0.7);

  auto frame = std::make_unique<io::LiveFrame>();
  for (int k = 0; k < 300; ++k) sim::cycle(model, data);
  channel->fill(model, data, 0, *frame);
  channel->publish(*frame);
  const std::string bytes = client.nextBinary();
  std::vector<double> f(bytes.size() / sizeof(double));
  std::memcpy(f.data(), bytes.data(), bytes.size());
  ASSERT_EQ(f[0], 1);
  ASSERT_EQ(f[1], columns.size());
  const double* row = f.data() + 2;
  EXPECT_EQ(row[column("t")], data.sample.t);
  EXPECT_EQ(row[column("tension_meas_3")], data.sample.tension_meas[2]);
  EXPECT_EQ(row[column("tau3_2")], data.sample.torques[2][1]);
  EXPECT_EQ(row[column("friction_use_2")], data.sample.grasp[1].friction_use);
  EXPECT_EQ(row[column("grip_3")], data.sample.grip[2]);
  const std::size_t grasps = 2 + columns.size() + 1 + 7 * static_cast<std::size_t>(f[2 + columns.size()]);
  ASSERT_EQ(f[grasps], 3);
  ASSERT_EQ(f.size(), grasps + 1 + 18 * 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(f[grasps + 1 + 2 * 18 + 12 + k], data.sample.grasp[2].f_W[k]);
}

TEST_F(WebServerTest, BadMessagesAreAnsweredAndChangeNothing) {
  Client client(server_->port());
  client.nextText("hello");
  const auto error = [&](const std::string& message) {
    client.sendText(message);
    const json r = client.nextText("reply");
    EXPECT_FALSE(r["ok"]) << message;
    return r.value("error", std::string());
  };
  EXPECT_NE(error("not json {").find("not JSON"), std::string::npos);
  EXPECT_NE(error("[1, 2]").find("\"type\""), std::string::npos);
  EXPECT_NE(error(R"({"type": "fly"})").find("unknown type 'fly'"), std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "controller.internal_tension", "value": 5000})")
                .find("controller.internal_tension: expected a number from -1000 to 1000"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "controller.internal_tension", "value": "soft"})")
                .find("controller.internal_tension"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "trajectory.type", "value": "zigzag"})").find("one of: sine"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "trajectory.type", "value": "waypoints"})")
                .find("trajectory.waypoints: the scenario has no waypoints to follow"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"type": "set", "path": "trajectory.center", "value": [0, 1]})").find("trajectory.center"),
      std::string::npos);
  EXPECT_NE(
      error(R"({"type": "set", "path": "sim.timestep", "value": 0.002})").find("cannot change while running"),
      std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "no.such", "value": 1})").find("unknown setting"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "set", "path": "run.slowdown", "value": 0})").find("0.01 to 1000"),
            std::string::npos);
  EXPECT_NE(error(std::string(5000, ' ')).find("message too big: 5000 bytes"), std::string::npos);
  client.ws().binary(true);
  client.ws().write(asio::buffer(std::string("\x01\x02")));
  EXPECT_NE(client.nextText("reply")["error"].get<std::string>().find("binary"), std::string::npos);
  EXPECT_EQ(server_->commandsRejected(), 13u);
  io::LiveCommand command;
  EXPECT_FALSE(channel_->poll(command)) << "a refused command reached the loop";

  // The connection still works, and good commands reach the loop, checked and as --set would write them.
  EXPECT_TRUE(
      client.command({{"type", "set"}, {"path", "controller.internal_tension"}, {"value", -25}, {"id", 7}})
          .value("ok", false));
  ASSERT_TRUE(channel_->poll(command));
  EXPECT_EQ(command.kind, io::LiveCommand::Kind::kSet);
  EXPECT_STREQ(command.assignment.data(), "controller.internal_tension=-25");
  EXPECT_EQ(client.nextText("settings")["settings"]["controller.internal_tension"], -25.0);
  // A setting the loop applied from elsewhere (a Redis input key) reaches the page too.
  channel_->noteApplied("trajectory.period=2.5");
  for (int k = 0; k < 20; ++k) {
    const json settings = client.nextText("settings")["settings"];
    if (settings["trajectory.period"] == 2.5) {
      EXPECT_EQ(settings["controller.internal_tension"], -25.0);
      break;
    }
    ASSERT_LT(k, 19) << "the applied period never reached the page";
  }
  EXPECT_TRUE(client.command({{"type", "pause"}})["ok"]);
  ASSERT_TRUE(channel_->poll(command));
  EXPECT_EQ(command.kind, io::LiveCommand::Kind::kPause);
}

// A push by hand: a force the loop holds for sim::kHandPushHold unless renewed; a bad or too strong one is a
// one-line error naming what a push expects, and reaches nothing.
TEST_F(WebServerTest, APushFromThePageReachesTheLoopWithinItsBound) {
  Client client(server_->port());
  client.nextText("hello");
  EXPECT_TRUE(client.command({{"type", "push"}, {"force", {3, -4, 0.5}}})["ok"]);
  io::LiveCommand command;
  ASSERT_TRUE(channel_->poll(command));
  EXPECT_EQ(command.kind, io::LiveCommand::Kind::kPush);
  EXPECT_EQ(command.force, (std::array<double, 3>{3, -4, 0.5}));
  EXPECT_EQ(command.number, sim::kHandPushHold);
  for (const char* bad : {R"({"type": "push"})", R"({"type": "push", "force": [1, 2]})",
                          R"({"type": "push", "force": [1, "2", 3]})", R"({"type": "push", "force": [0, 0, 50.1]})",
                          R"({"type": "push", "force": {"x": 1}})"}) {
    client.sendText(bad);
    const json r = client.nextText("reply");
    EXPECT_FALSE(r["ok"]) << bad;
    EXPECT_EQ(r.value("error", std::string()).rfind("push: expected \"force\": [x, y, z] (N, world) of at most 50 N", 0), 0u)
        << r.dump();
  }
  EXPECT_FALSE(channel_->poll(command)) << "a refused push reached the loop";
}

TEST_F(WebServerTest, AnOversizedMessageClosesThatConnectionOnly) {
  Client big(server_->port()), other(server_->port());
  big.nextText("hello");
  other.nextText("hello");
  beast::error_code ec;
  big.ws().text(true);
  big.ws().write(asio::buffer(std::string(200000, 'x')),
                 ec);  // the server may close before it is all written
  beast::flat_buffer buffer;
  for (int k = 0; k < 20 && !ec; ++k) big.ws().read(buffer, ec);  // status messages, then the close
  // Beast answers with close code 1009; whether the client sees the code or only the reset depends on how
  // much of its message was still being written when the server closed.
  ASSERT_TRUE(ec);
  if (ec == websocket::error::closed) {
    EXPECT_EQ(big.ws().reason().code, websocket::close_code::too_big);
  }
  for (int k = 0; k < 100 && server_->clients() != 1; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->clients(), 1u);
  EXPECT_TRUE(other.command({{"type", "resume"}})["ok"]);
}

TEST_F(WebServerTest, ASlowPageLosesFramesNotTheLoop) {
  sim::LoopData data(*model_);
  data.setpoint = scenario_->setpoint;
  sim::reset(*model_, data);
  Client slow(server_->port(), 2048);  // a tiny receive buffer, and it never reads
  for (int k = 0; k < 100 && server_->clients() < 1; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  auto frame = std::make_unique<io::LiveFrame>();
  std::uint64_t refused = 0;
  for (int k = 0; k < 1500; ++k) {  // 15 s of frames in ~3 s of wall time
    sim::cycle(*model_, data);
    channel_->fill(*model_, data, 0, *frame);
    if (!channel_->publish(*frame)) ++refused;
    if (k % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (int k = 0; k < 100 && server_->framesDropped() == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GT(server_->framesDropped(), 0u);
  EXPECT_EQ(refused, 0u) << "the server fell behind the loop";
  EXPECT_EQ(channel_->frames_dropped.load(), refused);
}

TEST_F(WebServerTest, StopClosesPagesAsGoingAway) {
  Client client(server_->port());
  client.nextText("hello");
  const auto start = std::chrono::steady_clock::now();
  std::thread stopper([&] { server_->stop(); });  // while the page reads, as a browser does
  beast::flat_buffer buffer;
  beast::error_code ec;
  for (int k = 0; k < 20 && !ec; ++k) client.ws().read(buffer, ec);
  stopper.join();
  EXPECT_EQ(ec, websocket::error::closed);
  EXPECT_EQ(client.ws().reason().code, websocket::close_code::going_away);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(900))
      << "stop() waited for its deadline although the page answered the close";
  EXPECT_EQ(server_->clients(), 0u);
  server_->stop();  // idempotent
}

TEST(WebServerOptions, ABusyPortOrAMissingPageIsAClearError) {
  const io::Scenario scenario = test::referenceScenario();
  auto owned = std::make_unique<io::LiveChannel>(
      io::SignalSchema::of(sim::LoopModel(scenario.loop)));  // 2 MB of queues: not on the stack
  io::LiveChannel& channel = *owned;
  ServerOptions options;
  options.port = 0;
  options.root = COOPMANIP_WEB_BUILD_DIR;
  WebServer first(options, channel, scenario, json::object());
  options.port = first.port();
  try {
    WebServer second(options, channel, scenario, json::object());
    FAIL() << "two servers on one port";
  } catch (const ServerError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
  options.port = 0;
  options.root = "/nonexistent";
  EXPECT_THROW(WebServer(options, channel, scenario, json::object()), ServerError);
  options.root = COOPMANIP_WEB_BUILD_DIR;
  options.host = "no-such-host.invalid";
  EXPECT_THROW(WebServer(options, channel, scenario, json::object()), ServerError);
}

// A server with an access token, as `coopmanip run` starts it.
class WebServerAccess : public WebServerTest {
 protected:
  void SetUp() override {
    channel_ = std::make_unique<io::LiveChannel>(io::SignalSchema::of(*model_));
    ServerOptions options;
    options.port = 0;
    options.root = COOPMANIP_WEB_BUILD_DIR;
    options.token = token_;
    server_ =
        std::make_unique<WebServer>(options, *channel_, *scenario_, sceneDescription(model_->world.mj.get()));
    port_ = std::to_string(server_->port());
    own_ = "http://127.0.0.1:" + port_;
  }
  const std::string token_ = "c0ffee-0123456789abcdef";
  std::string port_, own_;
};

TEST_F(WebServerAccess, OnlyThePagesOwnOriginMayOpenTheWebSocket) {
  const int port = server_->port();
  const std::string ws = "/ws?token=" + token_;
  EXPECT_EQ(handshakeStatus(port, ws, own_), 101u);
  EXPECT_EQ(handshakeStatus(port, ws, "http://localhost:" + port_), 101u);
  EXPECT_EQ(handshakeStatus(port, ws, "HTTP://LOCALHOST:" + port_), 101u) << "origins compare without case";
  EXPECT_EQ(handshakeStatus(port, ws, "http://[::1]:" + port_), 101u);
  const std::vector<std::string> foreign_origins = {
      "http://evil.example", "https://evil.example:" + port_, "http://127.0.0.1:1" + port_,
      "http://127.0.0.1", "https://127.0.0.1:" + port_, "null", "http://localhost.evil.example:" + port_,
      "http://127.0.0.1:" + port_ + ".evil.example",
  };
  for (const std::string& foreign : foreign_origins)
    EXPECT_EQ(handshakeStatus(port, ws, foreign), 403u) << foreign;
  // A program (no Origin) with the token may; the refused ones never became pages.
  EXPECT_EQ(handshakeStatus(port, ws, ""), 101u);
  EXPECT_EQ(server_->requestsRefused(), 8u);
  io::LiveCommand command;
  EXPECT_FALSE(channel_->poll(command));
}

TEST_F(WebServerAccess, TheWebSocketAndTheLogNeedTheToken) {
  const int port = server_->port();
  EXPECT_EQ(handshakeStatus(port, "/ws", own_), 401u);
  EXPECT_EQ(handshakeStatus(port, "/ws", ""), 401u);
  EXPECT_EQ(handshakeStatus(port, "/ws?token=", own_), 401u);
  EXPECT_EQ(handshakeStatus(port, "/ws?token=c0ffee", own_), 401u) << "a prefix of the token";
  EXPECT_EQ(handshakeStatus(port, "/ws?token=" + token_ + "0", own_), 401u);
  EXPECT_EQ(handshakeStatus(port, "/ws?tokens=" + token_, own_), 401u);
  EXPECT_EQ(handshakeStatus(port, "/ws?x=1&token=" + token_, own_), 101u);
  EXPECT_EQ(handshakeStatus(port, "/ws", "", "127.0.0.1", {{http::field::authorization, "Bearer " + token_}}),
            101u);
  EXPECT_EQ(handshakeStatus(port, "/ws", "", "127.0.0.1", {{http::field::authorization, "Bearer nope"}}),
            401u);

  const fs::path log = fs::temp_directory_path() / "coopmanip-web-token-log.csv";
  std::ofstream(log) << "t,x\n0,1\n";
  channel_->setLogPath(log.string());
  const Response refused = get(port, "/api/log.csv");
  EXPECT_EQ(refused.status, 401u);
  EXPECT_NE(refused.body.find("token"), std::string::npos);
  EXPECT_EQ(refused.body.find("t,x"), std::string::npos);
  EXPECT_EQ(get(port, "/api/log.csv?token=wrong-but-long-enough").status, 401u);
  EXPECT_EQ(get(port, "/api/log.csv?token=" + token_).body, "t,x\n0,1\n");
  // The page's files are the same for everyone: it reads the token from its own address.
  EXPECT_EQ(get(port, "/").status, 200u);
  EXPECT_EQ(get(port, "/app.js").status, 200u);
}

TEST_F(WebServerAccess, OnLoopbackOtherHostNamesAreRefused) {
  // DNS rebinding: a page of evil.example whose name now resolves to 127.0.0.1 sends its own Host and Origin.
  const int port = server_->port();
  const std::string evil = "evil.example:" + port_;
  EXPECT_EQ(handshakeStatus(port, "/ws?token=" + token_, "http://" + evil, evil), 403u);
  EXPECT_EQ(get(port, "/api/log.csv?token=" + token_, http::verb::get, {{http::field::host, evil}}).status,
            403u);
  EXPECT_EQ(get(port, "/", http::verb::get, {{http::field::host, evil}}).status, 403u);
  EXPECT_EQ(get(port, "/", http::verb::get, {{http::field::host, "localhost:" + port_}}).status, 200u);
}

TEST_F(WebServerAccess, AFloodOfCommandsIsAnsweredCountedAndDropped) {
  Client flood(server_->port(), 0, "/ws?token=" + token_);
  flood.nextText("hello");
  // The loop's side: takes commands as a run does, once a cycle.
  std::atomic<bool> done{false};
  std::atomic<int> reached{0};
  std::thread loop([&] {
    io::LiveCommand command;
    while (!done) {
      while (channel_->poll(command)) ++reached;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const int sent = 10000;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < sent; ++k)
    flood.sendText(
        json({{"type", "set"}, {"path", "trajectory.amplitude"}, {"value", 0.1 + 1e-6 * k}}).dump());
  int replies = 0, dropped_replies = 0;
  for (;;) {  // every command is answered while the page reads its replies
    const json r = flood.nextText("reply");
    ++replies;
    if (r.value("dropped", false)) {
      ++dropped_replies;
      EXPECT_NE(r["error"].get<std::string>().find("too many commands: at most 20 a second"),
                std::string::npos);
    }
    if (server_->commandsDropped() + server_->commandsRejected() + reached.load() >=
            static_cast<unsigned>(sent) &&
        replies >= 1 + dropped_replies)
      break;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  done = true;
  loop.join();
  // What got through is the burst plus the rate over the flood's duration; the rest was dropped and counted.
  EXPECT_GE(reached.load(), 40);
  EXPECT_LE(reached.load(), 40 + 20 * seconds + 1) << seconds << " s";
  EXPECT_EQ(server_->commandsDropped(), static_cast<std::uint64_t>(sent - reached.load()));
  EXPECT_GT(dropped_replies, 0);
  EXPECT_EQ(flood.nextText("status")["commands_dropped"], sent - reached.load());
  // The page may go on once it keeps to the rate.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  flood.sendText(json({{"type", "pause"}, {"id", "after"}}).dump());
  json reply;
  do reply = flood.nextText("reply");  // answers to the flood still on their way come first
  while (reply.value("id", "") != "after");
  EXPECT_TRUE(reply["ok"]);
}

TEST(WebServerOptions, BeyondLoopbackTheTokenIsMandatory) {
  const io::Scenario scenario = test::referenceScenario();
  auto channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(sim::LoopModel(scenario.loop)));
  ServerOptions options;
  options.port = 0;
  options.root = COOPMANIP_WEB_BUILD_DIR;
  options.host = "0.0.0.0";
  try {
    WebServer server(options, *channel, scenario, json::object());
    FAIL() << "served beyond loopback without a token";
  } catch (const ServerError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond loopback the page needs its token"), std::string::npos)
        << e.what();
    EXPECT_FALSE(e.cannotListen());
  }
  options.host = "127.0.0.1";
  options.token = "short";
  try {
    WebServer server(options, *channel, scenario, json::object());
    FAIL() << "took a 5-character token";
  } catch (const ServerError& e) {
    EXPECT_EQ(std::string(e.what()), "--token: expected 16 to 128 characters, got 5");
  }
  EXPECT_NE(tokenProblem("sixteen-or-more/?&"), "");
  EXPECT_EQ(tokenProblem("Sixteen_or.more~-"), "");
  const std::string a = newToken(), b = newToken();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(tokenProblem(a), "");
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace coopmanip::web
