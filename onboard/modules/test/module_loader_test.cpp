#include "ama/onboard/module_loader.hpp"

#include <gtest/gtest.h>

#include "fake_vehicle.hpp"
#include "module_harness.hpp"
#include "onboard_test_controllers.hpp"
#include "test_controllers.hpp"

namespace ama::onboard {
namespace {

using test::FakeVehicle;
using test::Harness;

ModulePackage pkg(std::string id, std::string kind, nlohmann::json params = nlohmann::json::object()) {
  return ModulePackage{std::move(id), std::move(kind), std::move(params), {}};
}

TEST(ModulePackage, JsonRoundTripAndErrors) {
  ModulePackage p = pkg("sensor_a", "region_sensor", {{"region", "A"}, {"cells", {1, 2}}});
  p.payload = {1, 2, 255};
  const auto back = module_package_from_json(module_package_to_json(p));
  ASSERT_TRUE(back) << back.reason();
  EXPECT_EQ(back.value().id, "sensor_a");
  EXPECT_EQ(back.value().kind, "region_sensor");
  EXPECT_EQ(back.value().parameters, p.parameters);
  EXPECT_EQ(back.value().payload, p.payload);
  EXPECT_FALSE(module_package_from_json("{"));
  EXPECT_FALSE(module_package_from_json(R"({"kind": "spin"})"));
  EXPECT_FALSE(module_package_from_json(R"({"id": "s", "kind": "spin", "payload": [300]})"));
}

TEST(ModuleLoader, StoreValidatesParameters) {
  ModuleLoader l;
  EXPECT_TRUE(l.store(pkg("spin", "spin")));
  EXPECT_FALSE(l.store(pkg("bad", "region_sensor")));
  EXPECT_FALSE(l.store(pkg("bad", "no_such_kind")));
  EXPECT_FALSE(l.store(pkg("names", "spin", {{"names", 3}})));
  EXPECT_EQ(l.stored(), std::vector<std::string>{"spin"});
}

TEST(ModuleLoader, ReconfigureBindsAndUnbindsInOneStep) {
  FakeVehicle v;
  Harness h(v);
  ModuleLoader l;
  ASSERT_TRUE(l.store(pkg("iter", "iterator", {{"locations", {3, 4}}})));
  ASSERT_TRUE(l.store(pkg("sensor_a", "region_sensor", {{"region", "A"}, {"cells", {3}}})));
  ASSERT_TRUE(l.store(pkg("sensor_b", "region_sensor", {{"region", "B"}, {"cells", {4}}})));
  ASSERT_TRUE(l.bind_exactly({"iter", "sensor_a"}, h.context));
  EXPECT_EQ(l.bound(), (std::vector<std::string>{"iter", "sensor_a"}));
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(3));  // the iterator published on bind
  EXPECT_EQ(l.start("sensor_a", "is_next_in_A", h.context).events, std::vector<std::string>{"yes_next_in_A"});

  // A reconfiguration naming a module that was never stored changes nothing.
  const auto bad = l.reconfigure({"sensor_b", "sensor_c"}, {"sensor_a"}, h.context);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.reason().find("sensor_c"), std::string::npos);
  EXPECT_EQ(l.bound(), (std::vector<std::string>{"iter", "sensor_a"}));

  ASSERT_TRUE(l.reconfigure({"sensor_b"}, {"sensor_a"}, h.context));
  EXPECT_EQ(l.bound(), (std::vector<std::string>{"iter", "sensor_b"}));
  EXPECT_FALSE(l.start("sensor_a", "is_next_in_A", h.context).ok);
  EXPECT_EQ(l.start("sensor_b", "is_next_in_B", h.context).events, std::vector<std::string>{"no_next_in_B"});
  // The iterator kept its state across the reconfiguration (it was not rebound).
  (void)l.start("iter", "remove_next", h.context);
  ASSERT_TRUE(l.reconfigure({"sensor_a"}, {}, h.context));
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(4));
  // Bound in both lists: restarted from its package (the iterator starts over).
  ASSERT_TRUE(l.reconfigure({"iter"}, {"iter"}, h.context));
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(3));
}

