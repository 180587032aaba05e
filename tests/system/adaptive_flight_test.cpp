// The first adaptive flight end to end, over Cyclone DDS on loopback: ama-onboard flying the
// in-process simulator, ama-ground deploy / watch / update, a stale update refused, the ground gone
// for a while (the vehicle flies on), an operator abort. Waits on conditions, never on fixed sleeps.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/station/controller_cache.hpp"
#include "ama/station/station.hpp"
#include "process.hpp"

namespace ama::test {
namespace {

// The event lines of `watch` output that the controller `id` executed after its startNewSpec (the
// new mission itself). A watch starts with the events the vehicle still keeps, so the old
// mission's and the transition's lines are in its output too.
std::string events_of(const std::string& watch_output, const std::string& id) {
  std::istringstream in(watch_output);
  std::string line, out;
  bool started = false;
  while (std::getline(in, line)) {
    if (line.find(" event ") == std::string::npos || line.find("(" + id + ")") == std::string::npos) continue;
    if (started) out += line + "\n";
    started = started || line.find("startNewSpec") != std::string::npos;
  }
  return out;
}

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = AMA_BINARY_DIR "/bin/";
const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/example3_modules.json";

class AdaptiveFlight : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = 1 + static_cast<std::uint32_t>((::getpid() * 7 + 3) % 200);
    dir_ = fs::temp_directory_path() / ("ama_flight_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ::setenv("CYCLONEDDS_URI", "file://" AMA_SOURCE_DIR "/deploy/cyclonedds/local.xml", 1);
    // The station's signing key; the vehicle trusts its public half (--trust-key).
    key_ = std::make_shared<const signing::PrivateKey>(signing::PrivateKey::generate().value());
    ASSERT_TRUE(key_->save(dir_ / "ground.pem").ok());
    env_ = {"CYCLONEDDS_URI=file://" AMA_SOURCE_DIR "/deploy/cyclonedds/local.xml",
            "AMA_CACHE=" + (dir_ / "cache").string(), "AMA_SIGNING_KEY=" + (dir_ / "ground.pem").string()};
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::unique_ptr<ChildProcess> start_onboard(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv{kBin + "ama-onboard",
                                  "--vehicle",
                                  "uav1",
                                  "--state-dir",
                                  (dir_ / "uav1").string(),
                                  "--domain",
                                  std::to_string(domain_),
                                  "--sim",
                                  "--rate",
                                  "8",
                                  "--trust-key",
                                  (dir_ / "ground.pem.pub").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto p = std::make_unique<ChildProcess>(argv, dir_ / "onboard.log", env_);
    EXPECT_TRUE(p->wait_for_output("on DDS domain", 30s)) << p->output();
    return p;
  }
  std::pair<int, std::string> ground(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), kBin + "ama-ground");
    args.push_back("--domain");
    args.push_back(std::to_string(domain_));
    return run_command(args, dir_ / (log + ".log"), env_, 120s);
  }
  /// Waits until the vehicle's status satisfies `pred`.
  template <class P>
  std::optional<ama::VehicleStatus> wait_status(station::Station& s, P&& pred, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::optional<ama::VehicleStatus> last;
    while (std::chrono::steady_clock::now() < deadline) {
      if (auto st = s.status("uav1", 500ms)) {
        last = st;
        if (pred(*st)) return st;
      }
    }
    return std::nullopt;
  }

