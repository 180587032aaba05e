// The live view end to end, over Cyclone DDS on loopback: ama-onboard flies the in-process
// simulator; `ama-ground serve` hears it; the mission (the paper's Example 3) is deployed and its
// update published through the page's endpoints (the same code as `ama-ground deploy` / `update`);
// a real headless Chromium loads the page and the rendered DOM must show the vehicle, the update's
// phases and the event log; a screenshot is kept in the test's output directory. Waits on
// conditions with generous timeouts, never on fixed sleeps.
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "ama/common/signing.hpp"
#include "process.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = AMA_BINARY_DIR "/bin/";
const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/example3_modules.json";
const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json";

// The browser: Debian's chromium (deploy/debian-packages.txt).
std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

// The text of the element whose start tag holds `attribute` (up to the next tag).
std::string element_text(const std::string& dom, const std::string& attribute) {
  const auto at = dom.find(attribute);
  if (at == std::string::npos) return "(no element with " + attribute + ")";
  const auto open_end = dom.find('>', at);
  const auto close = dom.find('<', open_end);
  if (open_end == std::string::npos || close == std::string::npos) return "(unterminated)";
  return dom.substr(open_end + 1, close - open_end - 1);
}

// Whether the event log's table has a row of `kind` whose text holds `text`.
bool has_row(const std::string& dom, const std::string& kind, const std::string& text) {
  const std::string start = "<tr class=\"log-row kind-" + kind + "\"";
  for (auto at = dom.find(start); at != std::string::npos; at = dom.find(start, at + 1)) {
    const auto end = dom.find("</tr>", at);
    if (dom.substr(at, end - at).find(text) != std::string::npos) return true;
  }
  return false;
}

