#include "web/web_server.hpp"

#include "io/live_command.hpp"

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "io/input_error.hpp"
#include "io/log_hdf5.hpp"
#include "io/live_setting.hpp"

namespace coopmanip::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using nlohmann::json;

const char* mimeType(const std::string& path) {
  static const std::pair<const char*, const char*> types[] = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".csv", "text/csv; charset=utf-8"},
      {".wasm", "application/wasm"},
  };
  const std::string ext = fs::path(path).extension().string();
  for (const auto& [e, type] : types)
    if (ext == e) return type;
  return "application/octet-stream";
}

std::string newToken() {
  std::random_device random;  // the system's random source (/dev/urandom)
  std::string token;
  static const char* hex = "0123456789abcdef";
  for (int k = 0; k < 4; ++k)
    for (std::uint32_t word = random(), b = 0; b < 8; ++b, word >>= 4) token += hex[word & 0xf];
  return token;
}

std::string tokenProblem(const std::string& token) {
  if (token.size() < 16 || token.size() > 128)
    return "expected 16 to 128 characters, got " + std::to_string(token.size());
  for (const char c : token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.' && c != '_' && c != '~')
      return "expected letters, digits and - . _ ~ only (it goes into the page's address as it is)";
  return {};
}

namespace {

class WsSession;

// The path of a request target, without its query.
std::string_view targetPath(std::string_view target) { return target.substr(0, target.find_first_of("?#")); }

// The value of `name` in a target's query string (empty when it is not there).
std::string_view queryValue(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view query = target.substr(
      q + 1, target.find('#') == std::string_view::npos ? std::string_view::npos : target.find('#') - q - 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view part = query.substr(0, amp);
    if (part.size() > name.size() && part.substr(0, name.size()) == name && part[name.size()] == '=')
      return part.substr(name.size() + 1);
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

// Equal strings, in a time that does not tell how much of a guess was right.
bool sameSecret(std::string_view given, std::string_view secret) {
  unsigned char diff = given.size() == secret.size() ? 0 : 1;
  for (std::size_t k = 0; k < secret.size(); ++k)
    diff |= static_cast<unsigned char>(secret[k] ^ (k < given.size() ? given[k] : 0));
  return diff == 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// The host name of a Host header ("127.0.0.1:8000" -> "127.0.0.1", "[::1]:8000" -> "[::1]"), lower case.
std::string hostName(std::string_view host) {
  if (!host.empty() && host.front() == '[') return lower(host.substr(0, host.find(']') + 1));
  return lower(host.substr(0, host.find(':')));
}

// One outgoing message, shared by every page it goes to.
struct Outgoing {
  std::shared_ptr<const std::string> bytes;
  bool binary = false;
  bool droppable = false;  // frames may be dropped for a slow page; replies and status never
};

std::shared_ptr<const std::string> text(const json& j) {
  return std::make_shared<const std::string>(j.dump());
}

// The settings a page shows in its controls, from the server's copy of the scenario.
json settingsOf(const io::Scenario& s, double slowdown) {
  const control::TrajectoryConfig& tr = s.setpoint.trajectory;
  const auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json moments = json::array();
  for (int k = 0; k < s.setpoint.internal_moments.size(); ++k)
    moments.push_back(s.setpoint.internal_moments[k]);
  // One value for every member is a number, as it was set; one per member a list.
  const auto& t = s.setpoint.internal_tensions;
  json tension = t.size() == 1 ? json(t[0]) : json(std::vector<double>(t.data(), t.data() + t.size()));
  return {{"trajectory.type", std::string(control::trajectoryName(tr.type))},
          {"trajectory.amplitude", tr.amplitude},
          {"trajectory.period", tr.period},
          {"trajectory.center", v3(tr.center)},
          {"trajectory.target", v3(tr.target)},
          {"controller.internal_tension", tension},
          {"controller.internal_moments", moments},
          {"run.slowdown", slowdown}};
}

}  // namespace

struct WebServer::Impl {
  Impl(const ServerOptions& o, io::LiveChannel& c, const io::Scenario& s, json sc)
      : options(o), channel(c), scenario(s), scene(std::move(sc)), acceptor(io), timer(io) {}

  ServerOptions options;
  io::LiveChannel& channel;
  io::Scenario scenario;  // kept in step with the loop's by applying the same checked settings
  json scene;
  fs::path root;

  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};  // until stop()
  tcp::acceptor acceptor;
  asio::steady_timer timer;
  std::thread thread;
  bool loopback = true;
  int port = 0;
  std::atomic<bool> stopped{false};

  std::set<std::shared_ptr<WsSession>> sessions;
  std::atomic<std::size_t> session_count{0};
  std::atomic<std::uint64_t> dropped{0}, rejected{0}, commands_dropped{0}, refused{0};
  std::set<std::string> hosts;    // on loopback: the host names a request may name in its Host header
  std::set<std::string> origins;  // the page's own origins ("http://127.0.0.1:8000", ...)

  // Samples of the current segment, for pages that connect later, row after row of the live schema's width;
  // the latest poses.
  const std::size_t width = channel.schema().width();
  std::deque<double> history;
  std::vector<double> fresh;
  io::LiveFrame latest;
  bool have_latest = false;
  std::uint32_t segment = 0;
  std::chrono::steady_clock::time_point next_status{};

  void accept();
  void tick();
  void drain();
  std::shared_ptr<const std::string> frameBytes(const std::vector<double>& rows) const;
  json status(const WsSession& s) const;
  void broadcast(const Outgoing& out);
  void join(const std::shared_ptr<WsSession>& s);
  void leave(const std::shared_ptr<WsSession>& s);
  json command(const std::string& message);
  http::message_generator respond(http::request<http::string_body>&& req);
  // Why a request may not have what it asks (with the status to answer), or ok.
  http::status refusal(const http::request<http::string_body>& req, bool upgrade, std::string& why) const;
};

namespace {

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, WebServer::Impl& server)
      : ws_(std::move(socket)),
        server_(server),
        allowance_(server.options.command_burst),
        refilled_(std::chrono::steady_clock::now()) {}

  void run(http::request<http::string_body> req) {
    // A bounded send buffer: a page that stops reading backs up into our frame queue (where frames are
    // dropped and counted) after ~256 KB instead of several MB of kernel buffer.
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(asio::socket_base::send_buffer_size(128 * 1024),
                                                     ignored);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_.options.max_message);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->server_.join(self);
      self->read();
    });
  }

  void send(const Outgoing& out) {
    if (closing_) return;
    if (out.droppable && queued_frames_ >= server_.options.max_queued) {
      ++dropped_;
      server_.dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (out.droppable) ++queued_frames_;
    queue_.push_back(out);
    if (!writing_) write();
  }

  void close() {
    if (closing_) return;
    closing_ = true;
    if (writing_) return;  // closes once what is queued is written
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
  }

  // Closes the connection without a handshake (for pages that did not answer the close).
  void kill() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t commandsDropped() const { return commands_dropped_; }

 private:
  // Token bucket: command_rate a second, command_burst at once.
  bool allowCommand() {
    const auto now = std::chrono::steady_clock::now();
    allowance_ = std::min(
        server_.options.command_burst,
        allowance_ + server_.options.command_rate * std::chrono::duration<double>(now - refilled_).count());
    refilled_ = now;
    if (allowance_ < 1.0) return false;
    allowance_ -= 1.0;
    return true;
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {  // closed, failed, or longer than max_message (Beast then closes with 1009)
        self->server_.leave(self);
        return;
      }
      json reply;
      if (!self->allowCommand()) {
        // A flood: dropped unread and counted; answered while this page reads its replies (a page that only
        // sends would otherwise queue them without bound).
        ++self->commands_dropped_;
        self->server_.commands_dropped.fetch_add(1, std::memory_order_relaxed);
        self->buffer_.consume(self->buffer_.size());
        if (self->queue_.size() < 2 * self->server_.options.max_queued) {
          char limit[32];
          std::snprintf(limit, sizeof limit, "%g", self->server_.options.command_rate);
          self->send({text({{"type", "reply"},
                            {"ok", false},
                            {"dropped", true},
                            {"error", std::string("too many commands: at most ") + limit +
                                          " a second; this one was dropped"}}),
                      false, false});
        }
        self->read();
        return;
      }
      if (!self->ws_.got_text()) {
        reply = {{"type", "reply"}, {"ok", false}, {"error", "expected a JSON text message, got binary"}};
      } else if (self->buffer_.size() > self->server_.options.max_command) {
        reply = {{"type", "reply"},
                 {"ok", false},
                 {"error", "message too big: " + std::to_string(self->buffer_.size()) + " bytes (at most " +
                               std::to_string(self->server_.options.max_command) + ")"}};
      } else {
        reply = self->server_.command(beast::buffers_to_string(self->buffer_.data()));
      }
      if (!reply.value("ok", false)) self->server_.rejected.fetch_add(1, std::memory_order_relaxed);
      self->buffer_.consume(self->buffer_.size());
      self->send({text(reply), false, false});
      self->read();
    });
  }

  void write() {
    writing_ = true;
    const Outgoing& out = queue_.front();
    ws_.binary(out.binary);
    ws_.async_write(asio::buffer(*out.bytes), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (self->queue_.front().droppable) --self->queued_frames_;
      self->queue_.pop_front();
      if (ec) {
        self->writing_ = false;
        self->server_.leave(self);
        return;
      }
      if (!self->queue_.empty()) {
        self->write();
        return;
      }
      self->writing_ = false;
      if (self->closing_)
        self->ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) {});
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  std::size_t queued_frames_ = 0;
  bool writing_ = false, closing_ = false;
  std::uint64_t dropped_ = 0, commands_dropped_ = 0;
  double allowance_;  // commands this page may send now
  std::chrono::steady_clock::time_point refilled_;
};

