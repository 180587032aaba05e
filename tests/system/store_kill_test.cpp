// Kill injection: an onboard core deploys, hot-swaps and stores modules in a loop in a child
// process, writing a line for every reply it got (what the node acknowledges), and is killed with
// SIGKILL at a random (seeded) moment, over and over on the same state directory. After every kill
// a new core on that directory must find every acknowledged package, load nothing corrupt, and say
// what it cleaned up; the next child goes on from there (a restart after a kill).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "ama/common/controller_file.hpp"
#include "ama/onboard/controller_store.hpp"
#include "ama/sim/simulation.hpp"
#include "ama/station/modules_file.hpp"
#include "lockstep_flight.hpp"
#include "onboard_core.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using ama::VehicleMode;
using onboard::OnboardCore;

const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/example3_modules.json";

/// Two controllers with the same behaviour bound to different motion modules (so two ids), and
/// for each the update that replaces it.
struct Packages {
  station::ModulesFile modules;
  Controller controller[2];
  ControllerUpdate update[2];
};

const Packages& packages() {
  static const Packages p = [] {
    auto l = make_lockstep_mission(kModel, kModules, {"UpdBottom"});
    Packages out;
    out.modules = l.modules;
    station::ModuleSpec motion2;
    for (const auto& m : l.modules.modules)
      if (m.id == "motion") motion2 = m;
    motion2.id = "motion2";
    out.modules.modules.push_back(motion2);
    out.controller[0] = l.old_controller;
    std::vector<ActionBinding> bindings = l.old_controller.bindings();
    for (auto& b : bindings)
      if (b.module == "motion") b.module = "motion2";
    const Controller& c = l.old_controller;
    out.controller[1] =
        Controller::make(c.name() + "B", c.alphabet(), c.controllable_flags(), c.lts(), std::move(bindings)).value();
    for (int i = 0; i < 2; ++i) {
      out.update[i] = l.updates.at("UpdBottom");
      out.update[i].old_controller_id = out.controller[i].id();
      out.update[i].old_controller_hash = out.controller[i].hash();
      out.update[i].update_id = "UpdBottom-" + std::to_string(i);
    }
    return out;
  }();
  return p;
}

/// A simulated vehicle on the ground at the launch point, and a core over it on `dir`.
struct Vehicle : GroundedVehicle {
  std::unique_ptr<OnboardCore> core;
  explicit Vehicle(const fs::path& dir) : core(std::make_unique<OnboardCore>(*link, dir)) {}
};

void say(int fd, const std::string& line) {
  const std::string l = line + "\n";
  if (::write(fd, l.data(), l.size()) != static_cast<ssize_t>(l.size())) ::_exit(5);
}

/// The child: cycles of (restart, modules, deploy the other controller, fly, update) from cycle
/// `first` on, forever. Says "begin" before each deploy and update and "ack" after each reply.
[[noreturn]] void child(const fs::path& dir, int fd, int first) {
  const Packages& p = packages();
  for (int k = first;; ++k) {
    Vehicle v(dir);
    if (!v.core->load_errors().empty()) {
      say(fd, "error " + v.core->load_errors().front());
      ::_exit(3);
    }
    for (const auto& m : p.modules.modules) {
      if (!v.core->store_module(station::module_content(m)).accepted) ::_exit(4);
    }
    const int rate = 10 + k % 50;
    const ama::ModuleContent extra{
        "extra" + std::to_string(k), "spin", "{\"rate_deg_s\": " + std::to_string(rate) + "}", {}};
    if (!v.core->store_module(extra).accepted) ::_exit(4);
    say(fd, "ack module " + extra.module_id + " " + std::to_string(rate));
    const auto& stored = v.core->stored_controller();
    const int which = stored && stored->hash() == p.controller[0].hash() ? 1 : 0;
    say(fd, "begin deploy " + std::to_string(which));
    if (!v.core->deploy(p.controller[which]).accepted) ::_exit(6);
    say(fd, "ack deploy " + std::to_string(which));
    for (int i = 0; i < 4000 && v.core->status().mode != VehicleMode::running; ++i) v.core->step();
    for (int i = 0; i < 40; ++i) v.core->step();
    say(fd, "begin update " + std::to_string(which));
    const auto r = v.core->update(p.update[which]);
    if (!r.accepted) {
      say(fd, "error update refused: " + r.reason);
      ::_exit(7);
    }
    say(fd, "ack update " + std::to_string(which));
  }
}

/// What the store holds: the controller (-1 none) and its updates.
struct Stored {
  int controller = -1;
  std::vector<std::string> updates;
  friend bool operator==(const Stored&, const Stored&) = default;
};

std::string describe(const Stored& s) {
  std::string out = "controller " + std::to_string(s.controller) + " updates [";
  for (const auto& u : s.updates) out += u + " ";
  return out + "]";
}