  std::uint32_t domain_ = 0;
  fs::path dir_;
  std::vector<std::string> env_;
  std::shared_ptr<const signing::PrivateKey> key_;
};

TEST_F(AdaptiveFlight, DeployFlyUpdateInFlightAndAdapt) {
  auto onboard = start_onboard();
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  ASSERT_NE(out.find("OldController@"), std::string::npos) << out;
  const std::string old_id = out.substr(out.find("OldController@"), std::string("OldController@").size() + 12);
  EXPECT_TRUE(fs::exists(station::ControllerCache(dir_ / "cache").path_of(old_id)));

  station::Station s(domain_, key_);
  // It flies the old patrol: the state changes, the mode is RUNNING with the old controller.
  auto first = wait_status(
      s,
      [&](const ama::VehicleStatus& st) {
        return st.mode == ama::VehicleMode::running && st.controller_id == old_id && st.controller_state != 0;
      },
      60s);
  ASSERT_TRUE(first.has_value()) << onboard->output();
  EXPECT_EQ(first->bound_modules, std::vector<std::string>{"motion"});

  // A stale update (pinned to another controller) is rejected with the reason; the vehicle flies on.
  {
    auto cached = station::ControllerCache(dir_ / "cache").load(old_id).value();
    ControllerUpdate stale;
    stale.update_id = "Stale@1";
    stale.old_controller_id.value = "NotRunning@000000000000";
    stale.old_controller_hash = cached.hash();
    stale.update_controller = cached;
    stale.state_map = StateMap(std::vector<StateId>(cached.lts().num_states(), 0));
    const auto r = s.upload_update(stale, "uav1", 30s);
    EXPECT_EQ(r.result, station::UploadResult::rejected);
    EXPECT_NE(r.reason.find("wrong_controller_id"), std::string::npos) << r.reason;
    auto after = wait_status(
        s, [&](const ama::VehicleStatus& st) { return st.time > first->time + 5.0; }, 60s);
    ASSERT_TRUE(after.has_value());
    EXPECT_EQ(after->mode, ama::VehicleMode::running);
    EXPECT_EQ(after->controller_id, old_id);
  }

  // The update in flight, against the controller the vehicle runs.
  auto [urc, uout] =
      ground({"update", kModel, "--controller", "UpdBottom", "--vehicle", "uav1", "--modules", kModules}, "update");
  ASSERT_EQ(urc, 0) << uout;
  const std::regex mapping(R"(hot-swapped \S+ on uav1: old state (\d+) of \S+ -> f = (\d+) -> state (\d+) of (\S+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(uout, m, mapping)) << uout;
  const std::string new_id = m[4];

  // It completes the update and flies the new patrol with the camera bound.
  auto adapted = wait_status(
      s,
      [&](const ama::VehicleStatus& st) {
        return st.update_phase == ama::UpdatePhase::new_started && st.mode == ama::VehicleMode::running;
      },
      120s);
  ASSERT_TRUE(adapted.has_value()) << onboard->output();
  EXPECT_EQ(adapted->controller_id, new_id);
  EXPECT_EQ(adapted->bound_modules, (std::vector<std::string>{"camera", "motion"}));

  // The event stream shows the new patrol: arrivals at 3 and 5, never at 0, 2 or 4.
  auto [wrc, wout] = ground({"watch", "--vehicle", "uav1", "--duration", "6", "--quiet-position"}, "watch");
  EXPECT_EQ(wrc, 0) << wout;
  EXPECT_NE(wout.find("status"), std::string::npos) << wout;
  const std::string mine = events_of(wout, new_id);
  const bool new_cells = mine.find("arrived[3]") != std::string::npos || mine.find("arrived[5]") != std::string::npos;
  EXPECT_TRUE(new_cells) << wout;
  for (const char* c : {"arrived[0]", "arrived[2]", "arrived[4]"}) EXPECT_EQ(mine.find(c), std::string::npos) << wout;

  // Operator abort: fallback, then on the ground at home.
  const auto a = s.command(ama::OperatorCommand::abort, "uav1", 30s);
  EXPECT_EQ(a.result, station::UploadResult::accepted) << a.reason;
  auto landed = wait_status(
      s, [](const ama::VehicleStatus& st) { return st.mode == ama::VehicleMode::done; }, 120s);
  ASSERT_TRUE(landed.has_value()) << onboard->output();

  EXPECT_EQ(onboard->terminate(), 0);
  auto record = read_file(dir_ / "uav1" / "flight.json");
  ASSERT_TRUE(record.ok()) << record.reason();
  const auto j = nlohmann::json::parse(record.value());
  EXPECT_GT(j.at("trajectory").size(), 10u);
  bool swapped = false;
  for (const auto& e : j.at("log")) swapped = swapped || e.at("kind") == "hot_swap";
  EXPECT_TRUE(swapped);
  // The record is this run's flight-1.json; a restarted onboard writes flight-2.json and leaves it.
  EXPECT_TRUE(fs::is_symlink(dir_ / "uav1" / "flight.json"));
  EXPECT_EQ(fs::read_symlink(dir_ / "uav1" / "flight.json"), fs::path("flight-1.json"));
  auto again = start_onboard();
  EXPECT_EQ(again->terminate(), 0);
  EXPECT_EQ(read_file(dir_ / "uav1" / "flight-1.json").value(), record.value());
  EXPECT_TRUE(fs::exists(dir_ / "uav1" / "flight-2.json")) << again->output();
  EXPECT_EQ(fs::read_symlink(dir_ / "uav1" / "flight.json"), fs::path("flight-2.json"));
  EXPECT_NE(again->output().find("flight-2.json"), std::string::npos) << again->output();

  // The first record drawn after the fact: the path, the hot-swap and the update's phases marked.
  const auto png = dir_ / "flight-1.png";
  auto [rrc, rout] =
      run_command({kBin + "ama-ground", "render", (dir_ / "uav1" / "flight-1.json").string(), "--modules", kModules,
                   "-o", png.string(), "--no-fly-old", "1,3,5", "--no-fly-new", "0,2,4"},
                  dir_ / "render.log", env_, 60s);
  EXPECT_EQ(rrc, 0) << rout;
  EXPECT_TRUE(fs::exists(png) && fs::file_size(png) > 1000) << rout;
  EXPECT_NE(rout.find(std::to_string(j.at("trajectory").size()) + " samples"), std::string::npos) << rout;
  EXPECT_NE(rout.find(" 5 marks"), std::string::npos) << rout;  // hot-swap, 3 phases, fallback (the abort)
  // A damaged record is refused with the JSON path of the fault.
  auto damaged = j;
  damaged["trajectory"][3]["segment"] = "sideways";
  { std::ofstream(dir_ / "damaged.json") << damaged.dump(); }
  auto [brc, bout] = run_command({kBin + "ama-ground", "render", (dir_ / "damaged.json").string(), "--modules",
                                  kModules, "-o", (dir_ / "damaged.png").string()},
                                 dir_ / "render-bad.log", env_, 60s);
  EXPECT_EQ(brc, 1) << bout;
  EXPECT_NE(bout.find("$.trajectory[3].segment"), std::string::npos) << bout;
  EXPECT_FALSE(fs::exists(dir_ / "damaged.png"));
}

// Two mission changes of one mission file over DDS: `ama-ground update` of the running update takes
// the chain the vehicle flew from the ground's cache.
TEST_F(AdaptiveFlight, UpdateOfARunningUpdateFromAMissionFile) {
  const auto mission_dir = dir_ / "mission";
  auto [drc, dout] = run_command({kBin + "ama-ground", "discretize",
                                  AMA_SOURCE_DIR "/tests/system/data/chain_mission.json", "-o", mission_dir.string()},
                                 dir_ / "discretize.log", env_, 60s);
  ASSERT_EQ(drc, 0) << dout;
  EXPECT_NE(dout.find("update ToBottom, then ToLeft"), std::string::npos) << dout;
  const std::string model = (mission_dir / "model.lts").string(), modules = (mission_dir / "modules.json").string();
  auto onboard = start_onboard();
  auto [rc, out] =
      ground({"deploy", model, "--controller", "Patrol", "--vehicle", "uav1", "--modules", modules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  station::Station s(domain_, key_);
  // Flying the mission (launched, the controller past its initial state).
  ASSERT_TRUE(wait_status(
                  s,
                  [](const ama::VehicleStatus& st) {
                    return st.mode == ama::VehicleMode::running && st.controller_id.rfind("Patrol@", 0) == 0 &&
                           st.controller_state != 0;
                  },
                  60s)
                  .has_value())
      << onboard->output();
  const std::regex mapping(R"(hot-swapped \S+ on uav1: old state (\d+) of (\S+) -> f = (\d+) -> state (\d+) of (\S+))");
  std::string running;
  for (const char* update : {"ToBottom", "ToLeft"}) {
    auto [urc, uout] =
        ground({"update", model, "--controller", update, "--vehicle", "uav1", "--modules", modules}, update);
    ASSERT_EQ(urc, 0) << update << ": " << uout;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(uout, m, mapping)) << uout;
    if (!running.empty()) {
      EXPECT_EQ(m[2].str(), running) << "ToLeft replaces ToBottom's C'";
    }
    running = m[5];
    EXPECT_EQ(running.rfind(update, 0), 0u) << running;
    auto done = wait_status(
        s,
        [&](const ama::VehicleStatus& st) {
          return st.controller_id == running && st.update_phase == ama::UpdatePhase::new_started &&
                 st.mode == ama::VehicleMode::running;
        },
        120s);
    ASSERT_TRUE(done.has_value()) << update << ": " << onboard->output();
  }
  // The final mission: arrivals at 0 and 6, never in the right column.
  auto [wrc, wout] = ground({"watch", "--vehicle", "uav1", "--duration", "8", "--quiet-position"}, "watch");
  EXPECT_EQ(wrc, 0) << wout;
  const std::string mine = events_of(wout, running);
  EXPECT_TRUE(mine.find("arrived[0]") != std::string::npos || mine.find("arrived[6]") != std::string::npos) << wout;
  for (const char* c : {"arrived[2]", "arrived[5]", "arrived[8]"}) EXPECT_EQ(mine.find(c), std::string::npos) << wout;
  EXPECT_EQ(onboard->terminate(), 0);
}

TEST_F(AdaptiveFlight, VehicleFliesOnWhileTheGroundIsGoneAndStatusResumes) {
  auto onboard = start_onboard();
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  double seen_time = 0;
  {
    station::Station s(domain_, key_);
    auto st = wait_status(
        s, [](const ama::VehicleStatus& v) { return v.mode == ama::VehicleMode::running; }, 60s);
    ASSERT_TRUE(st.has_value());
    seen_time = st->time;
  }
  // No ground participant at all now: the onboard notices (its last ground-link line says lost) and
  // carries on with its mission (two more arrivals logged on board).
  const auto lost_at = [&]() -> std::size_t {
    const std::string o = onboard->output();
    const auto lost = o.rfind("ground link lost");
    const auto back = o.rfind("ground link back");
    return lost != std::string::npos && (back == std::string::npos || lost > back) ? lost : std::string::npos;
  };
  const auto count_after = [&](std::size_t from, const std::string& what) {
    const std::string o = onboard->output();
    std::size_t n = 0;
    for (auto at = o.find(what, from); at != std::string::npos; at = o.find(what, at + 1)) ++n;
    return n;
  };
  std::size_t lost = std::string::npos;
  bool flew_on = false;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (!flew_on && std::chrono::steady_clock::now() < deadline) {
    if (lost == std::string::npos) lost = lost_at();
    flew_on = lost != std::string::npos && count_after(lost, "arrived[") >= 2;
    if (!flew_on) std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(flew_on) << onboard->output();
  EXPECT_EQ(onboard->output().find("ground link back", lost), std::string::npos) << "a ground came back unasked";

  // The ground is back: status resumes, newer than what was seen before, still flying the mission.
  station::Station again(domain_, key_);
  auto resumed = wait_status(
      again, [&](const ama::VehicleStatus& v) { return v.time > seen_time; }, 60s);
  ASSERT_TRUE(resumed.has_value()) << onboard->output();
  EXPECT_EQ(resumed->mode, ama::VehicleMode::running);
  const auto back_deadline = std::chrono::steady_clock::now() + 30s;
  while (onboard->output().find("ground link back", lost) == std::string::npos &&
         std::chrono::steady_clock::now() < back_deadline)
    std::this_thread::sleep_for(50ms);
  EXPECT_NE(onboard->output().find("ground link back", lost), std::string::npos) << onboard->output();
  EXPECT_EQ(onboard->terminate(), 0);
}

TEST_F(AdaptiveFlight, FliesASeparateSimulatorOverTheDdsVehicleLink) {
  const std::string vehicle_domain = std::to_string(domain_ + 1);
  // Paced at 4x real time: the simulated autopilot's link failsafe (2 s of simulated time without a
  // heartbeat) then needs half a second of wall time without one, which a loaded machine's
  // scheduling does not produce (at 8x it once did: a quarter of a second).
  ChildProcess serve({kBin + "ama-sim", "serve", "--vehicle", "uav1", "--domain", vehicle_domain, "--rate", "4"},
                     dir_ / "serve.log", env_);
  ASSERT_TRUE(serve.wait_for_output("serving vehicle uav1", 30s)) << serve.output();
  ChildProcess onboard({kBin + "ama-onboard", "--vehicle", "uav1", "--state-dir", (dir_ / "uav1").string(), "--domain",
                        std::to_string(domain_), "--vehicle-link", "dds", "--vehicle-domain", vehicle_domain,
                        "--trust-key", (dir_ / "ground.pem.pub").string()},
                       dir_ / "onboard.log", env_);
  ASSERT_TRUE(onboard.wait_for_output("on DDS domain", 60s)) << onboard.output();
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  // The old patrol is flown by the separate simulator: arrivals at 2 and then 4 come back.
  ASSERT_TRUE(onboard.wait_for_output("arrived[4]", 120s)) << onboard.output();
  station::Station s(domain_, key_);
  auto st = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.mode == ama::VehicleMode::running; }, 30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->bound_modules, std::vector<std::string>{"motion"});
  EXPECT_EQ(onboard.terminate(), 0);
  EXPECT_EQ(serve.terminate(), 0);
  EXPECT_NE(serve.output().find("commands"), std::string::npos) << serve.output();
}

// A supervised onboard that dies (kill -9) is started again by its supervisor and resumes the
// stored mission: the controller and the update hot-swapped in flight, from a fresh launch.
TEST_F(AdaptiveFlight, ASupervisedOnboardKilledIsRestartedAndResumesTheStoredMission) {
  auto onboard = start_onboard({"--supervise"});
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(onboard->wait_for_output("arrived[4]", 60s)) << onboard->output();
  auto [urc, uout] =
      ground({"update", kModel, "--controller", "UpdBottom", "--vehicle", "uav1", "--modules", kModules}, "update");
  ASSERT_EQ(urc, 0) << uout;
  station::Station s(domain_, key_);
  const auto adapted = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.update_phase == ama::UpdatePhase::new_started; }, 120s);
  ASSERT_TRUE(adapted.has_value()) << onboard->output();
  // The onboard process (the supervisor's child) dies.
  const std::string log = onboard->output();
  const std::regex started("onboard process ([0-9]+) started");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(log, match, started)) << log;
  const pid_t child = static_cast<pid_t>(std::stol(match[1]));
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  ASSERT_TRUE(onboard->wait_for_output("restart 1, --resume", 30s)) << onboard->output();
  EXPECT_NE(onboard->output().find("died (signal 9)"), std::string::npos) << onboard->output();
  ASSERT_TRUE(onboard->wait_for_output("resuming the stored mission", 30s)) << onboard->output();
  // The mission in force flies again: the update controller, hot-swapped again after the launch.
  const auto resumed = wait_status(
      s,
      [&](const ama::VehicleStatus& v) {
        return v.controller_id == adapted->controller_id && v.mode == ama::VehicleMode::running &&
               v.update_phase == ama::UpdatePhase::new_started && v.time < adapted->time;
      },
      120s);
  ASSERT_TRUE(resumed.has_value()) << onboard->output();
  EXPECT_EQ(onboard->terminate(), 0) << onboard->output();
  EXPECT_NE(onboard->output().find("stopped; the onboard process exited with 0"), std::string::npos)
      << onboard->output();
}

