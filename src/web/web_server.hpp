#pragma once

// The live page's server: HTTP for the page's files and the run's CSV, a WebSocket at /ws for frames, status
// and commands. Boost.Beast on one thread of its own; the simulation loop only meets it through a
// io::LiveChannel. Every page gets the scene and the recent history when it connects, then frames at
// `frame_rate` (wall time). A page that cannot keep up loses frames (counted per page), never the loop.
//
// Access (docs/live_page.md, "Security"): a WebSocket handshake from a browser page of another origin is
// refused (403), so web sites open in the user's browser cannot drive the run; with a token set, /ws and
// /api/log.csv need it (?token=... or "Authorization: Bearer ..."; 401 without); on a loopback address,
// requests whose Host is not a loopback name are refused (403: DNS rebinding). Each page's commands are
// rate-limited.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "io/live_channel.hpp"
#include "io/scenario.hpp"

namespace coopmanip::web {

class ServerError : public std::runtime_error {
 public:
  explicit ServerError(const std::string& what, bool cannot_listen = false)
      : std::runtime_error(what), cannot_listen_(cannot_listen) {}
  /// True when the address or port could not be listened on (another --port may do).
  bool cannotListen() const { return cannot_listen_; }

 private:
  bool cannot_listen_;
};

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8000;                  // 0: any free port (see WebServer::port())
  std::string root;                 // the built web folder: the only files served
  double frame_rate = 60.0;         // Hz of wall time
  std::size_t max_command = 4096;   // bytes: longer messages are answered with an error
  std::size_t max_message = 65536;  // bytes: longer ones close the connection (WebSocket code 1009)
  std::size_t max_queued = 8;       // frames waiting per page before new ones are dropped
  double history = 120.0;           // s of sim time of samples kept for pages that connect later
  std::string token;                // needed for /ws and /api/log.csv; empty: none (loopback only)
  double command_rate = 20.0;       // commands a second a page may send on average...
  double command_burst = 40.0;      // ...and this many at once; more are answered, counted and dropped
};

/// A new access token: 32 hex digits (128 bits) from the system's random source.
std::string newToken();

/// Empty if `token` may be used as an access token (16 to 128 characters, letters, digits and - . _ ~, so it
/// stands in a URL as it is); else what is wrong with it.
std::string tokenProblem(const std::string& token);

class WebServer {
 public:
  /// Listens and starts the server's thread. `scenario` is the run's (the server keeps a copy to check
  /// commands against and to show the current settings); `scene` is sceneDescription() of the world.
  /// Throws ServerError when it cannot listen (naming the host, port and why), or when the options leave a
  /// server beyond loopback without a token or carry a token that tokenProblem() refuses.
  WebServer(const ServerOptions& options, io::LiveChannel& channel, const io::Scenario& scenario,
            nlohmann::json scene);
  ~WebServer();  // stop()
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// The port listened on (the free one picked for port 0).
  int port() const;
  /// True when the address is a loopback one.
  bool loopback() const;
  /// Sends the last frames, closes every page (going away) and joins the thread. Idempotent.
  void stop();

  std::size_t clients() const;
  std::uint64_t framesDropped() const;  // by slow pages, all pages together
  std::uint64_t commandsRejected() const;
  std::uint64_t commandsDropped() const;  // over a page's rate limit, all pages together
  std::uint64_t requestsRefused() const;  // handshakes and requests refused for their origin, host or token

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// The content type for a file name, by its extension ("application/octet-stream" when unknown).
const char* mimeType(const std::string& path);

}  // namespace coopmanip::web
