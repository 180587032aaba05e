// The simulated vehicle through its plugin, from a program that links neither Bullet nor OpenCV
// (this test links only the loader): it flies, and a missing or foreign plugin is a clear failure.
#include <gtest/gtest.h>

#include <string>

#include "ama/sim/simulated_vehicle.hpp"

namespace ama::sim {
namespace {

const std::string kBin = std::string(AMA_BINARY_DIR) + "/bin/";

TEST(VehiclePlugin, ASimulatedVehicleFromThePluginTakesOffAndLands) {
  SimulatedVehicleOptions o;
  o.vehicle_id = "uav9";
  o.home = std::array<double, 2>{12.0, -4.0};
  o.camera = false;
  auto loaded = load_simulated_vehicle(o, kBin + kVehiclePluginFile);
  ASSERT_TRUE(loaded.ok()) << loaded.reason();
  vehicle::VehicleLink& link = *loaded.value();
  EXPECT_EQ(link.vehicle_id(), "uav9");
  EXPECT_TRUE(link.state().landed);
  EXPECT_NEAR(link.state().position[0], 12.0, 1e-6);
  link.send(vehicle::VehicleCommand::arm(1));
  link.send(vehicle::VehicleCommand::takeoff(2, 6.0));
  bool completed = false;
  for (int i = 0; i < 400 && !completed; ++i) {  // 20 s of simulated time
    link.advance(0.05);
    for (const auto& n : link.take_notifications())
      completed = completed || (n.command_id == 2 && n.kind == vehicle::NotificationKind::completed);
  }
  ASSERT_TRUE(completed);
  EXPECT_NEAR(link.state().position[2], 6.0, 0.5);
  EXPECT_FALSE(link.state().landed);
  // A second vehicle from the same (already loaded) plugin is a world of its own.
  auto other = load_simulated_vehicle(o, kBin + kVehiclePluginFile);
  ASSERT_TRUE(other.ok()) << other.reason();
  EXPECT_TRUE(other.value()->state().landed);
}

TEST(VehiclePlugin, AWorldFileThatCannotBeReadIsNamed) {
  SimulatedVehicleOptions o;
  o.world_file = "/nonexistent/world.json";
  auto loaded = load_simulated_vehicle(o, kBin + kVehiclePluginFile);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.reason().find("/nonexistent/world.json"), std::string::npos) << loaded.reason();
}

TEST(VehiclePlugin, AMissingPluginIsNamedWithHowToGetIt) {
  auto loaded = load_simulated_vehicle({}, kBin + "no-such-plugin.so");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.reason().find("no-such-plugin.so is missing"), std::string::npos) << loaded.reason();
  EXPECT_NE(loaded.reason().find("ama_sim_vehicle"), std::string::npos) << loaded.reason();
}

TEST(VehiclePlugin, AnotherPluginIsRefused) {
  auto loaded = load_simulated_vehicle({}, kBin + "libama_viewer_plugin.so");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.reason().find("lacks its entry points"), std::string::npos) << loaded.reason();
}

}  // namespace
}  // namespace ama::sim