// The flight record is written as the flight goes: a killed onboard leaves flight-1.jsonl with
// everything up to the kill, which render draws; the next run writes flight-2.
TEST_F(AdaptiveFlight, AKilledOnboardKeepsItsFlightRecordAsItWent) {
  auto onboard = start_onboard();
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(onboard->wait_for_output("arrived[4]", 60s)) << onboard->output();
  onboard->kill_hard();
  EXPECT_FALSE(fs::exists(dir_ / "uav1" / "flight-1.json"));
  auto text = read_file(dir_ / "uav1" / "flight-1.jsonl");
  ASSERT_TRUE(text.ok()) << text.reason();
  std::istringstream lines(text.value());
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(nlohmann::json::parse(line), (nlohmann::json{{"vehicle", "uav1"}, {"record", 1}}));
  std::size_t log = 0, samples = 0;
  bool arrived4 = false;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("log")) {
      ++log;
      arrived4 = arrived4 || j["log"]["label"] == "arrived[4]";
    }
    if (j.contains("trajectory")) ++samples;
  }
  EXPECT_TRUE(arrived4);  // logged on board before the kill, so in the record
  EXPECT_GT(samples, 10u);
  auto [rrc, rout] = run_command({kBin + "ama-ground", "render", (dir_ / "uav1" / "flight-1.jsonl").string(),
                                  "--modules", kModules, "-o", (dir_ / "killed.png").string()},
                                 dir_ / "render.log", env_, 60s);
  EXPECT_EQ(rrc, 0) << rout;
  EXPECT_NE(rout.find(std::to_string(samples) + " samples"), std::string::npos) << rout;
  auto again = start_onboard();
  EXPECT_EQ(again->terminate(), 0);
  EXPECT_TRUE(fs::exists(dir_ / "uav1" / "flight-2.jsonl"));
  EXPECT_TRUE(fs::exists(dir_ / "uav1" / "flight-2.json"));
  EXPECT_EQ(read_file(dir_ / "uav1" / "flight-1.jsonl").value(), text.value());
}