TEST(ModuleLoader, NamesTranslateBothWays) {
  FakeVehicle v;
  Harness h(v);
  ModuleLoader l;
  ASSERT_TRUE(l.store(
      pkg("iter", "iterator", {{"locations", {1}}, {"names", {{"has_next", "has.next?"}, {"yes_next", "y.next"}}}})));
  ASSERT_TRUE(l.store(pkg("motion", "grid_motion",
                          {{"cell_size", 5},
                           {"columns", 2},
                           {"rows", 2},
                           {"altitude", 4},
                           {"names", {{"go", "move"}, {"arrived", "at"}}}})));
  ASSERT_TRUE(l.bind_exactly({"iter", "motion"}, h.context));
  EXPECT_TRUE(l.performs("iter", "has.next?"));
  EXPECT_FALSE(l.performs("iter", "has_next_not"));
  EXPECT_EQ(l.start("iter", "has.next?", h.context).events, std::vector<std::string>{"y.next"});
  EXPECT_TRUE(l.performs("motion", "move[3]"));
  FakeVehicle& fv = v;
  fv.mutable_state().armed = true;
  fv.mutable_state().landed = false;
  fv.mutable_state().position = {0, 0, 4};
  ASSERT_TRUE(l.start("motion", "move[3]", h.context).ok);
  std::vector<ModuleReport> reports;
  for (int i = 0; i < 200 && reports.empty(); ++i) {
    h.step();
    l.poll(h.context, reports);
  }
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].module, "motion");
  EXPECT_EQ(reports[0].name, "at[3]");
  EXPECT_FALSE(reports[0].fault);
}

TEST(ModuleLoader, StartOnUnboundModuleFails) {
  FakeVehicle v;
  Harness h(v);
  ModuleLoader l;
  ASSERT_TRUE(l.store(pkg("spin", "spin")));
  const auto r = l.start("spin", "spin", h.context);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.fault.find("not bound"), std::string::npos);
  ASSERT_TRUE(l.bind_exactly({"spin"}, h.context));
  EXPECT_FALSE(l.start("spin", "jump", h.context).ok);
}

TEST(BindingTable, MapsActionsToModules) {
  const auto c = test::flying_patrol(2);
  const BindingTable t(c);
  EXPECT_EQ(t.modules(), (std::vector<std::string>{"flight", "motion"}));
  ASSERT_NE(t.module_of(*c.alphabet().find("go[1]")), nullptr);
  EXPECT_EQ(*t.module_of(*c.alphabet().find("go[1]")), "motion");
  EXPECT_EQ(*t.module_of(*c.alphabet().find("takeoff_done")), "flight");
  const auto bare = ama::test::patrol_controller(2);
  EXPECT_EQ(BindingTable(bare).module_of(0), nullptr);
}

TEST(BindingTable, InheritsOnlyWhatTheControllerDoesNotBind) {
  auto c = test::make_controller("U", {{"go[0]", true}, {"arrived[0]", false}, {"spin", true}}, 1, 0, {},
                                 {{"spin", "spin"}, {"go[0]", "motion2"}});
  const std::vector<ActionBinding> old{{"go[0]", "motion"}, {"arrived[0]", "motion"}, {"land", "flight"}};
  const BindingTable t(c, old);
  EXPECT_EQ(*t.module_of(*c.alphabet().find("go[0]")), "motion2");      // its own
  EXPECT_EQ(*t.module_of(*c.alphabet().find("arrived[0]")), "motion");  // inherited
  EXPECT_EQ(*t.module_of(*c.alphabet().find("spin")), "spin");
  EXPECT_EQ(t.modules(), (std::vector<std::string>{"motion", "motion2", "spin"}));  // not flight: no "land" in c
  EXPECT_EQ(t.bindings().size(), 3u);
}

TEST(BindingTable, AnActionOfTwoModulesIsPerformedByTheBoundOne) {
  auto c = test::make_controller(
      "U", {{"go[5]", true}, {"arrived[5]", false}}, 1, 0, {},
      {{"go[5]", "motion"}, {"go[5]", "motion_new"}, {"arrived[5]", "motion"}, {"arrived[5]", "motion_new"}});
  const BindingTable t(c);
  const LabelId go5 = *c.alphabet().find("go[5]");
  EXPECT_TRUE(t.binds(go5, "motion"));
  EXPECT_TRUE(t.binds(go5, "motion_new"));
  EXPECT_FALSE(t.binds(go5, "spin"));
  FakeVehicle v;
  Harness h(v);
  ModuleLoader l;
  ASSERT_TRUE(l.store(pkg("motion", "spin")));
  ASSERT_TRUE(l.store(pkg("motion_new", "spin")));
  ASSERT_TRUE(l.bind_exactly({"motion"}, h.context));
  EXPECT_EQ(*t.performer_of(go5, l), "motion");
  ASSERT_TRUE(l.reconfigure({"motion_new"}, {"motion"}, h.context));
  EXPECT_EQ(*t.performer_of(go5, l), "motion_new");
  ASSERT_TRUE(l.bind_exactly({}, h.context));
  EXPECT_EQ(*t.performer_of(go5, l), "motion");  // none bound: the first, whose absence is the fault
}

}  // namespace
}  // namespace ama::onboard
