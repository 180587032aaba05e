#include "live_server.hpp"

#include <httplib.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <stdexcept>
#include <thread>

#include "ama/common/cli.hpp"
#include "ama/wire/topics.hpp"
#include "live_assets.hpp"

namespace ama::live {
namespace {

/// A request the server refuses: HTTP `status` with the reason.
struct Refusal : std::runtime_error {
  Refusal(int s, const std::string& why) : std::runtime_error(why), status(s) {}
  int status;
};

// The string field `key` of `body` ($.key in the reasons), or nullopt when it is absent.
std::optional<std::string> text_field(const nlohmann::json& body, const std::string& key, bool required) {
  const auto it = body.find(key);
  if (it == body.end()) {
    if (required) throw Refusal(400, "missing field $." + key);
    return std::nullopt;
  }
  if (!it->is_string()) throw Refusal(400, "$." + key + " must be a string");
  if (it->get<std::string>().empty()) throw Refusal(400, "$." + key + " must not be empty");
  return it->get<std::string>();
}

void only_fields(const nlohmann::json& body, const std::set<std::string>& known) {
  for (const auto& [key, value] : body.items())
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Refusal(400, "unknown field $." + key + " (known: " + list + ")");
    }
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

}  // namespace

int http_status_of(int exit_status) {
  switch (exit_status) {
    case 0:
      return 200;
    case 1:
      return 422;
    case 3:
      return 409;
    case 4:
      return 504;
    default:
      return 500;
  }
}

struct LiveServer::Http {
  httplib::Server server;
};

LiveServer::LiveServer(FleetView& view, Actions actions, ServerOptions options)
    : view_(view), actions_(std::move(actions)), options_(std::move(options)), http_(std::make_unique<Http>()) {
  auto& s = http_->server;
  auto asset = [&s](const char* path, std::string_view content, const char* type) {
    s.Get(path, [content, type](const httplib::Request&, httplib::Response& res) {
      res.set_content(content.data(), content.size(), type);
      res.set_header("Cache-Control", "no-store");
    });
  };
  asset("/", assets::kIndexHtml, "text/html; charset=utf-8");
  asset("/app.js", assets::kAppJs, "text/javascript; charset=utf-8");
  asset("/style.css", assets::kStyleCss, "text/css; charset=utf-8");
  s.Get("/api/state", [this](const httplib::Request& req, httplib::Response& res) {
    std::size_t entries = 400;
    if (req.has_param("log")) {
      try {
        entries = std::stoul(req.get_param_value("log"));
      } catch (const std::exception&) {
        res.status = 400;
        res.set_content(nlohmann::json{{"error", "log must be a count of entries"}}.dump(), "application/json");
        return;
      }
    }
    res.set_content(view_.state(entries).dump(), "application/json");
    res.set_header("Cache-Control", "no-store");
  });
  for (const char* action : {"deploy", "update", "command"})
    s.Post(std::string("/api/") + action, [this, action](const httplib::Request& req, httplib::Response& res) {
      auto [status, answer] = handle(action, req.body);
      res.status = status;
      res.set_content(answer.dump(), "application/json");
    });
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 404 ? "no such page or endpoint: " + req.method + " " + req.path
                                              : "request refused (HTTP " + std::to_string(res.status) + ")";
    res.set_content(nlohmann::json{{"error", why}}.dump(), "application/json");
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string why = "internal error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      why = e.what();
    } catch (...) {
    }
    res.status = 500;
    res.set_content(nlohmann::json{{"error", why}}.dump(), "application/json");
  });
  s.set_payload_max_length(1 << 20);
  // SO_REUSEADDR alone (httplib's default adds SO_REUSEPORT, with which a second server would share
  // a port in use instead of being refused).
  s.set_socket_options([](socket_t sock) {
    const int yes = 1;
    (void)::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
}

LiveServer::~LiveServer() { stop(); }

Result<int> LiveServer::bind(const std::string& address, int port) {
  auto& s = http_->server;
  if (port == 0) {
    const int p = s.bind_to_any_port(address);
    if (p <= 0) return Failure{"cannot listen on " + address + ": " + std::strerror(errno)};
    return p;
  }
  if (!s.bind_to_port(address, port)) {
    const int e = errno;
    if (e == EADDRINUSE) return Failure{"port " + std::to_string(port) + " on " + address + " is in use"};
    return Failure{"cannot listen on " + address + ":" + std::to_string(port) + ": " +
                   (e != 0 ? std::strerror(e) : "bad address or port")};
  }
  return port;
}

void LiveServer::run() {
  running_.store(true);
  if (!stopping_.load()) http_->server.listen_after_bind();
  running_.store(false);
}

void LiveServer::stop() {
  // A stop may come before run() listens: it then does not listen, or is stopped once it does.
  stopping_.store(true);
  while (running_.load()) {
    if (http_->server.is_running()) http_->server.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

std::pair<int, nlohmann::json> LiveServer::handle(const std::string& action, const std::string& body_text) {
  std::string vehicle;
  bool noted = false;  // the operator's action is in the vehicle's log: so is its outcome
  try {
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(body_text);
    } catch (const nlohmann::json::parse_error& e) {
      throw Refusal(400, std::string("the request is not JSON: ") + e.what());
    }
    if (!body.is_object()) throw Refusal(400, "the request must be a JSON object");
    vehicle = *text_field(body, "vehicle", true);
    if (!wire::valid_vehicle_id(vehicle))
      throw Refusal(400, "$.vehicle '" + vehicle + "' is no vehicle id (1 to 64 of A-Z a-z 0-9 _ -)");

    std::vector<std::string> argv;
    Action* run = nullptr;
    std::string what;          // for the log: "deploy Patrol", "command rtl"
    std::string mission_name;  // the mission the vehicle flies after a deploy
    std::optional<KnownMission> adhoc;
    if (action == "command") {
      only_fields(body, {"vehicle", "command", "argument"});
      const auto kind = *text_field(body, "command", true);
      argv = {kind, "--vehicle", vehicle, "--timeout", seconds(options_.timeout_s / 2)};
      if (auto a = text_field(body, "argument", false)) argv.insert(argv.end(), {"--argument", *a});
      run = &actions_.command;
      what = "command " + kind;
    } else if (action == "deploy" || action == "update") {
      const bool deploy = action == "deploy";
      if (deploy)
        only_fields(body, {"vehicle", "mission", "model", "controller", "modules", "replace"});
      else
        only_fields(body, {"vehicle", "mission", "update", "model", "controller", "modules"});
      std::string model, controller, modules;
      if (auto m = text_field(body, "mission", false)) {
        if (body.contains("model") || body.contains("controller") || body.contains("modules"))
          throw Refusal(400, "give $.mission or $.model with $.controller, not both");
        auto known = view_.mission(*m);
        if (!known) {
          std::string list;
          for (const auto& n : view_.mission_names()) list += (list.empty() ? "" : ", ") + n;
          throw Refusal(400, "no mission '" + *m + "' (known: " + (list.empty() ? "none" : list) + ")");
        }
        model = known->model;
        modules = known->modules;
        mission_name = known->name;
        if (deploy) {
          controller = known->controller;
        } else {
          if (known->updates.empty()) throw Refusal(400, "mission '" + *m + "' has no update");
          controller = known->updates.front();
          if (auto u = text_field(body, "update", false)) {
            if (std::find(known->updates.begin(), known->updates.end(), *u) == known->updates.end())
              throw Refusal(400, "mission '" + *m + "' has no update '" + *u + "'");
            controller = *u;
          }
        }
      } else {
        if (body.contains("update")) throw Refusal(400, "$.update names an update of a $.mission");
        model = *text_field(body, "model", true);
        controller = *text_field(body, "controller", true);
        if (auto f = text_field(body, "modules", false)) modules = *f;
      }
      argv = {model,   "--controller", controller,  "--vehicle",
              vehicle, "--quiet",      "--timeout", seconds(options_.timeout_s)};
      if (!modules.empty()) argv.insert(argv.end(), {"--modules", modules});
      if (!options_.cache.empty()) argv.insert(argv.end(), {"--cache", options_.cache});
      if (deploy && body.contains("replace")) {
        if (!body["replace"].is_boolean()) throw Refusal(400, "$.replace must be true or false");
        if (body["replace"].get<bool>()) argv.push_back("--replace");
      }
      run = deploy ? &actions_.deploy : &actions_.update;
      what = action + " " + controller;
      if (deploy && mission_name.empty()) {
        // A model deployed by hand: once accepted, a mission of the page (the map from its modules).
        KnownMission k;
        k.name = std::filesystem::path(model).stem().string();
        k.source = model;
        k.model = model;
        k.modules = modules;
        k.controller = controller;
        if (!modules.empty())
          if (auto f = station::read_modules_file(modules)) k.map = map_of_modules(f.value());
        adhoc = std::move(k);
      }
    } else {
      throw Refusal(404, "no operator action '" + action + "' (deploy, update, command)");
    }
    argv.insert(argv.end(), {"--domain", std::to_string(options_.domain)});
    if (!options_.signing_key.empty()) argv.insert(argv.end(), {"--signing-key", options_.signing_key});

    const std::unique_lock lock(busy_, std::try_to_lock);
    if (!lock.owns_lock()) throw Refusal(409, "another operator action is still running; try again when it is done");
    view_.note(vehicle, "operator", what + " (from the live view)");
    noted = true;
    ActionResult r;
    try {
      r = (*run)(argv);
    } catch (const cli::UsageError& e) {
      throw Refusal(400, e.what());
    }
    const int status = http_status_of(r.status);
    nlohmann::json answer = {{"ok", r.status == 0},     {"action", action},   {"vehicle", vehicle},
                             {"exit_status", r.status}, {"report", r.report}, {"notes", r.notes}};
    if (r.status == 0) {
      view_.note(vehicle, "ack", what + ": " + trimmed(r.report));
      if (adhoc) {
        mission_name = adhoc->name;
        if (!view_.mission(adhoc->name)) view_.add_mission(std::move(*adhoc));
      }
      if (action == "deploy") view_.set_mission(vehicle, mission_name);
      if (action == "update" && mission_name.empty()) view_.add_update(argv[0], argv[2]);
    } else {
      std::string why = trimmed(r.report.empty() ? r.notes : r.report);
      if (why.empty()) why = "exit status " + std::to_string(r.status);
      answer["error"] = why;
      view_.note(vehicle, "refused", what + ": " + why);
    }
    return {status, answer};
  } catch (const Refusal& e) {
    if (noted) view_.note(vehicle, "refused", action + ": " + e.what());
    return {e.status, {{"ok", false}, {"error", e.what()}}};
  } catch (const std::exception& e) {
    if (noted) view_.note(vehicle, "refused", action + ": " + e.what());
    return {500, {{"ok", false}, {"error", e.what()}}};
  }
}

}  // namespace ama::live
