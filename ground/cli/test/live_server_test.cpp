// The live view's HTTP API (ama-ground serve) in-process on an ephemeral port: the embedded page,
// GET /api/state from the fleet's view, the operator's POSTs turned into the CLI's arguments, and
// the refusals of bad requests (HTTP 4xx with the reason). The station commands are recorded here,
// not run: the flight with real ones is tests/system/live_view_test.cpp.
#include "live_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "ama/common/cli.hpp"
#include "live_view.hpp"

namespace ama::live {
namespace {

namespace fs = std::filesystem;

VehicleStatus status(double time, VehicleMode mode, const std::string& controller, UpdatePhase phase) {
  VehicleStatus s;
  s.vehicle_id = "uav1";
  s.time = time;
  s.mode = mode;
  s.controller_id = controller;
  s.update_phase = phase;
  if (phase != UpdatePhase::none) s.update_id = "UpdBottom@1";
  return s;
}

VehicleEvent event(std::uint64_t n, const std::string& action, const std::string& controller) {
  VehicleEvent e;
  e.vehicle_id = "uav1";
  e.number = n;
  e.time = static_cast<double>(n);
  e.action = action;
  e.controllable = true;
  e.controller_id = controller;
  e.position = {1.0 * static_cast<double>(n), 2.0, 10.0};
  return e;
}

class LiveServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_live_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    auto record = [this](const std::string& name) {
      return [this, name](const std::vector<std::string>& argv) {
        calls_.push_back({name, argv});
        if (!argv.empty() && argv[0] == "fly-away") throw cli::UsageError("unknown command 'fly-away'");
        ActionResult r;
        r.status = next_status_;
        r.report = next_status_ == 0 ? "accepted\n" : "rejected by uav1: not now\n";
        return r;
      };
    };
    ServerOptions options;
    options.domain = 42;
    options.signing_key = "/keys/ground.pem";
    options.timeout_s = 8;
    server_ =
        std::make_unique<LiveServer>(view_, Actions{record("deploy"), record("update"), record("command")}, options);
    auto port = server_->bind("127.0.0.1", 0);
    ASSERT_TRUE(port.ok()) << port.reason();
    port_ = port.value();
    thread_ = std::thread([this] { server_->run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(10, 0);
  }
  void TearDown() override {
    server_->stop();
    if (thread_.joinable()) thread_.join();
    fs::remove_all(dir_);
  }
  httplib::Result post(const std::string& path, const std::string& body) {
    return client_->Post(path.c_str(), body, "application/json");
  }
  static nlohmann::json json_of(const httplib::Result& r) { return nlohmann::json::parse(r->body); }

  fs::path dir_;
  FleetView view_{42};
  std::unique_ptr<LiveServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  int port_ = 0;
  int next_status_ = 0;
  std::vector<std::pair<std::string, std::vector<std::string>>> calls_;
};

TEST_F(LiveServerTest, ServesThePageItsScriptAndStyleFromTheBinary) {
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(page->body.find("<script src=\"/app.js\">"), std::string::npos);
  for (const char* external : {"src=\"http", "href=\"http", "src=\"//", "href=\"//"})
    EXPECT_EQ(page->body.find(external), std::string::npos) << "the page must fetch nothing from elsewhere";
  auto js = client_->Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->body.find("/api/state"), std::string::npos);
  auto css = client_->Get("/style.css");
  ASSERT_TRUE(css);
  EXPECT_EQ(css->status, 200);
  EXPECT_NE(css->get_header_value("Content-Type").find("text/css"), std::string::npos);
  auto missing = client_->Get("/nothing-here");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(json_of(missing).at("error").get<std::string>().find("/nothing-here"), std::string::npos);
}

TEST_F(LiveServerTest, StateShowsEachVehicleItsPhasesTrailAndLog) {
  auto empty = client_->Get("/api/state");
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->status, 200);
  EXPECT_EQ(json_of(empty).at("domain"), 42);
  EXPECT_TRUE(json_of(empty).at("vehicles").empty());

  view_.on_status(status(1, VehicleMode::running, "OldController@a", UpdatePhase::none));
  view_.on_event("uav1", event(0, "go[1]", "OldController@a"));
  VehicleTelemetry t;
  t.vehicle_id = "uav1";
  t.time = 2;
  t.position = {3, 4, 10};
  t.battery_pct = 87;
  view_.on_telemetry(t);
  view_.on_event("uav1", event(1, "beginUpdate", "UpdBottom@b"));
  view_.on_status(status(3, VehicleMode::updating, "UpdBottom@b", UpdatePhase::hot_swapped));
  view_.on_event("uav1", event(2, "stopOldSpec", "UpdBottom@b"));
  view_.on_status(status(4, VehicleMode::updating, "UpdBottom@b", UpdatePhase::old_stopped));
  t.position = {8, 4, 10};
  view_.on_telemetry(t);
  view_.on_event("uav1", event(3, "reconfigure", "UpdBottom@b"));
  view_.on_event("uav1", event(4, "startNewSpec", "UpdBottom@b"));
  view_.on_status(status(5, VehicleMode::running, "UpdBottom@b", UpdatePhase::new_started));