http::response<http::string_body> plain(http::status status, const std::string& body, unsigned version) {
  http::response<http::string_body> res{status, version};
  res.set(http::field::content_type, "text/plain; charset=utf-8");
  res.set(http::field::cache_control, "no-store");
  res.body() = body + "\n";
  res.prepare_payload();
  return res;
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, WebServer::Impl& server) : stream_(std::move(socket)), server_(server) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(8192);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
          if (ec) {  // end of stream, timeout, or a request we cannot parse: close
            beast::error_code ignored;
            self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
            return;
          }
          http::request<http::string_body> req = self->parser_->release();
          const std::string_view target(req.target().data(), req.target().size());
          const bool upgrade = websocket::is_upgrade(req) && targetPath(target) == "/ws";
          std::string why;
          if (const http::status refused = self->server_.refusal(req, upgrade, why);
              refused != http::status::ok) {
            self->server_.refused.fetch_add(1, std::memory_order_relaxed);
            beast::async_write(self->stream_, http::message_generator(plain(refused, why, req.version())),
                               [self](beast::error_code, std::size_t) {
                                 beast::error_code ignored;
                                 self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                               });
            return;
          }
          if (upgrade) {
            self->stream_.expires_never();  // the WebSocket keeps its own timeouts
            std::make_shared<WsSession>(self->stream_.release_socket(), self->server_)->run(std::move(req));
            return;
          }
          const bool keep_alive = req.keep_alive();
          beast::async_write(self->stream_, self->server_.respond(std::move(req)),
                             [self, keep_alive](beast::error_code ec, std::size_t) {
                               if (!ec && keep_alive)
                                 self->read();
                               else {
                                 beast::error_code ignored;
                                 self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                               }
                             });
        });
  }

 private:
  beast::tcp_stream stream_;
  WebServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