// Over DDS with the CLI: a deploy onto the flying vehicle is refused with the reason (exit 3, the
// mission flies on); with --replace the vehicle returns under the fallback, lands and starts again.
TEST_F(AdaptiveFlight, DeployOntoAFlyingVehicleIsRefusedAndReplaceLandsFirst) {
  auto onboard = start_onboard();
  auto [rc, out] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "deploy");
  ASSERT_EQ(rc, 0) << out;
  station::Station s(domain_, key_);
  auto flying = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.mode == ama::VehicleMode::running && v.time > 10.0; }, 60s);
  ASSERT_TRUE(flying.has_value()) << onboard->output();
  auto [rc2, out2] =
      ground({"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules}, "again");
  EXPECT_EQ(rc2, 3) << out2;
  EXPECT_NE(out2.find("uav1 is flying " + flying->controller_id), std::string::npos) << out2;
  EXPECT_NE(out2.find("use update, or deploy --replace"), std::string::npos) << out2;
  auto still = s.status("uav1", 5s);
  ASSERT_TRUE(still.has_value());
  EXPECT_EQ(still->mode, ama::VehicleMode::running);

  auto [rc3, out3] = ground(
      {"deploy", kModel, "--controller", "OldController", "--vehicle", "uav1", "--modules", kModules, "--replace"},
      "replace");
  ASSERT_EQ(rc3, 0) << out3;
  EXPECT_NE(out3.find("handing over to the fallback"), std::string::npos) << out3;
  const auto handing = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.mode != ama::VehicleMode::running; }, 60s);
  ASSERT_TRUE(handing.has_value()) << onboard->output();
  const auto back = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.mode == ama::VehicleMode::running; }, 120s);
  ASSERT_TRUE(back.has_value()) << onboard->output();
  EXPECT_EQ(onboard->terminate(), 0);
  // Between the two runs: the fallback (replaced by ...), on the ground, deployed again.
  const auto j = nlohmann::json::parse(read_file(dir_ / "uav1" / "flight.json").value());
  std::vector<std::string> kinds;
  for (const auto& e : j.at("log"))
    if (e.at("kind") == "fallback" || e.at("kind") == "finished" || e.at("kind") == "deployed")
      kinds.push_back(e.at("kind").get<std::string>());
  EXPECT_EQ(kinds, (std::vector<std::string>{"deployed", "fallback", "finished", "deployed"}));
}

