#include <gtest/gtest.h>

#include "ama/wire/adapter.hpp"
#include "test_controllers.hpp"

namespace ama::wire {
namespace {

TEST(WireAdapter, ControllerPackageRoundTrip) {
  Controller c = test::patrol_controller(7);
  c = Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(),
                       {{"go[0]", "motion"}, {"arrived[0]", "motion"}})
          .value();
  OutgoingControllerPackage out(c, "uav1", 42, {"motion", "camera"});
  EXPECT_EQ(out.message().schema_version, kSchemaVersion);
  auto in = from_wire(out.message());
  ASSERT_TRUE(in.ok()) << in.reason();
  EXPECT_EQ(in.value().vehicle_id, "uav1");
  EXPECT_EQ(in.value().sequence_number, 42u);
  EXPECT_EQ(in.value().controller, c);
  EXPECT_EQ(in.value().modules, (std::vector<std::string>{"motion", "camera"}));
}

TEST(WireAdapter, RejectsBadPackages) {
  const Controller c = test::patrol_controller(3);
  {
    OutgoingControllerPackage out(c, "uav1", 1);
    auto m = out.message();
    m.schema_version = 99;
    auto r = from_wire(m);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.reason().find("schema version"), std::string::npos);
  }
  {
    OutgoingControllerPackage out(c, "uav1", 1);
    auto m = out.message();
    m.controller.num_states = 2;  // transitions now dangle
    auto r = from_wire(m);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.reason().find("dangling"), std::string::npos) << r.reason();
  }
  {
    OutgoingControllerPackage out(c, "uav1", 1);
    auto m = out.message();
    m.controller.initial_state = 17;
    EXPECT_FALSE(from_wire(m).ok());
  }
  {
    OutgoingControllerPackage out(c, "uav1", 1);
    auto m = out.message();
    m.controller.num_states = 0xffffffffu;
    auto r = from_wire(m);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.reason().find("limit"), std::string::npos);
  }
  {
    OutgoingControllerPackage out(c, "uav1", 1);
    auto m = out.message();
    std::string h = "sha256:0000";
    m.controller.hash = wire_str(h);
    auto r = from_wire(m);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.reason().find("hash mismatch"), std::string::npos);
  }
}

TEST(WireAdapter, UpdatePackageRoundTrip) {
  const Controller old = test::patrol_controller(3);
  ControllerUpdate u;
  u.update_id = "u1";
  u.old_controller_id = old.id();
  u.old_controller_hash = old.hash();
  u.update_controller = test::patrol_controller(4, "Upd");
  u.state_map = StateMap({0, 1, 2, 3, 4, 5});
  u.modules_bind = {"gripper4"};
  OutgoingUpdatePackage out(u, "uav2", 3);
  auto in = from_wire(out.message());
  ASSERT_TRUE(in.ok()) << in.reason();
  EXPECT_EQ(in.value().update, u);
  auto m = out.message();
  std::vector<std::uint32_t> bad = {0, 99};
  m.state_map = {2, 2, bad.data(), false};
  EXPECT_FALSE(from_wire(m).ok());
}

TEST(WireAdapter, ModulePackageRoundTripAndChecks) {
  ModuleContent m{"motion", "grid_motion", R"({"cell_size": 10})", {1, 2, 3}};
  OutgoingModulePackage out(m, "uav1", 77);
  auto in = from_wire(out.message());
  ASSERT_TRUE(in.ok()) << in.reason();
  EXPECT_EQ(in.value().vehicle_id, "uav1");
  EXPECT_EQ(in.value().sequence_number, 77u);
  EXPECT_EQ(in.value().module, m);
  EXPECT_EQ(module_content_hash(in.value().module), module_content_hash(m));
  ModuleContent other = m;
  other.parameters_json = R"({"cell_size": 20})";
  EXPECT_NE(module_content_hash(other), module_content_hash(m));
  auto bad = out.message();
  bad.schema_version = kSchemaVersion + 1;
  EXPECT_FALSE(from_wire(bad).ok());
  ModuleContent nameless = m;
  nameless.module_id.clear();
  OutgoingModulePackage out2(nameless, "uav1", 1);
  const auto r = from_wire(out2.message());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("no module id"), std::string::npos) << r.reason();
}

}  // namespace
}  // namespace ama::wire
