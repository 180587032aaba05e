#pragma once
// The HTTP side of `ama-ground serve` (cpp-httplib): the page and its script and style, embedded
// in the binary; GET /api/state (the FleetView as JSON); POST /api/deploy, /api/update and
// /api/command, which run the same code as `ama-ground deploy`, `update` and `command`
// (station_actions.hpp, handed in as Actions). A bad request gets HTTP 4xx with {"error": reason}.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/result.hpp"
#include "live_view.hpp"

namespace ama::live {

/// What a station command printed and its exit status (station_actions.hpp).
struct ActionResult {
  int status = 0;
  std::string report;  ///< its standard output
  std::string notes;   ///< its diagnostics and progress
};
/// Runs a station command with its arguments (as after `ama-ground NAME`). Usage errors throw
/// cli::UsageError; any other exception is a failure with its reason.
using Action = std::function<ActionResult(const std::vector<std::string>& argv)>;

struct Actions {
  Action deploy, update, command;
};

struct ServerOptions {
  std::uint32_t domain = 0;
  std::string signing_key;  ///< --signing-key of the commands (empty: theirs, $AMA_SIGNING_KEY)
  std::string cache;        ///< --cache of deploy / update (empty: their default)
  double timeout_s = 20;    ///< --timeout of deploy / update (commands: half of it)
};

/// The HTTP status of a station command's exit status: 0 200, 1 422 (model, synthesis, file),
/// 3 409 (rejected by the vehicle), 4 504 (no answer), else 500.
[[nodiscard]] int http_status_of(int exit_status);

class LiveServer {
 public:
  LiveServer(FleetView& view, Actions actions, ServerOptions options);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// Binds `address`:`port` (0: any free port): the port, or why not (e.g. the port in use).
  Result<int> bind(const std::string& address, int port);
  /// Serves until stop() (call bind first); at once when stop() came first.
  void run();
  void stop();

  /// Handles one POST body for `action` (deploy, update, command): the HTTP status and the JSON
  /// answer. Exposed for the server's routes and for tests.
  std::pair<int, nlohmann::json> handle(const std::string& action, const std::string& body);

 private:
  struct Http;
  FleetView& view_;
  Actions actions_;
  ServerOptions options_;
  std::unique_ptr<Http> http_;
  std::mutex busy_;  ///< one operator action at a time
  std::atomic<bool> running_{false}, stopping_{false};
};

}  // namespace ama::live