TEST_F(AdaptiveFlight, BadModulesUpdatesAndCommandsRejectedWithReasons) {
  auto onboard = start_onboard();
  station::Station s(domain_, key_);
  const auto unknown_kind = s.upload_module({"m1", "teleporter", "{}", {}}, "uav1", 30s);
  EXPECT_EQ(unknown_kind.result, station::UploadResult::rejected);
  EXPECT_NE(unknown_kind.reason.find("teleporter"), std::string::npos) << unknown_kind.reason;
  const auto bad_json = s.upload_module({"m2", "grid_motion", "{not json", {}}, "uav1", 30s);
  EXPECT_EQ(bad_json.result, station::UploadResult::rejected);
  EXPECT_NE(bad_json.reason.find("not a JSON object"), std::string::npos) << bad_json.reason;
  const auto bad_grid = s.upload_module({"m3", "grid_motion", R"({"cell_size": -1})", {}}, "uav1", 30s);
  EXPECT_EQ(bad_grid.result, station::UploadResult::rejected) << bad_grid.reason;
  const auto good = s.upload_module({"m4", "spin", R"({"rate_deg_s": 90})", {}}, "uav1", 30s);
  EXPECT_EQ(good.result, station::UploadResult::accepted) << good.reason;
  EXPECT_TRUE(fs::exists(dir_ / "uav1" / "modules" / "m4.json"));

  // An update with nothing running, and commands with nothing flying, change nothing.
  ControllerUpdate u;
  u.update_id = "U@1";
  u.old_controller_id.value = "Nothing@0";
  u.old_controller_hash = "sha256:0";
  Alphabet a;
  a.intern("x");
  LtsBuilder b(1);
  u.update_controller = Controller::make("U", std::move(a), {true}, std::move(b).build()).value();
  u.state_map = StateMap({0});
  const auto upd = s.upload_update(u, "uav1", 30s);
  EXPECT_EQ(upd.result, station::UploadResult::rejected);
  EXPECT_NE(upd.reason.find("no_running_controller"), std::string::npos) << upd.reason;
  const auto abort = s.command(ama::OperatorCommand::abort, "uav1", 30s);
  EXPECT_EQ(abort.result, station::UploadResult::rejected);
  EXPECT_NE(abort.reason.find("no controller is flying"), std::string::npos) << abort.reason;
  const auto resume = s.command(ama::OperatorCommand::resume, "uav1", 30s);
  EXPECT_EQ(resume.result, station::UploadResult::rejected);
  auto st = wait_status(
      s, [](const ama::VehicleStatus& v) { return v.mode == ama::VehicleMode::idle; }, 30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->controller_id.empty());
  EXPECT_TRUE(onboard->running());
  EXPECT_EQ(onboard->terminate(), 0);
}

