// Module packages on the vehicle: every built-in kind's parameters are range-checked when the
// package arrives (the same checks as the ground's modules file), a refused package is not stored
// and leaves nothing behind, and a good one is stored and survives a restart.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "ama/common/controller_file.hpp"
#include "ama/sim/simulation.hpp"
#include "lockstep_flight.hpp"
#include "onboard_core.hpp"
#include "test_controllers.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* kind;
  const char* good;
  const char* bad;
  const char* says;  ///< part of the refusal: the parameter's path and why
};

const Case kCases[] = {
    {"grid_motion", R"({"cell_size": 10, "columns": 3, "rows": 2, "altitude": 8, "start_cell": 1})",
     R"({"cell_size": 10, "columns": 65536, "rows": 65536, "altitude": 8})", "at most 4000000 cells"},
    {"grid_motion", R"({"cell_size": 10, "cells": {"0": [5, 5], "7": [15, 5]}, "altitude": 8})",
     R"({"cell_size": 1e308, "columns": 3, "rows": 2, "altitude": 8})", "parameters.cell_size"},
    {"flight", R"({"takeoff_altitude": 12, "heights": [5, 20]})", R"({"takeoff_altitude": -3})",
     "parameters.takeoff_altitude"},
    {"spin", R"({"rate_deg_s": -90, "turns": 2})", R"({"rate_deg_s": 0})", "rate_deg_s must not be zero"},
    {"gimbal", R"({"angles_deg": [-90, 0]})", R"({"angles_deg": [-90, 120]})", "parameters.angles_deg[1]"},
    {"gripper", R"({"types": {"0": "box"}, "pick_height": 1})", R"({"types": {"x": "box"}})", "is not an index"},
    {"iterator", R"({"locations": [0, 3, 5]})", R"({"locations": [0, -1]})", "parameters.locations[1]"},
    {"region_sensor", R"({"region": "Fire", "cells": [1, 2]})", R"({"region": "", "cells": [1]})", "parameters.region"},
    {"battery_monitor", R"({"threshold_pct": 25})", R"({"threshold_pct": 140})", "parameters.threshold_pct"},
    {"safety", R"({"hold_time_s": 2})", R"({"hold_time_s": "long"})", "parameters.hold_time_s"},
    {"red_detector", R"({"min_fraction": 0.01, "hue_margin": 10})", R"({"min_fraction": 2})",
     "parameters.min_fraction"},
    {"grid_motion", R"({"cell_size": 10, "columns": 3, "rows": 2, "altitude": 8})",
     R"({"cell_size": 10, "columns": 3, "rows": 2, "altitude": 8, "depots": "x"})", "unknown key \"depots\""},
};

class ModulePackages : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_modpkg_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                                        std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  GroundedVehicle vehicle_;
};

TEST_P(ModulePackages, ParametersAreRangeCheckedAndARefusalLeavesNothing) {
  const Case& c = GetParam();
  {
    onboard::OnboardCore core(*vehicle_.link, dir_);
    const auto bad = core.store_module({"m", c.kind, c.bad, {}});
    EXPECT_FALSE(bad.accepted);
    EXPECT_NE(bad.reason.find(c.says), std::string::npos) << bad.reason;
    EXPECT_NE(bad.reason.find("module 'm' (" + std::string(c.kind) + ")"), std::string::npos) << bad.reason;
    EXPECT_FALSE(fs::exists(dir_ / "modules" / "m.json"));
    const auto good = core.store_module({"m", c.kind, c.good, {}});
    EXPECT_TRUE(good.accepted) << good.reason;
    // A refused package after a good one keeps the good one.
    EXPECT_FALSE(core.store_module({"m", c.kind, c.bad, {}}).accepted);
  }
  onboard::OnboardCore again(*vehicle_.link, dir_);
  EXPECT_TRUE(again.load_errors().empty()) << again.load_errors().front();
  auto text = read_file(dir_ / "modules" / "m.json");
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(onboard::module_package_from_json(text.value()).value().parameters, nlohmann::json::parse(c.good));
}

// Without a vehicle the core keeps the same store: packages are checked and stored alike, a
// deployed controller is stored (not started), updates and commands are refused, and a core with a
// vehicle on the same state directory finds all of it.
TEST(ModulePackagesWithoutAVehicle, AreCheckedAndStoredAndAVehicleFindsThemLater) {
  const fs::path dir = fs::temp_directory_path() / ("ama_modpkg_detached_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Controller c = patrol_controller(3, "Stored");
  {
    onboard::OnboardCore core(dir);
    EXPECT_FALSE(core.attached());
    EXPECT_FALSE(core.store_module({"m", "spin", R"({"rate_deg_s": 0})", {}}).accepted);
    const auto good = core.store_module({"m", "spin", R"({"rate_deg_s": 90, "turns": 1})", {}});
    EXPECT_TRUE(good.accepted) << good.reason;
    const auto deployed = core.deploy(c);
    EXPECT_TRUE(deployed.accepted) << deployed.reason;
    EXPECT_EQ(deployed.detail, "stored");
    core.step();
    EXPECT_EQ(core.status().mode, VehicleMode::idle);
    EXPECT_EQ(core.status().controller_id, c.id().value);
    const auto start = core.command(OperatorCommand::start);
    EXPECT_FALSE(start.accepted);
    EXPECT_NE(start.reason.find("no vehicle attached"), std::string::npos) << start.reason;
    ControllerUpdate u;
    u.update_id = "u1";
    u.old_controller_id = c.id();
    u.old_controller_hash = c.hash();
    u.update_controller = patrol_controller(4, "Next");
    u.state_map = StateMap(std::vector<StateId>(c.lts().num_states(), 0));
    EXPECT_FALSE(core.update(u).accepted);
  }
  GroundedVehicle vehicle;
  onboard::OnboardCore with(*vehicle.link, dir);
  EXPECT_TRUE(with.attached());
  EXPECT_TRUE(with.load_errors().empty()) << with.load_errors().front();
  ASSERT_TRUE(with.stored_controller().has_value());
  EXPECT_EQ(with.stored_controller()->hash(), c.hash());
  EXPECT_TRUE(fs::exists(dir / "modules" / "m.json"));
  fs::remove_all(dir);
}

std::string case_name(const ::testing::TestParamInfo<Case>& i) {
  return std::string(i.param.kind) + "_" + std::to_string(i.index);
}

INSTANTIATE_TEST_SUITE_P(EveryKind, ModulePackages, ::testing::ValuesIn(kCases), case_name);

}  // namespace
}  // namespace ama::test