  auto r = client_->Get("/api/state");
  ASSERT_TRUE(r);
  const auto j = json_of(r);
  ASSERT_EQ(j.at("vehicles").size(), 1u);
  const auto& v = j.at("vehicles")[0];
  EXPECT_EQ(v.at("id"), "uav1");
  EXPECT_EQ(v.at("status").at("phase"), "new_started");
  EXPECT_EQ(v.at("status").at("controller"), "UpdBottom@b");
  EXPECT_EQ(v.at("telemetry").at("battery_pct"), 87);
  ASSERT_EQ(v.at("phases").size(), 4u);
  EXPECT_EQ(v.at("phases")[3].at("step"), "startNewSpec");
  // The trail: the old mission's point, then one of the update (segment 1).
  ASSERT_EQ(v.at("trail").size(), 2u);
  EXPECT_EQ(v.at("trail")[1][2], 1);
  std::map<std::string, int> kinds;
  std::string phases;
  for (const auto& e : v.at("log")) {
    ++kinds[e.at("kind").get<std::string>()];
    if (e.at("kind") == "phase") phases += e.at("text").get<std::string>() + ";";
  }
  EXPECT_EQ(kinds["action"], 5);
  EXPECT_EQ(kinds["hot_swap"], 1);
  EXPECT_EQ(phases,
            "update phase hot_swapped (UpdBottom@1);update phase old_stopped (UpdBottom@1);"
            "update phase new_started (UpdBottom@1);");
  // ?log=N keeps the last N entries.
  auto few = client_->Get("/api/state?log=2");
  ASSERT_TRUE(few);
  EXPECT_EQ(json_of(few).at("vehicles")[0].at("log").size(), 2u);
  auto bad = client_->Get("/api/state?log=many");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
}

TEST_F(LiveServerTest, BadRequestsAreRefusedWithTheReasonAndRunNothing) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases{
      {"/api/command", "{not json", "not JSON"},
      {"/api/command", "[1, 2]", "JSON object"},
      {"/api/command", R"({"command": "rtl"})", "missing field $.vehicle"},
      {"/api/command", R"({"vehicle": "uav 1", "command": "rtl"})", "no vehicle id"},
      {"/api/command", R"({"vehicle": "uav1", "command": 7})", "$.command must be a string"},
      {"/api/command", R"({"vehicle": "uav1", "command": "rtl", "speed": 3})", "unknown field $.speed"},
      {"/api/deploy", R"({"vehicle": "uav1", "mission": "nowhere"})", "no mission 'nowhere' (known: none)"},
      {"/api/deploy", R"({"vehicle": "uav1", "model": "m.lts"})", "missing field $.controller"},
      {"/api/deploy", R"({"vehicle": "uav1", "model": "m.lts", "controller": "C", "replace": "yes"})",
       "$.replace must be true or false"},
      {"/api/update", R"({"vehicle": "uav1", "model": "m.lts", "controller": "U", "update": "U"})",
       "$.update names an update of a $.mission"},
  };
  for (const auto& [path, body, reason] : cases) {
    auto r = post(path, body);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
    const auto j = json_of(r);
    EXPECT_EQ(j.at("ok"), false);
    EXPECT_NE(j.at("error").get<std::string>().find(reason), std::string::npos) << body << " -> " << j.dump();
  }
  EXPECT_TRUE(calls_.empty());
  auto nothing = post("/api/launch", R"({"vehicle": "uav1"})");
  ASSERT_TRUE(nothing);
  EXPECT_EQ(nothing->status, 404);
  // The command's own usage error (the CLI's check of the kind) is a 400 with its reason.
  auto unknown = post("/api/command", R"({"vehicle": "uav1", "command": "fly-away"})");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(json_of(unknown).at("error").get<std::string>().find("fly-away"), std::string::npos);
}

TEST_F(LiveServerTest, ActionsRunTheStationCommandsWithTheirArguments) {
  auto r = post("/api/command", R"({"vehicle": "uav1", "command": "rtl"})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  ASSERT_EQ(calls_.size(), 1u);
  EXPECT_EQ(calls_[0].first, "command");
  EXPECT_EQ(calls_[0].second, (std::vector<std::string>{"rtl", "--vehicle", "uav1", "--timeout", "4", "--domain", "42",
                                                        "--signing-key", "/keys/ground.pem"}));

  // A vehicle's refusal (exit 3) is a 409 with its reason, and in the vehicle's log.
  next_status_ = 3;
  auto refused = post("/api/deploy", R"({"vehicle": "uav1", "model": "/m/ex.lts", "controller": "Old",
                                         "modules": "/m/mods.json", "replace": true})");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 409);
  EXPECT_EQ(json_of(refused).at("error"), "rejected by uav1: not now");
  ASSERT_EQ(calls_.size(), 2u);
  EXPECT_EQ(calls_[1].second,
            (std::vector<std::string>{"/m/ex.lts", "--controller", "Old", "--vehicle", "uav1", "--quiet", "--timeout",
                                      "8", "--modules", "/m/mods.json", "--replace", "--domain", "42", "--signing-key",
                                      "/keys/ground.pem"}));
  const auto log = view_.state().at("vehicles")[0].at("log");
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(log[log.size() - 1].at("kind"), "refused");
  EXPECT_EQ(log[log.size() - 2].at("kind"), "operator");
  // A model refused is no mission of the page; once accepted it is, and the vehicle flies it.
  EXPECT_TRUE(view_.mission_names().empty());
  next_status_ = 0;
  auto ok = post("/api/deploy", R"({"vehicle": "uav1", "model": "/m/ex.lts", "controller": "Old"})");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(view_.mission_names(), std::vector<std::string>{"ex"});
  EXPECT_EQ(view_.state().at("vehicles")[0].at("mission"), "ex");
  // An update of that model published from the page is offered for it from now on.
  auto upd = post("/api/update", R"({"vehicle": "uav1", "model": "/m/ex.lts", "controller": "New"})");
  ASSERT_TRUE(upd);
  EXPECT_EQ(upd->status, 200);
  EXPECT_EQ(view_.mission("ex")->updates, std::vector<std::string>{"New"});
}