// The file under root that a URL path names, or empty: no "..", no backslashes or NULs, no percent escapes
// (nothing served needs them), and the resolved file must be a regular file inside root (symlinks included).
fs::path resolve(const fs::path& root, std::string_view target) {
  const auto q = target.find_first_of("?#");
  std::string path(target.substr(0, q));
  if (path.empty() || path[0] != '/') return {};
  if (path.find_first_of("\\%") != std::string::npos || path.find('\0') != std::string::npos) return {};
  if (path.back() == '/') path += "index.html";
  fs::path rel = fs::path(path.substr(1)).lexically_normal();
  for (const auto& part : rel)
    if (part == "..") return {};
  std::error_code ec;
  const fs::path file = fs::weakly_canonical(root / rel, ec);
  if (ec) return {};
  const auto [end, _] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
  if (end != root.end() || !fs::is_regular_file(file, ec)) return {};
  return file;
}

}  // namespace

http::status WebServer::Impl::refusal(const http::request<http::string_body>& req, bool upgrade,
                                      std::string& why) const {
  const std::string_view target(req.target().data(), req.target().size());
  const std::string host(req[http::field::host]);
  // On loopback only loopback names: a page of another site whose name was made to resolve to 127.0.0.1 (DNS
  // rebinding) sends its own name here.
  if (loopback && !hosts.count(hostName(host))) {
    why = "Host '" + host + "' is not this server's (open http://127.0.0.1:" + std::to_string(port) + "/)";
    return http::status::forbidden;
  }
  if (upgrade) {
    // Browsers name the page that opens a WebSocket; only the page served here may. Beyond loopback the page
    // is reached under whatever address the user typed, which the Host header says (the token is mandatory
    // there).
    const std::string origin = lower(std::string(req[http::field::origin]));
    if (!origin.empty() && !origins.count(origin) && (loopback || origin != "http://" + lower(host))) {
      why = "Origin '" + origin + "' is not this page's: only the page served here may open /ws";
      return http::status::forbidden;
    }
  }
  if (!options.token.empty() && (upgrade || targetPath(target) == "/api/log.csv")) {
    std::string_view given = queryValue(target, "token");
    const std::string_view auth(req[http::field::authorization].data(),
                                req[http::field::authorization].size());
    if (given.empty() && auth.substr(0, 7) == "Bearer ") given = auth.substr(7);
    if (!sameSecret(given, options.token)) {
      why = given.empty() ? "a token is needed: open the address coopmanip run printed (.../?token=...)"
                          : "wrong token: open the address coopmanip run printed (.../?token=...)";
      return http::status::unauthorized;
    }
  }
  return http::status::ok;
}