/// A search over two cells: point the camera down, look; on red land, else fly to the other cell
/// and look again. Bound to the gimbal, the red detector, the grid motion and the flight module.
Controller red_search() {
  Alphabet a;
  std::vector<bool> ctrl;
  for (const char* n : {"camera_down", "camera_is_down", "process_image", "red_found", "red_not_found", "go[0]",
                        "arrived[0]", "go[1]", "arrived[1]", "land", "landed"}) {
    a.intern(n);
    const std::string s = n;
    ctrl.push_back(s == "camera_down" || s == "process_image" || s.rfind("go[", 0) == 0 || s == "land");
  }
  const auto l = [&](const char* n) { return *a.find(n); };
  LtsBuilder b(13);
  b.add_transition(0, l("camera_down"), 1);
  b.add_transition(1, l("camera_is_down"), 2);
  b.add_transition(2, l("process_image"), 3);
  b.add_transition(3, l("red_found"), 4);
  b.add_transition(3, l("red_not_found"), 5);
  b.add_transition(5, l("go[1]"), 6);
  b.add_transition(6, l("arrived[1]"), 7);
  b.add_transition(7, l("process_image"), 8);
  b.add_transition(8, l("red_found"), 4);
  b.add_transition(8, l("red_not_found"), 9);
  b.add_transition(9, l("go[0]"), 10);
  b.add_transition(10, l("arrived[0]"), 2);
  b.add_transition(4, l("land"), 11);
  b.add_transition(11, l("landed"), 12);
  std::vector<ActionBinding> bindings;
  for (const auto& n : a.names()) {
    const std::string m = n.rfind("camera", 0) == 0                                    ? "camera"
                          : n.find("red") != std::string::npos || n == "process_image" ? "red"
                          : n.rfind("land", 0) == 0                                    ? "flight"
                                                                                       : "motion";
    bindings.push_back({n, m});
  }
  return Controller::make("RedSearch", std::move(a), std::move(ctrl), std::move(b).build(), std::move(bindings))
      .value();
}