class LiveView : public ::testing::Test {
 protected:
  void SetUp() override {
    browser_ = chromium();
    if (browser_.empty()) GTEST_SKIP() << "no chromium in /usr/bin (deploy/install-deps.sh installs it)";
    domain_ = 1 + static_cast<std::uint32_t>((::getpid() * 11 + 5) % 200);
    dir_ = fs::temp_directory_path() / ("ama_live_view_" + std::to_string(::getpid()));
    out_ = fs::path(AMA_BINARY_DIR) / "tests" / "live_view_output";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::create_directories(out_);
    auto key = signing::PrivateKey::generate();
    ASSERT_TRUE(key.ok());
    ASSERT_TRUE(key.value().save(dir_ / "ground.pem").ok());
    env_ = {"CYCLONEDDS_URI=file://" AMA_SOURCE_DIR "/deploy/cyclonedds/local.xml", "HOME=" + dir_.string()};
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // GET /api/state until `pred` holds for vehicle uav1 (its JSON): that JSON, or null on timeout.
  template <class P>
  nlohmann::json wait_vehicle(httplib::Client& c, P&& pred, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    nlohmann::json last;
    while (std::chrono::steady_clock::now() < deadline) {
      if (auto r = c.Get("/api/state?log=0"); r && r->status == 200) {
        const auto state = nlohmann::json::parse(r->body);
        for (const auto& v : state.at("vehicles"))
          if (v.at("id") == "uav1") {
            last = v;
            if (pred(v)) return v;
          }
      }
      std::this_thread::sleep_for(200ms);  // the polling period, not a wait for something
    }
    ADD_FAILURE() << "timed out; last state of uav1: " << last.dump().substr(0, 4000);
    return nullptr;
  }
  static bool logged(const nlohmann::json& v, const std::string& kind, const std::string& text) {
    for (const auto& e : v.at("log"))
      if (e.at("kind") == kind && e.at("text").get<std::string>().find(text) != std::string::npos) return true;
    return false;
  }
  // Runs headless Chromium on the page with `what` (--dump-dom, --screenshot=FILE).
  std::pair<int, std::string> browse(const std::string& what, const std::string& log) {
    return run_command(
        {browser_, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
         "--user-data-dir=" + (dir_ / ("chromium-" + log)).string(), "--window-size=1400,1050", "--hide-scrollbars",
         "--virtual-time-budget=4000", what, "http://127.0.0.1:" + std::to_string(port_) + "/"},
        dir_ / (log + ".log"), env_, 180s);
  }

  std::string browser_;
  std::uint32_t domain_ = 0;
  fs::path dir_, out_;
  std::vector<std::string> env_;
  int port_ = 0;
};

TEST_F(LiveView, ShowsTheFlightItsUpdatePhasesAndEventsInABrowser) {
  ChildProcess onboard(
      {kBin + "ama-onboard", "--vehicle", "uav1", "--state-dir", (dir_ / "uav1").string(), "--domain",
       std::to_string(domain_), "--sim", "--rate", "8", "--trust-key", (dir_ / "ground.pem.pub").string()},
      dir_ / "onboard.log", env_);
  ASSERT_TRUE(onboard.wait_for_output("on DDS domain", 60s)) << onboard.output();
  ChildProcess serve({kBin + "ama-ground", "serve", "--port", "0", "--domain", std::to_string(domain_), "--key",
                      (dir_ / "ground.pem").string(), "--cache", (dir_ / "cache").string(), "--mission", kMission},
                     dir_ / "serve.log", env_);
  ASSERT_TRUE(serve.wait_for_output("serving the live view", 60s)) << serve.output();
  std::smatch m;
  const std::string banner = serve.output();
  ASSERT_TRUE(std::regex_search(banner, m, std::regex(R"(http://127\.0\.0\.1:(\d+)/)"))) << banner;
  port_ = std::stoi(m[1]);
  ASSERT_TRUE(serve.wait_for_output("vehicle uav1 heard", 60s)) << serve.output();

  httplib::Client c("127.0.0.1", port_);
  c.set_read_timeout(180, 0);
  // The mission file given with --mission is offered on the page.
  auto first = c.Get("/api/state");
  ASSERT_TRUE(first);
  ASSERT_EQ(nlohmann::json::parse(first->body).at("missions").at(0).at("name"), "s1_patrol");

  // Deploy through the page's endpoint: synthesised, verified, published, accepted.
  auto d = c.Post(
      "/api/deploy",
      nlohmann::json{{"vehicle", "uav1"}, {"model", kModel}, {"controller", "OldController"}, {"modules", kModules}}
          .dump(),
      "application/json");
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 200) << d->body << serve.output();
  auto flying = wait_vehicle(
      c,
      [](const nlohmann::json& v) {
        return !v.at("status").is_null() && v.at("status").at("mode") == "running" && logged(v, "event", "arrived[") &&
               v.at("trail").size() > 5;
      },
      120s);
  ASSERT_FALSE(flying.is_null()) << onboard.output();
  EXPECT_EQ(flying.at("mission"), "example3_surveillance");
  EXPECT_EQ(flying.at("map").at("columns"), 2);
  EXPECT_TRUE(logged(flying, "ack", "deploy OldController"));