http::message_generator WebServer::Impl::respond(http::request<http::string_body>&& req) {
  const unsigned version = req.version();
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    auto res = plain(http::status::method_not_allowed, "only GET and HEAD", version);
    res.set(http::field::allow, "GET, HEAD");
    return res;
  }
  const std::string_view target(req.target().data(), req.target().size());
  if (targetPath(target) == "/ws")
    return plain(http::status::bad_request, "/ws takes a WebSocket upgrade", version);
  if (targetPath(target) == "/api/log.csv") {
    // The run's log so far as CSV, whatever its format: up to its last whole row (the loop's writer thread may
    // be mid-row), or an HDF5 log's rows written so far.
    std::string body;
    if (io::isHdf5File(channel.logPath())) {
      try {
        body = io::csvText(io::readLog(channel.logPath()));
      } catch (const io::InputError&) {
        return plain(http::status::not_found, "no log yet", version);
      }
    } else {
      std::ifstream file(channel.logPath(), std::ios::binary);
      body.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
      if (!file.good() && !file.eof()) return plain(http::status::not_found, "no log yet", version);
      body.resize(body.rfind('\n') == std::string::npos ? 0 : body.rfind('\n') + 1);
    }
    http::response<http::string_body> res{http::status::ok, version};
    res.set(http::field::content_type, "text/csv; charset=utf-8");
    res.set(http::field::content_disposition, "attachment; filename=\"" + scenario.name + "-log.csv\"");
    res.set(http::field::cache_control, "no-store");
    res.body() = req.method() == http::verb::head ? std::string() : std::move(body);
    res.prepare_payload();
    return res;
  }
  const fs::path file = resolve(root, target);
  if (file.empty()) return plain(http::status::not_found, "not found", version);
  http::file_body::value_type body;
  beast::error_code ec;
  body.open(file.c_str(), beast::file_mode::scan, ec);
  if (ec) return plain(http::status::not_found, "not found", version);
  const auto size = body.size();
  if (req.method() == http::verb::head) {
    http::response<http::empty_body> res{http::status::ok, version};
    res.set(http::field::content_type, mimeType(file.string()));
    res.content_length(size);
    return res;
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, version)};
  res.set(http::field::content_type, mimeType(file.string()));
  res.set(http::field::cache_control, "no-cache");
  res.content_length(size);
  return res;
}