TEST(StoreKill, EveryAcknowledgedPackageSurvivesAHundredKills) {
  const Packages& p = packages();
  const fs::path dir = fs::temp_directory_path() / ("ama_store_kill_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // How long one cycle takes here (no kill): the kills are spread over two and a half of them.
  long cycle_us = 0;
  {
    int pipe_fd[2];
    ASSERT_EQ(::pipe(pipe_fd), 0);
    const fs::path probe = dir / "probe";
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(pipe_fd[0]);
      child(probe, pipe_fd[1], 0);
    }
    ::close(pipe_fd[1]);
    std::string text;
    char buf[512];
    for (ssize_t n; text.find("ack update") == std::string::npos && (n = ::read(pipe_fd[0], buf, sizeof buf)) > 0;)
      text.append(buf, static_cast<std::size_t>(n));
    cycle_us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    ::close(pipe_fd[0]);
    ASSERT_NE(text.find("ack update"), std::string::npos) << text;
    fs::remove_all(probe);
  }
  std::mt19937 random(20261216);
  std::uniform_int_distribution<long> delay_us(0, cycle_us * 5 / 2);
  std::map<std::string, int> modules;  // acknowledged module id -> its rate parameter
  Stored acked;                        // the store after the last acknowledged package
  int cycle = 0, kills_in_a_write = 0, notes = 0, deploys = 0, updates_acked = 0, mid_package = 0;
  // At least 120 kills, and on until they have covered every kind of package (at most 600).
  const auto covered = [&] { return cycle > 20 && deploys > 10 && updates_acked > 10 && mid_package > 5; };
  int kills = 0;
  for (int kill = 0; kill < 600 && (kill < 120 || !covered()); ++kill, ++kills) {
    int pipe_fd[2];
    ASSERT_EQ(::pipe(pipe_fd), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(pipe_fd[0]);
      child(dir, pipe_fd[1], cycle);
    }
    ::close(pipe_fd[1]);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(random)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended by itself (status " << status << ")";
    std::string text;
    char buf[4096];
    for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
    ::close(pipe_fd[0]);
    // The package under way when the kill came (begun, not acknowledged), if any.
    std::string pending;
    int pending_which = -1;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      if (lines.eof() && text.back() != '\n') break;  // cut mid-line by the kill
      std::istringstream w(line);
      std::string what, kind, a, b;
      w >> what >> kind >> a >> b;
      ASSERT_NE(what, "error") << line;
      if (what == "begin") {
        pending = kind;
        pending_which = std::stoi(a);
      } else if (kind == "module") {
        modules[a] = std::stoi(b);
        ++cycle;
      } else if (kind == "deploy") {
        acked = Stored{std::stoi(a), {}};
        pending.clear();
        ++deploys;
      } else if (kind == "update") {
        acked.updates = {p.update[std::stoi(a)].update_id};
        pending.clear();
        ++updates_acked;
      }
    }
    if (!pending.empty()) ++mid_package;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(".tmp.") != std::string::npos) ++kills_in_a_write;

    // A restart on the directory: nothing corrupt, everything acknowledged is there.
    Vehicle v(dir);
    ASSERT_TRUE(v.core->load_errors().empty()) << "kill " << kill << ": " << v.core->load_errors().front();
    notes += static_cast<int>(v.core->load_notes().size());
    for (const auto& e : fs::recursive_directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    for (const auto& [id, rate] : modules) {
      auto text_m = read_file(dir / "modules" / (id + ".json"));
      ASSERT_TRUE(text_m.ok()) << "kill " << kill << ": acknowledged module " << id << " lost";
      auto m = onboard::module_package_from_json(text_m.value());
      ASSERT_TRUE(m.ok()) << m.reason();
      EXPECT_EQ(m.value().parameters.value("rate_deg_s", -1), rate) << "kill " << kill << ": module " << id;
    }
    Stored now;
    if (const auto& c = v.core->stored_controller())
      now.controller = c->hash() == p.controller[0].hash() ? 0 : c->hash() == p.controller[1].hash() ? 1 : 9;
    for (const auto& u : v.core->stored_updates()) now.updates.push_back(u.update_id);
    // What is stored is what was acknowledged, or that plus the whole package under way.
    std::vector<Stored> allowed{acked};
    if (pending == "deploy") allowed.push_back(Stored{pending_which, {}});
    if (pending == "update") allowed.push_back(Stored{acked.controller, {p.update[pending_which].update_id}});
    EXPECT_TRUE(std::find(allowed.begin(), allowed.end(), now) != allowed.end())
        << "kill " << kill << ": stored " << describe(now) << ", acknowledged " << describe(acked)
        << (pending.empty() ? "" : ", under way: " + pending + " " + std::to_string(pending_which));
    if (HasFailure()) break;
    acked = now;  // what a package under way left is what the next run starts from
  }
  // The kills covered every kind of package, some inside a package.
  EXPECT_TRUE(covered()) << cycle << " cycles, " << deploys << " deploys, " << updates_acked << " updates, "
                         << mid_package << " kills inside a package";
  std::printf(
      "one cycle %.0f ms; %d kills over %d cycles (%d deploys, %d updates acknowledged); %d inside a package, %d left "
      "a "
      "temporary file; %d start-up notes\n",
      static_cast<double>(cycle_us) / 1000.0, kills, cycle, deploys, updates_acked, mid_package, kills_in_a_write,
      notes);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace ama::test