/// Publishes the modules and red_search() to uav1.
void fly_red_search(station::Station& s, const std::vector<std::string>& modules_json) {
  for (const auto& m : modules_json) {
    const auto j = nlohmann::json::parse(m);
    ama::ModuleContent c;
    c.module_id = j.at("id").get<std::string>();
    c.kind = j.at("kind").get<std::string>();
    c.parameters_json = j.at("parameters").dump();
    const auto r = s.upload_module(c, "uav1", 30s);
    EXPECT_EQ(r.result, station::UploadResult::accepted) << r.reason;
  }
  const auto r = s.upload(red_search(), "uav1", 30s, {"camera", "flight", "motion", "red"});
  EXPECT_EQ(r.result, station::UploadResult::accepted) << r.reason;
}

const std::vector<std::string> kRedSearchModules{
    R"({"id": "motion", "kind": "grid_motion", "parameters": {"origin": [-5, -5], "cell_size": 10, "columns": 2, "rows": 1, "altitude": 8}})",
    R"({"id": "camera", "kind": "gimbal", "parameters": {}})",
    R"({"id": "red", "kind": "red_detector", "parameters": {"timeout_s": 3}})",
    R"({"id": "flight", "kind": "flight", "parameters": {}})"};

void write_red_world(const fs::path& path) {
  std::ofstream(path)
      << R"({"objects": [{"kind": "red_object", "id": "casualty", "position": [10, 0, 0], "radius": 1.5}]})";
}