json WebServer::Impl::command(const std::string& message) {
  io::PageCommand read = io::readPageCommand(message, scenario);
  json reply = {{"type", "reply"}, {"ok", false}};
  if (!read.id.is_null()) reply["id"] = read.id;
  if (!read.error.empty()) {
    reply["error"] = read.error;
    return reply;
  }
  const io::LiveCommand& cmd = read.command;
  if (!channel.send(cmd)) {
    reply["error"] = "the simulation has not taken the last commands yet; try again";
    return reply;
  }
  reply["ok"] = true;
  if (cmd.kind != io::LiveCommand::Kind::kSet && cmd.kind != io::LiveCommand::Kind::kSlowdown) return reply;
  if (read.next) scenario = std::move(*read.next);
  // Every page shows the new settings, not only the one that changed them.
  const double slowdown = cmd.kind == io::LiveCommand::Kind::kSlowdown ? cmd.number : channel.slowdown.load();
  broadcast({text({{"type", "settings"}, {"settings", settingsOf(scenario, slowdown)}}), false, false});
  return reply;
}

void WebServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (!acceptor.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(std::move(socket), *this)->read();
    accept();
  });
}

void WebServer::Impl::drain() {
  io::LiveFrame frame;
  while (channel.take(frame)) {
    if (frame.segment != segment) {  // a reset: the page clears its plots
      segment = frame.segment;
      history.clear();
      fresh.clear();
      broadcast({text({{"type", "reset"}, {"segment", segment}}), false, false});
    }
    fresh.insert(fresh.end(), frame.sample.begin(), frame.sample.begin() + width);
    latest = frame;
    have_latest = true;
  }
}

// Binary frame, little-endian doubles: [n_rows, n_columns, rows..., n_bodies, 7 per body, n_grasps, 18 per
// grasp]. The page reads it as one Float64Array, the columns named by the hello message.
std::shared_ptr<const std::string> WebServer::Impl::frameBytes(const std::vector<double>& rows) const {
  const int grasps = channel.arms();
  std::vector<double> v;
  v.reserve(4 + rows.size() + 7 * latest.bodies + 18 * grasps);
  v.push_back(static_cast<double>(rows.size() / width));
  v.push_back(static_cast<double>(width));
  v.insert(v.end(), rows.begin(), rows.end());
  v.push_back(latest.bodies);
  v.insert(v.end(), latest.poses.begin(), latest.poses.begin() + 7 * latest.bodies);
  v.push_back(grasps);
  v.insert(v.end(), latest.grasps.begin(), latest.grasps.begin() + 18 * grasps);
  return std::make_shared<const std::string>(reinterpret_cast<const char*>(v.data()),
                                             v.size() * sizeof(double));
}

