#include <gtest/gtest.h>

#include <algorithm>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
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

TEST(WireAdapter, JsonBinaryAndWireFormsKeepTheHash) {
  Controller c = test::patrol_controller(9);
  c = Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(),
                       {{"go[0]", "motion"}, {"arrived[0]", "motion"}, {"go[0]", "camera"}})
          .value();
  auto from_json = controller_from_json(controller_to_json(c));
  ASSERT_TRUE(from_json.ok()) << from_json.reason();
  auto from_binary = controller_from_binary(controller_to_binary(from_json.value()));
  ASSERT_TRUE(from_binary.ok()) << from_binary.reason();
  OutgoingControllerPackage out(from_binary.value(), "uav1", 5);
  auto in = from_wire(out.message());
  ASSERT_TRUE(in.ok()) << in.reason();
  EXPECT_EQ(in.value().controller.hash(), c.hash());
  EXPECT_EQ(in.value().controller, c);
  EXPECT_EQ(controller_to_binary(in.value().controller), controller_to_binary(c));

  ControllerUpdate u;
  u.update_id = "u9";
  u.old_controller_id = c.id();
  u.old_controller_hash = c.hash();
  u.update_controller = c;
  std::vector<StateId> f(c.lts().num_states());
  for (std::size_t s = 0; s < f.size(); ++s) f[s] = static_cast<StateId>((s + 1) % f.size());
  u.state_map = StateMap(f);
  auto u_back = update_from_binary(update_to_binary(u));
  ASSERT_TRUE(u_back.ok()) << u_back.reason();
  OutgoingUpdatePackage out_u(u_back.value(), "uav1", 6);
  auto in_u = from_wire(out_u.message());
  ASSERT_TRUE(in_u.ok()) << in_u.reason();
  EXPECT_EQ(in_u.value().update, u);
  EXPECT_EQ(update_to_json(in_u.value().update), update_to_json(u));
}