  // A bad operator request is refused with the reason (the CLI's own check), the vehicle flies on.
  auto bad = c.Post("/api/command", R"({"vehicle": "uav1", "command": "fly-away"})", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(nlohmann::json::parse(bad->body).at("error").get<std::string>().find("unknown command 'fly-away'"),
            std::string::npos)
      << bad->body;

  // The update in flight through the page's endpoint; the vehicle hot-swaps and completes it.
  auto u = c.Post(
      "/api/update",
      nlohmann::json{{"vehicle", "uav1"}, {"model", kModel}, {"controller", "UpdBottom"}, {"modules", kModules}}.dump(),
      "application/json");
  ASSERT_TRUE(u);
  ASSERT_EQ(u->status, 200) << u->body << serve.output();
  EXPECT_NE(nlohmann::json::parse(u->body).at("report").get<std::string>().find("hot-swapped"), std::string::npos);
  auto adapted = wait_vehicle(
      c,
      [](const nlohmann::json& v) {
        return v.at("status").at("phase") == "new_started" && v.at("phases").size() == 4 &&
               logged(v, "action", "startNewSpec");
      },
      180s);
  ASSERT_FALSE(adapted.is_null()) << onboard.output();
  EXPECT_TRUE(logged(adapted, "hot_swap", "UpdBottom"));
  EXPECT_TRUE(logged(adapted, "phase", "new_started"));

  // The page in a real browser: the vehicle, its phase, the DCU steps and the event log.
  auto [drc, dom] = browse("--dump-dom", "dom");
  ASSERT_EQ(drc, 0) << dom;
  std::ofstream(out_ / "live_view.html") << dom;
  EXPECT_NE(dom.find("data-vehicle=\"uav1\""), std::string::npos) << dom;
  EXPECT_EQ(element_text(dom, "id=\"phase-uav1\""), "new_started") << dom;
  EXPECT_EQ(element_text(dom, "id=\"controller-uav1\"").rfind("UpdBottom", 0), 0u) << dom;
  for (const char* step : {"beginUpdate", "stopOldSpec", "reconfigure", "startNewSpec"}) {
    EXPECT_NE(dom.find(std::string("\">") + step + "<small>"), std::string::npos) << step << " ticked\n" << dom;
    const std::string text = std::string(" ") + step + " ";  // beginUpdate is an event, the others actions
    EXPECT_TRUE(has_row(dom, "action", text) || has_row(dom, "event", text)) << step << " in the log";
  }
  EXPECT_TRUE(has_row(dom, "phase", "update phase new_started")) << dom;
  EXPECT_TRUE(has_row(dom, "hot_swap", "controller UpdBottom")) << dom;
  EXPECT_TRUE(has_row(dom, "event", " arrived[")) << dom;
  EXPECT_TRUE(has_row(dom, "ack", "deploy OldController")) << dom;
  // The milestones beside the log: the hot-swap, the update's phases and its last DCU step.
  const auto milestones = dom.find("<table id=\"milestones\">");
  ASSERT_NE(milestones, std::string::npos) << dom;
  const std::string table = dom.substr(milestones, dom.find("</table>", milestones) - milestones);
  for (const char* text :
       {"controller UpdBottom", "update phase new_started", " startNewSpec ", "update UpdBottom: hot-swapped"})
    EXPECT_NE(table.find(text), std::string::npos) << text << " in the milestones\n" << table;
  EXPECT_NE(dom.find("class=\"trail seg2\""), std::string::npos) << "the new mission's trail is drawn";
  EXPECT_NE(dom.find("class=\"veh\""), std::string::npos) << "the vehicle is drawn";

  // Its screenshot, kept beside the test's other outputs.
  const auto png = out_ / "live_view.png";
  fs::remove(png);
  auto [src, shot] = browse("--screenshot=" + png.string(), "screenshot");
  ASSERT_EQ(src, 0) << shot;
  ASSERT_TRUE(fs::exists(png)) << shot;
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 3]));
  };
  EXPECT_EQ(be32(16), 1400u);  // IHDR width and height: the window
  EXPECT_EQ(be32(20), 1050u);
  EXPECT_GT(bytes.size(), 40000u) << "a page with a map, cards and a log is no blank image";

  // An operator command from the page: return to launch, acknowledged, in the log.
  auto rtl = c.Post("/api/command", R"({"vehicle": "uav1", "command": "rtl"})", "application/json");
  ASSERT_TRUE(rtl);
  EXPECT_EQ(rtl->status, 200) << rtl->body;
  auto back = wait_vehicle(
      c,
      [](const nlohmann::json& v) { return logged(v, "ack", "command rtl") && v.at("status").at("mode") != "running"; },
      120s);
  EXPECT_FALSE(back.is_null());

  EXPECT_EQ(serve.terminate(), 0) << serve.output();
  EXPECT_EQ(onboard.terminate(), 0);
}

}  // namespace
}  // namespace ama::test