TEST_F(LiveServerTest, AMissionFileGivesTheMapAndTheDeployAndUpdateControllers) {
  auto m = mission_from_file(AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json", dir_);
  ASSERT_TRUE(m.ok()) << m.reason();
  const auto& k = m.value();
  EXPECT_EQ(k.name, "s1_patrol");
  EXPECT_EQ(k.controller, "Patrol");
  EXPECT_EQ(k.updates, std::vector<std::string>{"Update"});
  EXPECT_TRUE(fs::exists(k.model));
  EXPECT_TRUE(fs::exists(k.modules));
  EXPECT_EQ(k.map.at("columns"), 13);
  EXPECT_EQ(k.map.at("rows"), 13);
  EXPECT_EQ(k.map.at("blocked"), nlohmann::json({0, 12, 78, 90, 156, 168}));
  std::map<std::string, nlohmann::json> layers;
  for (const auto& l : k.map.at("layers")) layers[l.at("kind").get<std::string>()] = l.at("cells");
  EXPECT_EQ(layers["start"], nlohmann::json({14}));
  EXPECT_EQ(layers["goal_old"], nlohmann::json({14, 154}));
  EXPECT_EQ(layers["goal_new"], nlohmann::json({24, 144}));
  EXPECT_FALSE(layers["no_fly_old"].empty());
  EXPECT_FALSE(layers["no_fly_new"].empty());
  view_.add_mission(k);

  // Deploy and update by mission name: its model, controller and modules.
  auto d = post("/api/deploy", R"({"vehicle": "uav1", "mission": "s1_patrol"})");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->status, 200) << d->body;
  auto u = post("/api/update", R"({"vehicle": "uav1", "mission": "s1_patrol"})");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->status, 200) << u->body;
  ASSERT_EQ(calls_.size(), 2u);
  EXPECT_EQ(calls_[0].second[0], k.model);
  EXPECT_EQ(calls_[0].second[2], "Patrol");
  EXPECT_EQ(calls_[1].first, "update");
  EXPECT_EQ(calls_[1].second[2], "Update");
  auto wrong = post("/api/update", R"({"vehicle": "uav1", "mission": "s1_patrol", "update": "Other"})");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 400);
  EXPECT_EQ(json_of(wrong).at("error"), "mission 's1_patrol' has no update 'Other'");
  const auto state = view_.state();
  EXPECT_EQ(state.at("vehicles")[0].at("mission"), "s1_patrol");
  EXPECT_EQ(state.at("vehicles")[0].at("map").at("columns"), 13);

  // A vehicle not deployed from the page: its mission recognised by the controller it runs, and
  // kept through its fallback.
  VehicleStatus other = status(1, VehicleMode::running, "Patrol@0123", UpdatePhase::none);
  other.vehicle_id = "uav7";
  view_.on_status(other);
  other.controller_id = "Fallback@4567";
  other.mode = VehicleMode::fallback;
  view_.on_status(other);
  const auto shown = view_.state();  // a copy: the loop must not iterate into a temporary
  for (const auto& v : shown.at("vehicles"))
    if (v.at("id") == "uav7") {
      EXPECT_EQ(v.at("mission"), "s1_patrol");
      EXPECT_EQ(v.at("map").at("rows"), 13);
    }

  // A bad mission file: the file and the field.
  std::ofstream(dir_ / "bad.json") << R"({"name": "x", "grid": {"columns": "many"}})";
  auto bad = mission_from_file(dir_ / "bad.json", dir_);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.reason().find((dir_ / "bad.json").string()), std::string::npos) << bad.reason();
  EXPECT_NE(bad.reason().find("columns"), std::string::npos) << bad.reason();
}

TEST_F(LiveServerTest, APortInUseIsNamed) {
  FleetView other;
  LiveServer second(other, {}, {});
  auto r = second.bind("127.0.0.1", port_);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.reason(), "port " + std::to_string(port_) + " on 127.0.0.1 is in use");
}

}  // namespace
}  // namespace ama::live