TEST(WireAdapter, TransitionsInAnyOrderAreAccepted) {
  const Controller c = test::patrol_controller(4);
  OutgoingControllerPackage out(c, "uav1", 1);
  auto m = out.message();
  std::vector<ama_wire_Transition> ts(m.controller.transitions._buffer,
                                      m.controller.transitions._buffer + m.controller.transitions._length);
  std::reverse(ts.begin(), ts.end());
  ts.push_back(ts.front());  // and one twice
  m.controller.transitions = {static_cast<std::uint32_t>(ts.size()), static_cast<std::uint32_t>(ts.size()), ts.data(),
                              false};
  auto in = from_wire(m);
  ASSERT_TRUE(in.ok()) << in.reason();
  EXPECT_EQ(in.value().controller, c);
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

// Every topic besides the packages: one value type, one conversion each way, the same value back.
TEST(WireAdapter, StatusEventTelemetryAcksAndCommandsRoundTrip) {
  VehicleStatus st{"uav1", 12.5,    VehicleMode::updating,    "Patrol@1",           "sha256:ab",
                   7,      "Upd@2", UpdatePhase::old_stopped, {"camera", "motion"}, "",
                   99};
  const OutgoingStatus out_st(st);
  auto in_st = from_wire(out_st.message());
  ASSERT_TRUE(in_st.ok()) << in_st.reason();
  EXPECT_EQ(in_st.value(), st);

  VehicleEvent ev{"uav1", 41, 3.25, "Patrol@1", 2, 3, "arrived[2]", false, {1.0, 2.0, 10.0}};
  const OutgoingEvent out_ev(ev);
  auto in_ev = from_wire(out_ev.message());
  ASSERT_TRUE(in_ev.ok()) << in_ev.reason();
  EXPECT_EQ(in_ev.value(), ev);

  VehicleTelemetry t{"uav1", 4.0, {1, 2, 3}, {0.5, 0, -0.1}, {0.7, 0, 0, 0.7}, 81.0, 15.9, "guided", true, false};
  const OutgoingTelemetry out_t(t);
  auto in_t = from_wire(out_t.message());
  ASSERT_TRUE(in_t.ok()) << in_t.reason();
  EXPECT_EQ(in_t.value(), t);

  PackageAnswer a{"uav1", 1234, "Upd@2", "sha256:cd", AckResult::accepted, "", "old state 3 -> f = 3", 3, 5};
  const OutgoingPackageAck out_a(a);
  auto in_a = from_wire(out_a.message());
  ASSERT_TRUE(in_a.ok()) << in_a.reason();
  EXPECT_EQ(in_a.value(), a);

  CommandAnswer ca{"uav1", 77, AckResult::rejected, "START refused in the air"};
  const OutgoingCommandAck out_ca(ca);
  auto in_ca = from_wire(out_ca.message());
  ASSERT_TRUE(in_ca.ok()) << in_ca.reason();
  EXPECT_EQ(in_ca.value(), ca);

  for (auto kind : {OperatorCommand::start, OperatorCommand::abort, OperatorCommand::hold, OperatorCommand::land,
                    OperatorCommand::rtl, OperatorCommand::resume}) {
    CommandMessage c{"uav1", 5, kind, "why"};
    OutgoingCommand out_c(c);
    auto in_c = from_wire(out_c.message());
    ASSERT_TRUE(in_c.ok()) << in_c.reason();
    EXPECT_EQ(in_c.value(), c);
    EXPECT_EQ(operator_command_from_string(to_string(kind)), kind);
  }
}

// Another schema version or an enumerator outside the IDL's is refused with what it was, on
// every topic: never read as some default.
TEST(WireAdapter, EveryTopicChecksSchemaVersionAndEnumerators) {
  const OutgoingStatus st(VehicleStatus{});
  auto m = st.message();
  m.schema_version = kSchemaVersion + 1;
  auto r = from_wire(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.reason(), "status in schema version " + std::to_string(kSchemaVersion + 1) + " (this side speaks " +
                            std::to_string(kSchemaVersion) + ")");
  m.schema_version = kSchemaVersion;
  m.mode = static_cast<ama_wire_OnboardMode>(17);
  EXPECT_FALSE(from_wire(m).ok());
  m = st.message();
  m.update_phase = static_cast<ama_wire_UpdatePhase>(9);
  EXPECT_FALSE(from_wire(m).ok());

  const OutgoingEvent ev(VehicleEvent{});
  auto e = ev.message();
  e.schema_version = 0;
  EXPECT_NE(from_wire(e).reason().find("event in schema version 0"), std::string::npos);
  const OutgoingTelemetry te(VehicleTelemetry{});
  auto t = te.message();
  t.schema_version = 0;
  EXPECT_NE(from_wire(t).reason().find("telemetry in schema version 0"), std::string::npos);
  const OutgoingPackageAck pa(PackageAnswer{});
  auto a = pa.message();
  a.result = static_cast<ama_wire_AckResult>(40);
  EXPECT_NE(from_wire(a).reason().find("unknown result 40"), std::string::npos);
  a = pa.message();
  a.schema_version = 2;
  EXPECT_NE(from_wire(a).reason().find("package ack in schema version 2"), std::string::npos);
  const OutgoingCommandAck ca(CommandAnswer{});
  auto c = ca.message();
  c.schema_version = 2;
  EXPECT_NE(from_wire(c).reason().find("command ack in schema version 2"), std::string::npos);
  OutgoingCommand oc(CommandMessage{});
  auto k = oc.message();
  k.kind = static_cast<ama_wire_CommandKind>(6);
  EXPECT_EQ(from_wire(k).reason(), "unknown command kind 6");
}

TEST(WireAdapter, UpdatePhasesOfOlderFlightRecordsAreRead) {
  EXPECT_EQ(update_phase_from_string("old_stopped"), UpdatePhase::old_stopped);
  EXPECT_EQ(update_phase_from_string("stopped_old"), UpdatePhase::old_stopped);
  EXPECT_EQ(update_phase_from_string("started_new"), UpdatePhase::new_started);
  EXPECT_EQ(update_phase_from_string("new_started"), UpdatePhase::new_started);
  EXPECT_EQ(update_phase_from_string("later"), std::nullopt);
}

}  // namespace
}  // namespace ama::wire