json WebServer::Impl::status(const WsSession& s) const {
  const std::string safety = channel.safety();
  const int mode = channel.mode.load();
  return {{"type", "status"},
          {"t", channel.sim_time.load()},
          {"realtime_factor", channel.realtime_factor.load()},
          {"mode", std::string(control::modeName(static_cast<control::Mode>(mode)))},
          {"paused", channel.paused.load()},
          {"finished", channel.finished.load()},
          {"slowdown", channel.slowdown.load()},
          {"safety", safety.empty() ? json(nullptr) : json(safety)},
          {"dropped", s.dropped()},
          {"dropped_by_loop", channel.frames_dropped.load()},
          {"commands_dropped", s.commandsDropped()},
          {"pages", sessions.size()}};
}

void WebServer::Impl::tick() {
  drain();
  // Settings the loop applied, from this page or elsewhere (Redis input keys): every page shows them.
  if (const std::vector<std::string> applied = channel.takeApplied(); !applied.empty()) {
    for (const std::string& a : applied) {
      try {
        io::applySetting(scenario, a, "live");
      } catch (const io::InputError&) {  // the loop applied it, so it is valid; never stop serving over it
      }
    }
    broadcast({text({{"type", "settings"}, {"settings", settingsOf(scenario, channel.slowdown.load())}}),
               false, false});
  }
  if (!fresh.empty() && have_latest) {
    broadcast({frameBytes(fresh), true, true});
    history.insert(history.end(), fresh.begin(), fresh.end());
    fresh.clear();
    const double t_end = history[history.size() - width];
    while (!history.empty() && history.front() < t_end - options.history)
      history.erase(history.begin(), history.begin() + static_cast<std::ptrdiff_t>(width));
  }
  const auto now = std::chrono::steady_clock::now();
  if (now >= next_status) {
    next_status = now + std::chrono::milliseconds(250);
    for (const auto& s : sessions) s->send({text(status(*s)), false, false});
  }
  if (stopped) return;
  timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / options.frame_rate)));
  timer.async_wait([this](beast::error_code ec) {
    if (!ec) tick();
  });
}

void WebServer::Impl::broadcast(const Outgoing& out) {
  for (const auto& s : sessions) s->send(out);
}

void WebServer::Impl::join(const std::shared_ptr<WsSession>& s) {
  if (stopped) {
    s->close();
    return;
  }
  sessions.insert(s);
  session_count = sessions.size();
  json live = json::array();
  for (const std::string& path : io::livePaths())
    for (const io::ScenarioField& f : io::scenarioFields())
      if (f.path == path) live.push_back({{"path", f.path}, {"expected", f.expected}});
  live.push_back({{"path", "run.slowdown"}, {"expected", "a number from 0.01 to 1000"}});
  const io::SignalSchema& schema = channel.schema();
  json signals = json::array();
  for (const io::Signal& g : schema.signals())
    signals.push_back({{"name", g.name},
                       {"unit", g.unit},
                       {"index", g.index},
                       {"columns", g.columns},
                       {"labels", g.labels}});
  json modes = json::array();  // the mode column's values 0, 1, 2 by name
  for (control::Mode m : control::kModes) modes.push_back(std::string(control::modeName(m)));
  json phases = json::array();  // a pick and place's phase column's values by name
  for (control::TaskPhase p : control::kTaskPhases) phases.push_back(std::string(control::taskPhaseName(p)));
  json members = json::array();
  for (const auto& [a, b] : schema.memberPairs())
    members.push_back({a + 1, b + 1});  // 1-based, as summary.json
  const json hello = {{"type", "hello"},
                      {"scenario", scenario.name},
                      {"grasp", std::string(sim::graspTypeName(scenario.loop.world.grasp))},
                      {"duration", scenario.duration},
                      {"columns", schema.columns()},
                      {"signals", signals},
                      {"arms", schema.armNames()},
                      {"members", members},
                      {"internal_forces",
                       std::string(control::internalForceModeName(scenario.loop.gains.internal_forces))},
                      {"friction_margin", scenario.loop.gains.optimiser.margin},
                      {"modes", modes},
                      {"phases", phases},
                      {"scene", scene},
                      {"settings", settingsOf(scenario, channel.slowdown.load())},
                      {"live", live},
                      {"segment", segment}};
  s->send({text(hello), false, false});
  if (have_latest) {
    s->send({frameBytes(std::vector<double>(history.begin(), history.end())), true, false});
  }
  s->send({text(status(*s)), false, false});
}