TEST_F(AdaptiveFlight, TheSimulatedCameraFeedsTheRedDetectorWhichFindsTheObjectAndLands) {
  write_red_world(dir_ / "world.json");
  auto onboard = start_onboard({"--world", (dir_ / "world.json").string(), "--home", "0,0"});
  station::Station s(domain_, key_);
  fly_red_search(s, kRedSearchModules);
  ASSERT_TRUE(onboard->wait_for_output("landed", 120s)) << onboard->output();
  const std::string log = onboard->output();
  const std::regex event(
      R"(event\s+(red_found|red_not_found) \d+->\d+ \(RedSearch@\S+\) at \(([-0-9.]+), ([-0-9.]+),)");
  std::vector<std::smatch> seen;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), event); it != std::sregex_iterator(); ++it)
    seen.push_back(*it);
  ASSERT_EQ(seen.size(), 2u) << log;
  EXPECT_EQ(seen[0][1], "red_not_found");  // nothing red under cell 0
  EXPECT_NEAR(std::stod(seen[0][2]), 0.0, 2.5);
  EXPECT_EQ(seen[1][1], "red_found");  // found over cell 1, where the object lies
  EXPECT_NEAR(std::stod(seen[1][2]), 10.0, 2.5);
  EXPECT_NEAR(std::stod(seen[1][3]), 0.0, 2.5);
  EXPECT_EQ(log.find("fallback"), std::string::npos) << log;
  onboard->terminate();
}

TEST_F(AdaptiveFlight, WithoutTheCameraTheRedDetectorFaultsAndTheFallbackLands) {
  write_red_world(dir_ / "world.json");
  auto onboard = start_onboard({"--world", (dir_ / "world.json").string(), "--home", "0,0", "--no-camera"});
  station::Station s(domain_, key_);
  fly_red_search(s, kRedSearchModules);
  ASSERT_TRUE(onboard->wait_for_output("no camera frame within 3.0 s", 120s)) << onboard->output();
  ASSERT_TRUE(onboard->wait_for_output("fallback", 30s)) << onboard->output();
  EXPECT_EQ(onboard->output().find("red_found"), std::string::npos);
  onboard->terminate();
}

}  // namespace
}  // namespace ama::test
