// ama-sim as a program: fly a plan and check the report; serve a vehicle in its own process and
// fly it over DDS.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "ama/vehicle/dds_vehicle_link.hpp"

namespace {

const std::string kSim = AMA_BINARY_DIR "/bin/ama-sim";

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("ama_sim_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Cli, FlyWritesReportTraceAndFrames) {
  const auto plan = scratch("plan.json");
  std::ofstream(plan)
      << R"({"airframe": "large_quad", "camera": {"width": 80, "height": 60, "rate": 1, "pitch_deg": -90},
    "commands": [{"cmd": "arm"}, {"cmd": "takeoff", "altitude": 10}, {"cmd": "goto", "x": 30, "y": 0, "z": 10, "speed": 5},
                 {"cmd": "set_yaw", "rate_deg_s": 45, "turns": 1}, {"cmd": "land"}]})";
  const auto report = scratch("report.json"), trace = scratch("trace.csv"), frames = scratch("frames");
  ASSERT_EQ(run(kSim + " fly " + plan.string() + " --quiet --report " + report.string() + " --trace " + trace.string() +
                " --frames " + frames.string() + " --world " AMA_SOURCE_DIR "/sim/worlds/search_and_rescue.json"),
            0);
  const auto j = nlohmann::json::parse(std::ifstream(report));
  EXPECT_TRUE(j["landed"].get<bool>());
  EXPECT_EQ(j["commands_completed"].get<int>(), 5);
  EXPECT_NEAR(j["final_position"][0].get<double>(), 30.0, 2.0);
  EXPECT_LT(j["max_tracking_error_m"].get<double>(), 1.5);
  EXPECT_GT(j["real_time_factor"].get<double>(), 0.0);
  std::ifstream t(trace);
  std::string header;
  std::getline(t, header);
  EXPECT_EQ(header.rfind("time,x,y,z,", 0), 0U);
  int lines = 0;
  for (std::string l; std::getline(t, l);) ++lines;
  EXPECT_GT(lines, 50 * 30);  // 50 Hz over more than 30 s
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(frames)) pngs += e.path().extension() == ".png";
  EXPECT_GT(pngs, 30);
}

TEST(Cli, ExitStatusTellsWhatHappened) {
  const auto bad = scratch("bad.json");
  std::ofstream(bad) << R"({"commands": [{"cmd": "somersault"}]})";
  EXPECT_EQ(run(kSim + " fly " + bad.string() + " --quiet 2>/dev/null"), 1);
  const auto rejected = scratch("rejected.json");
  std::ofstream(rejected) << R"({"commands": [{"cmd": "takeoff", "altitude": 5}]})";
  EXPECT_EQ(run(kSim + " fly " + rejected.string() + " --quiet"), 3);
  EXPECT_EQ(run(kSim + " fly 2>/dev/null"), 2);
  EXPECT_EQ(run(kSim + " serve --vehicle cli_x --domain 39 --rate 0 --duration 2 --quiet"), 0);
}

TEST(Cli, ServeRunsTheVehicleInItsOwnProcess) {
  const std::string id = "cli_serve_" + std::to_string(::getpid());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(kSim.c_str(), kSim.c_str(), "serve", "--vehicle", id.c_str(), "--domain", "39", "--rate", "10", "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  {
    ama::vehicle::DdsVehicleLink link(id, 39);
    ASSERT_TRUE(link.wait_for_vehicle(std::chrono::seconds(15)));
    const auto fly = [&](const ama::vehicle::VehicleCommand& c) {
      link.send(c);
      for (int k = 0; k < 300; ++k) {
        link.advance(0.05);
        for (const auto& n : link.take_notifications())
          if (n.command_id == c.id && n.kind != ama::vehicle::NotificationKind::accepted) return n.reason;
      }
      return std::string("timeout");
    };
    EXPECT_EQ(fly(ama::vehicle::VehicleCommand::arm(1)), "armed");
    EXPECT_EQ(fly(ama::vehicle::VehicleCommand::takeoff(2, 5.0)), "reached");
    EXPECT_NEAR(link.state().position[2], link.state().home[2] + 5.0, 0.6);
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// Without --domain, serve takes the fleet's domain from AMA_DDS_DOMAIN as the other binaries do:
// a vehicle link on that domain hears it; --domain wins over the variable; a variable that is
// not a domain is a usage error.
TEST(Cli, ServeTakesItsDomainFromAmaDdsDomain) {
  const std::string id = "cli_env_" + std::to_string(::getpid());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("AMA_DDS_DOMAIN", "41", 1);
    ::execl(kSim.c_str(), kSim.c_str(), "serve", "--vehicle", id.c_str(), "--rate", "10", "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  {
    ama::vehicle::DdsVehicleLink link(id, 41);
    EXPECT_TRUE(link.wait_for_vehicle(std::chrono::seconds(15)));
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto said = scratch("serve_domain.txt");
  EXPECT_EQ(run("AMA_DDS_DOMAIN=41 " + kSim + " serve --vehicle " + id + " --rate 0 --duration 0.2 > " + said.string()),
            0);
  EXPECT_NE(read_text(said).find("on domain 41"), std::string::npos) << read_text(said);
  EXPECT_EQ(run("AMA_DDS_DOMAIN=41 " + kSim + " serve --vehicle " + id + " --domain 43 --rate 0 --duration 0.2 > " +
                said.string()),
            0);
  EXPECT_NE(read_text(said).find("on domain 43"), std::string::npos) << read_text(said);
  EXPECT_EQ(run("AMA_DDS_DOMAIN=lots " + kSim + " serve --vehicle " + id + " --rate 0 --duration 0.2 2>/dev/null"), 2);
}

}  // namespace