void WebServer::Impl::leave(const std::shared_ptr<WsSession>& s) {
  sessions.erase(s);
  session_count = sessions.size();
}

WebServer::WebServer(const ServerOptions& options, io::LiveChannel& channel, const io::Scenario& scenario,
                     json scene)
    : impl_(std::make_shared<Impl>(options, channel, scenario, std::move(scene))) {
  Impl& s = *impl_;
  std::error_code fec;
  s.root = fs::weakly_canonical(options.root, fec);
  if (fec || !fs::is_regular_file(s.root / "index.html", fec))
    throw ServerError("the web folder " + options.root + " has no index.html (was the page built?)");
  if (!options.token.empty())
    if (const std::string problem = tokenProblem(options.token); !problem.empty())
      throw ServerError("--token: " + problem);
  if (!(options.command_rate > 0.0) || !(options.command_burst >= 1.0))
    throw ServerError("the command rate must be positive and the burst at least 1");
  beast::error_code ec;
  tcp::resolver resolver(s.io);
  const auto results = resolver.resolve(options.host, std::to_string(options.port), ec);
  if (ec || results.empty())
    throw ServerError("--host: cannot resolve '" + options.host + "': " + ec.message());
  const tcp::endpoint endpoint = *results.begin();
  const auto where = options.host + ":" + std::to_string(options.port);
  if (!endpoint.address().is_loopback() && options.token.empty())
    throw ServerError(
        "--host " + options.host +
        " is not a loopback address: beyond loopback the page needs its token (drop --no-token)");
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw ServerError("cannot listen on " + where + ": " + ec.message(), true);
  s.port = s.acceptor.local_endpoint().port();
  s.loopback = endpoint.address().is_loopback();
  const std::string host = endpoint.address().is_v6() ? "[" + lower(options.host) + "]" : lower(options.host);
  s.hosts = {"localhost", "127.0.0.1", "[::1]", lower(options.host), host};
  for (const std::string& h : s.hosts) s.origins.insert("http://" + h + ":" + std::to_string(s.port));
  s.accept();
  s.tick();
  s.thread = std::thread([&s] { s.io.run(); });
}

WebServer::~WebServer() { stop(); }

void WebServer::stop() {
  Impl& s = *impl_;
  if (s.stopped.exchange(true)) return;
  // On the server's thread: the last frames, then close the acceptor and every page.
  std::promise<void> closed;
  asio::post(s.io, [&s, &closed] {
    s.tick();
    beast::error_code ec;
    s.acceptor.close(ec);
    s.timer.cancel();
    for (const auto& session : s.sessions) session->close();
    closed.set_value();
  });
  closed.get_future().wait();
  // Pages answer the close within milliseconds; one that has not after a second is cut off.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (s.session_count.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::promise<void> killed;
  asio::post(s.io, [&s, &killed] {
    for (const auto& session : s.sessions) session->kill();
    killed.set_value();
  });
  killed.get_future().wait();
  s.work.reset();
  s.io.stop();
  if (s.thread.joinable()) s.thread.join();
  s.sessions.clear();
  s.session_count = 0;
}

int WebServer::port() const { return impl_->port; }
bool WebServer::loopback() const { return impl_->loopback; }
std::size_t WebServer::clients() const { return impl_->session_count.load(); }
std::uint64_t WebServer::framesDropped() const { return impl_->dropped.load(); }
std::uint64_t WebServer::commandsRejected() const { return impl_->rejected.load(); }
std::uint64_t WebServer::commandsDropped() const { return impl_->commands_dropped.load(); }
std::uint64_t WebServer::requestsRefused() const { return impl_->refused.load(); }

}  // namespace coopmanip::web
