#include "ama/discretizer/mission.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/controller_file.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::discretizer {
namespace {

/// Each (mission file, part of the reason): refused with that reason.
void expect_refused(const std::vector<std::pair<std::string, std::string>>& cases) {
  for (const auto& [text, want] : cases) {
    auto m = mission_from_json(text);
    ASSERT_FALSE(m.ok()) << text;
    EXPECT_NE(m.reason().find(want), std::string::npos) << m.reason();
  }
}

const char* kSmall = R"({
  "name": "small",
  "grid": {"columns": 5, "rows": 4, "cell_size": 20, "altitude": 30},
  "blocked": [12],
  "start": 0,
  "regions": {"A": [0], "B": [19], "C": [4], "D": [15],
              "OldNoFly": {"rows": [1, 2], "columns": [3, 4]},
              "NewNoFly": {"rows": [1, 2], "columns": [0, 1]},
              "Mid": [7, 8]},
  "mission": {"controller": "Patrol", "patrol": ["A", "B"], "no_fly": ["OldNoFly"]},
  "update": {"name": "Update", "controller": "NewPatrol", "patrol": ["C", "D"], "no_fly": ["NewNoFly"],
             "transition_no_fly": ["Mid"]}
})";

TEST(Mission, ReadsGridRegionsAndGoals) {
  auto m = mission_from_json(kSmall);
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_EQ(m.value().cells(), 20u);
  EXPECT_EQ(m.value().free_cells(), 19u);
  EXPECT_EQ(m.value().regions.at("OldNoFly"), (std::vector<std::uint32_t>{8, 9, 13, 14}));
  EXPECT_EQ(m.value().regions.at("NewNoFly"), (std::vector<std::uint32_t>{5, 6, 10, 11}));
  ASSERT_EQ(m.value().updates.size(), 1u);
  EXPECT_EQ(m.value().updates[0].transition_no_fly, (std::vector<std::string>{"Mid"}));
}

TEST(Mission, RefusesBadFilesWithTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{", "malformed"},
      {R"({"mission": {}})", "grid"},
      {R"({"grid": {"columns": 2, "rows": 2}, "start": 9, "mission": {"patrol": []}})", "start"},
      {R"({"grid": {"columns": 2, "rows": 2}, "regions": {"A": [7]}, "mission": {"patrol": ["A"]}})", "outside"},
      {R"({"grid": {"columns": 2, "rows": 2}, "regions": {"A": [1]}, "mission": {"patrol": ["Z"]}})",
       "unknown region 'Z'"},
      {R"({"grid": {"columns": 2, "rows": 2}, "regions": {"A": [1]}, "mission": {"patrol": []}})", "at least one"},
  };
  for (const auto& [text, expect] : cases) {
    auto m = mission_from_json(text);
    ASSERT_FALSE(m.ok()) << text;
    EXPECT_NE(m.reason().find(expect), std::string::npos) << m.reason();
  }
}

// Misspelt keys, wrong types, out-of-range values, and a start or goal inside a no-fly zone or a
// blocked cell are errors naming the JSON path(s) (and, for a key, the closest known key).
TEST(Mission, StrictKeysTypesValuesAndGoalsWithTheirPath) {
  const std::string grid = R"("grid": {"columns": 3, "rows": 3}, "regions": {"A": [0], "B": [8], "Z": [4, 8]})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{" + grid + R"(, "mission": {"patrol": ["A"]}, "no_fyl": ["Z"]})",
       "unknown key \"no_fyl\" at $; known keys: \"name\""},
      {"{" + grid + R"(, "mission": {"patrol": ["A"], "no_fyl": ["Z"]}})",
       "unknown key \"no_fyl\" at $.mission; did you mean \"no_fly\"?"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"]}, "udpate": {"patrol": ["B"]}})",
       "unknown key \"udpate\" at $; did you mean \"update\"?"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"]}, "update": {"patrol": ["A"], "transiton_no_fly": []}})",
       "did you mean \"transition_no_fly\"?"},
      {R"({"grid": {"columns": 3, "rows": 3, "cellsize": 4}, "mission": {"patrol": []}})",
       "unknown key \"cellsize\" at $.grid; did you mean \"cell_size\"?"},
      {R"({"grid": {"columns": "3", "rows": 3}, "mission": {"patrol": []}})",
       "expected an integer, found a string at $.grid.columns"},
      {R"({"grid": {"columns": 3, "rows": 3, "cell_size": -2}, "mission": {"patrol": []}})",
       "out of range [0.001, 1000000] at $.grid.cell_size"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"], "no_fly": ["Z", 2]}})",
       "expected a string, found an integer at $.mission.no_fly[1]"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"], "no_fly": ["Y"]}})", "unknown region 'Y' at $.mission.no_fly[0]"},
      {R"({"grid": {"columns": 3, "rows": 3}, "regions": {"A": [0, 9]}, "mission": {"patrol": ["A"]}})",
       "cell 9 is outside the 3x3 grid at $.regions.A[1]"},
      {R"({"grid": {"columns": 3, "rows": 3}, "regions": {"A": {"rows": [0, 3], "columns": [0, 0]}}, "mission": {"patrol": ["A"]}})",
       "at $.regions.A.rows[1]"},
      {R"({"grid": {"columns": 3, "rows": 3}, "blocked": [4], "start": 4, "mission": {"patrol": []}})",
       "start cell 4 at $.start is a blocked cell ($.blocked)"},
      {"{" + grid + R"(, "start": 4, "mission": {"patrol": ["A"], "no_fly": ["Z"]}})",
       "start cell 4 at $.start is inside no-fly region 'Z' ($.mission.no_fly[0])"},
      {"{" + grid + R"(, "mission": {"patrol": ["A", "B"], "no_fly": ["Z"]}})",
       "goal region 'B' at $.mission.patrol[1] lies inside no-fly region 'Z' ($.mission.no_fly[0])"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"]}, "update": {"patrol": ["B"], "no_fly": ["Z"]}})",
       "goal region 'B' at $.update.patrol[0] lies inside no-fly region 'Z' ($.update.no_fly[0])"},
      {"{" + grid + R"(, "mission": {"patrol": ["A"]}, "takeoff": "yes"})",
       "expected a boolean, found a string at $.takeoff"},
  };
  expect_refused(cases);
  // A goal region only partly inside a no-fly zone can still be visited.
  EXPECT_TRUE(mission_from_json(R"({"grid": {"columns": 3, "rows": 3}, "regions": {"A": [0], "B": [7, 8], "Z": [8]},
      "mission": {"patrol": ["A", "B"], "no_fly": ["Z"]}})")
                  .ok());
}

/// One walk through `c` from `s`, each state's moves taken in turn.
std::vector<std::string> walk(const Controller& c, StateId s, int steps) {
  std::vector<std::string> t;
  std::map<StateId, std::size_t> turn;
  for (int i = 0; i < steps; ++i) {
    auto out = c.lts().out(s);
    if (out.empty()) break;
    const auto& e = out[turn[s]++ % out.size()];
    t.push_back(c.alphabet().name(e.label));
    s = e.target;
  }
  return t;
}

std::set<std::string> arrivals_in(const std::vector<std::uint32_t>& cells) {
  std::set<std::string> out;
  for (auto c : cells) out.insert("arrived[" + std::to_string(c) + "]");
  return out;
}

TEST(Mission, ModelSynthesisesAndTheUpdateKeepsEveryRule) {
  auto m = mission_from_json(kSmall);
  ASSERT_TRUE(m.ok());
  auto model = lts::compile_model_text(mission_model(m.value()), "small.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  ASSERT_TRUE(model.ok());
  auto patrol = synthesis::synthesise_in_model(model, "Patrol");
  ASSERT_TRUE(patrol.ok()) << patrol.reason();
  ASSERT_TRUE(patrol.value().realizable) << patrol.value().reason();
  ASSERT_TRUE(ama::synthesis::verified(patrol.value().verification))
      << ama::synthesis::describe(patrol.value().verification);
  auto upd = dcu::synthesise_update_in_model(model, "Update");
  ASSERT_TRUE(upd.ok()) << upd.reason();
  const auto& o = upd.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const auto old_nf = arrivals_in(m.value().regions.at("OldNoFly"));
  const auto new_nf = arrivals_in(m.value().regions.at("NewNoFly"));
  const auto mid = arrivals_in(m.value().regions.at("Mid"));
  const auto& u = *o.update;
  for (StateId s = 0; s < upd.value().old_controller.lts().num_states(); ++s) {
    const auto t = walk(u.update_controller, u.state_map.at(s), 300);
    const auto stop = std::find(t.begin(), t.end(), "stopOldSpec");
    const auto start = std::find(t.begin(), t.end(), "startNewSpec");
    ASSERT_NE(stop, t.end()) << "from " << s;
    ASSERT_NE(start, t.end()) << "from " << s;
    ASSERT_NE(std::find(t.begin(), t.end(), "reconfigure"), t.end()) << "from " << s;
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (it < stop) {
        EXPECT_FALSE(old_nf.count(*it)) << *it << " before stopOldSpec, from " << s;
      }
      if (it > stop && it < start) {
        EXPECT_FALSE(mid.count(*it)) << *it << " during the transition, from " << s;
      }
      if (it > start) {
        EXPECT_FALSE(new_nf.count(*it)) << *it << " after startNewSpec, from " << s;
      }
    }
    const std::vector<std::string> after(start, t.end());
    EXPECT_GE(std::count(after.begin(), after.end(), "arrived[4]"), 2) << "from " << s;
    EXPECT_GE(std::count(after.begin(), after.end(), "arrived[15]"), 2) << "from " << s;
  }
}

// "updates": a chain, each update an updatingController of the one before; strict as "update".
TEST(Mission, AListOfUpdatesIsAChainOfUpdatingControllers) {
  std::string text = kSmall;
  const auto at = text.find("\"update\":");
  text = text.substr(0, at) + R"("updates": [{"name": "First", "controller": "NewPatrol", "patrol": ["C", "D"],
     "no_fly": ["NewNoFly"], "transition_no_fly": ["Mid"]},
    {"name": "Second", "controller": "BackPatrol", "patrol": ["A", "B"], "no_fly": ["OldNoFly"]}]
})";
  auto m = mission_from_json(text);
  ASSERT_TRUE(m.ok()) << m.reason();
  ASSERT_EQ(m.value().updates.size(), 2u);
  EXPECT_EQ(m.value().updates[1].name, "Second");
  const std::string model_text = mission_model(m.value());
  EXPECT_NE(model_text.find("updatingController Second = {\n    oldController = First,"), std::string::npos)
      << model_text;
  EXPECT_NE(model_text.find("oldGoal = NewSpec,\n    newGoal = NewSpec2,"), std::string::npos);
  auto model = lts::compile_model_text(model_text, "chain.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  ASSERT_TRUE(model.ok());
  auto second = dcu::synthesise_update_in_model(model, "Second");
  ASSERT_TRUE(second.ok()) << second.reason();
  ASSERT_TRUE(second.value().outcome.realizable) << second.value().outcome.reason();
  EXPECT_TRUE(ama::synthesis::verified(second.value().outcome.verification))
      << ama::synthesis::describe(second.value().outcome.verification);
  EXPECT_EQ(second.value().old_controller_name, "First");

  const std::string grid =
      R"("grid": {"columns": 3, "rows": 3}, "regions": {"A": [0], "B": [8]}, "mission": {"patrol": ["A"]})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{" + grid + R"(, "update": {"patrol": ["B"]}, "updates": [{"patrol": ["B"]}]})",
       "either $.update or $.updates"},
      {"{" + grid + R"(, "updates": []})", "a non-empty list of updates at $.updates"},
      {"{" + grid + R"(, "updates": [{"patrol": ["B"]}, {"patrol": ["A"], "no_fyl": []}]})",
       "unknown key \"no_fyl\" at $.updates[1]; did you mean \"no_fly\"?"},
      {"{" + grid + R"(, "updates": [{"name": "U", "patrol": ["B"]}, {"name": "U", "patrol": ["A"]}]})",
       "name 'U' at $.updates[1].name is already used at $.updates[0].name"},
  };
  for (const auto& [bad, expect] : cases) {
    auto r = mission_from_json(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.reason().find(expect), std::string::npos) << r.reason();
  }
}

TEST(Mission, ModulesBindEveryActionOfTheModel) {
  auto m = mission_from_json(kSmall);
  ASSERT_TRUE(m.ok());
  const auto j = nlohmann::json::parse(mission_modules(m.value()));
  ASSERT_EQ(j.at("modules").size(), 2u);
  EXPECT_EQ(j["modules"][0]["kind"], "grid_motion");
  EXPECT_EQ(j["modules"][0]["parameters"]["columns"], 5);
  EXPECT_EQ(j["modules"][0]["parameters"]["cell_size"], 20.0);
  EXPECT_EQ(j["modules"][1]["kind"], "flight");
}

TEST(Mission, PaperScenarioS1Has163CellsAndSynthesises) {
  auto text = read_file(AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json");
  ASSERT_TRUE(text.ok());
  auto m = mission_from_json(text.value());
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_EQ(m.value().free_cells(), 163u);
  auto model = lts::compile_model_text(mission_model(m.value()), "s1.lts");
  ASSERT_TRUE(model.ok());
  auto patrol = synthesis::synthesise_in_model(model, "Patrol");
  ASSERT_TRUE(patrol.ok() && patrol.value().realizable) << (patrol.ok() ? patrol.value().reason() : patrol.reason());
  auto upd = dcu::synthesise_update_in_model(model, "Update");
  ASSERT_TRUE(upd.ok()) << upd.reason();
  ASSERT_TRUE(upd.value().outcome.realizable) << upd.value().outcome.reason();
  EXPECT_TRUE(ama::synthesis::verified(upd.value().outcome.verification))
      << ama::synthesis::describe(upd.value().outcome.verification);
}

const char* kCover = R"({
  "name": "cover",
  "grid": {"columns": 6, "rows": 4, "cell_size": 30, "altitude": 40},
  "start": 0,
  "regions": {"A": {"rows": [1, 2], "columns": [1, 4]}, "B": {"rows": [1, 1], "columns": [1, 4]},
              "C": [23, 22]},
  "mission": {"controller": "CoverA", "cover": "A"},
  "update": {"name": "Degrade", "controller": "CoverB", "cover": "B", "always_under_a_mission": true}
})";

TEST(CoverMission, IteratorOverTheCoveredCellsInSerpentineOrderAndOneSensorPerRegion) {
  auto m = mission_from_json(kCover);
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_TRUE(m.value().covers());
  // Rows 1 and 2 of A: row 1 right to left (odd rows run backwards), row 2 left to right.
  EXPECT_EQ(m.value().iterator_locations(), (std::vector<std::uint32_t>{10, 9, 8, 7, 13, 14, 15, 16}));
  const auto modules = nlohmann::json::parse(mission_modules(m.value()));
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& mod : modules.at("modules")) by_id[mod.at("id")] = mod;
  EXPECT_EQ(by_id.at("iterator").at("parameters").at("locations").size(), 8u);
  EXPECT_EQ(by_id.at("sensor_A").at("parameters").at("cells"), nlohmann::json({7, 8, 9, 10, 13, 14, 15, 16}));
  EXPECT_EQ(by_id.at("sensor_B").at("kind"), "region_sensor");
  EXPECT_EQ(modules.at("update_modules").at("bind"), nlohmann::json({"sensor_B"}));
  EXPECT_EQ(modules.at("update_modules").at("unbind"), nlohmann::json({"sensor_A"}));
}

TEST(CoverMission, BothControllersSynthesiseAndTheUpdateStartsBeforeTheNextMove) {
  auto m = mission_from_json(kCover);
  ASSERT_TRUE(m.ok()) << m.reason();
  auto model = lts::compile_model_text(mission_model(m.value()), "cover.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  ASSERT_TRUE(model.ok());
  auto cover = synthesis::synthesise_in_model(model, "CoverA");
  ASSERT_TRUE(cover.ok()) << cover.reason();
  ASSERT_TRUE(cover.value().realizable) << cover.value().reason();
  ASSERT_TRUE(ama::synthesis::verified(cover.value().verification))
      << ama::synthesis::describe(cover.value().verification);
  auto upd = dcu::synthesise_update_in_model(model, "Degrade");
  ASSERT_TRUE(upd.ok()) << upd.reason();
  const auto& o = upd.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  // From every state of the old controller: startNewSpec before any go.next or return_to_launch,
  // never stopOldSpec before startNewSpec, and no go.next into a location B's sensor said no to.
  const auto& u = *o.update;
  for (StateId s = 0; s < upd.value().old_controller.lts().num_states(); ++s) {
    const auto t = walk(u.update_controller, u.state_map.at(s), 300);
    const auto start = std::find(t.begin(), t.end(), "startNewSpec");
    const auto stop = std::find(t.begin(), t.end(), "stopOldSpec");
    ASSERT_NE(start, t.end()) << "from " << s;
    ASSERT_NE(stop, t.end()) << "from " << s;
    EXPECT_LE(start - t.begin(), stop - t.begin()) << "from " << s;
    const auto move = std::find_if(t.begin(), t.end(),
                                   [](const std::string& a) { return a == "go.next" || a == "return_to_launch"; });
    EXPECT_LT(start - t.begin(), move - t.begin()) << "from " << s;
  }
}

TEST(CoverMission, RefusesMixedKindsWithThePath) {
  const std::string head = R"({"grid": {"columns": 3, "rows": 3}, "regions": {"A": [0, 1], "B": [4], "Z": [8]}, )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + R"("mission": {"cover": "A", "patrol": ["B"]}})", "covers a region or patrols regions, not both"},
      {head + R"("mission": {"cover": "Q"}})", "unknown region 'Q' at $.mission.cover"},
      {head + R"("mission": {"cover": "A"}, "update": {"patrol": ["B"]}})",
       "the update of a cover mission is a cover mission"},
      {head + R"("mission": {"patrol": ["A"]}, "update": {"cover": "B"}})",
       "the update of a patrol mission is a patrol mission"},
      {head + R"("mission": {"patrol": ["A"]}, "update": {"patrol": ["B"], "reset_iterator": true}})",
       "only a cover mission's update has this transition option at $.update.reset_iterator"},
      {head + R"("mission": {"cover": "A"}, "update": {"cover": "B", "transition_no_fly": ["Z"]}})",
       "no transition_no_fly at $.update.transition_no_fly"},
      {head + R"("mission": {"cover": "A"}, "updates": [{"cover": "B"}, {"cover": "A"}]})",
       "a cover mission has one update"},
      {head + R"("mission": {"controller": "ITERATOR", "cover": "A"}})", "is a name the model of the mission uses"},
      {head + R"("mission": {"deliver": [{"payload": "p1", "from": "A", "to": "Q"}]}})",
       "unknown region 'Q' at $.mission.deliver[0].to"},
      {head +
           R"("mission": {"deliver": [{"payload": "p1", "from": "A", "to": "B"}, {"payload": "p1", "from": "B", "to": "A"}]}})",
       "payload 'p1' is delivered twice at $.mission.deliver[1].payload"},
      {head + R"("mission": {"deliver": [{"payload": "p 1", "from": "A", "to": "B"}]}})",
       "a payload type is an identifier"},
      {head + R"("mission": {"deliver": [{"payload": "p1", "from": "A", "to": "B"}]}, "update": {"patrol": ["B"]}})",
       "the update of a delivery is a delivery"},
      {head +
           R"("mission": {"deliver": [{"payload": "p1", "from": "A", "to": "B"}]}, "update": {"deliver": [{"payload": "p2", "from": "A", "to": "B"}], "prompt": true}})",
       "a delivery's update takes always_under_a_mission only"},
      {head + R"("mission": {"patrol": ["A"], "no_empty_trips": true}})", "only a delivery has no_empty_trips"},
      {head + R"("battery": {"return_below_pct": 30}, "mission": {"patrol": ["A"]}})",
       "a battery threshold is for a cover mission"},
      {head + R"("battery": {"return_below_pct": 130}, "mission": {"cover": "A"}})", "$.battery.return_below_pct"},
      {head + R"("battery": {"below": 30}, "mission": {"cover": "A"}})", "$.battery"},
  };
  expect_refused(cases);
}

const char* kLookout = R"({
  "name": "lookout",
  "grid": {"columns": 7, "rows": 5, "cell_size": 30, "altitude": 70},
  "blocked": [17],
  "start": 0,
  "regions": {"A": {"rows": [0, 2], "columns": [0, 2]}, "B": [6, 13], "C": {"rows": [3, 4], "columns": [4, 6]}},
  "mission": {"controller": "Lookout", "lookout": ["A", "B"]},
  "update": {"name": "Fire", "controller": "CoverC", "cover": "C", "hold_in_transition": true,
             "reconfigure_after_start": true, "reset_iterator": true, "camera_down": true}
})";

TEST(LookoutMission, PostsAtTheRegionsCentresAndTheCameraBoundAtTheReconfigure) {
  auto m = mission_from_json(kLookout);
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_TRUE(m.value().looks_out());
  EXPECT_FALSE(m.value().covers());
  EXPECT_EQ(m.value().post_of("A"), 8u);  // the middle of the 3 x 3 block
  EXPECT_EQ(m.value().post_of("B"), 6u);  // two cells: the first of the nearest
  EXPECT_EQ(m.value().iterator_locations(), (std::vector<std::uint32_t>{27, 26, 25, 32, 33, 34}));
  const auto modules = nlohmann::json::parse(mission_modules(m.value()));
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& mod : modules.at("modules")) by_id[mod.at("id")] = mod;
  EXPECT_EQ(by_id.at("spin").at("kind"), "spin");
  EXPECT_EQ(by_id.at("camera").at("kind"), "gimbal");
  EXPECT_EQ(by_id.at("camera").at("parameters").at("on_bind_deg"), -90.0);
  EXPECT_EQ(by_id.at("sensor_C").at("parameters").at("cells"), nlohmann::json({25, 26, 27, 32, 33, 34}));
  EXPECT_EQ(modules.at("update_modules").at("bind"), nlohmann::json({"camera"}));
  EXPECT_TRUE(modules.at("update_modules").at("unbind").empty());
  // Without an update: the posts and the spin only.
  auto plain = mission_from_json(R"({"grid": {"columns": 4, "rows": 1}, "regions": {"A": [0], "B": [3]},
      "mission": {"lookout": ["A", "B"], "spin": false}})");
  ASSERT_TRUE(plain.ok()) << plain.reason();
  const auto text = mission_model(plain.value());
  EXPECT_EQ(text.find("ITERATOR"), std::string::npos);
  EXPECT_EQ(text.find("spin"), std::string::npos);
  auto model = lts::compile_model_text(text, "plain.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  auto c = synthesis::synthesise_in_model(model, "Mission");
  ASSERT_TRUE(c.ok()) << c.reason();
  EXPECT_TRUE(c.value().realizable) << c.value().reason();
}

TEST(LookoutMission, LooksOutWithSpinsAndTheUpdateKeepsThetaOneTwoThree) {
  auto m = mission_from_json(kLookout);
  ASSERT_TRUE(m.ok()) << m.reason();
  auto model = lts::compile_model_text(mission_model(m.value()), "lookout.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  ASSERT_TRUE(model.ok());
  auto look = synthesis::synthesise_in_model(model, "Lookout");
  ASSERT_TRUE(look.ok()) << look.reason();
  ASSERT_TRUE(look.value().realizable) << look.value().reason();
  ASSERT_TRUE(ama::synthesis::verified(look.value().verification))
      << ama::synthesis::describe(look.value().verification);
  // The old mission goes to both posts and spins at each before leaving it.
  const auto& old = *look.value().controller;
  const auto t = walk(old, old.lts().initial(), 60);
  bool spun = true;
  std::set<std::string> posts;
  for (const auto& a : t) {
    if (a == "go[8]" || a == "go[6]") {
      EXPECT_TRUE(spun) << "left a post without a spin";
      spun = false;
    }
    if (a == "spin_done") spun = true;
    if (a == "arrived[8]" || a == "arrived[6]") posts.insert(a);
    EXPECT_NE(a, "go.next");
  }
  EXPECT_EQ(posts.size(), 2u);
  auto upd = dcu::synthesise_update_in_model(model, "Fire");
  ASSERT_TRUE(upd.ok()) << upd.reason();
  const auto& o = upd.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const auto& u = *o.update;
  const std::set<std::string> moves_or_senses{"go.next",  "go[8]",       "go[6]",       "spin",
                                              "has_next", "remove_next", "is_next_in_C"};
  for (StateId s = 0; s < upd.value().old_controller.lts().num_states(); ++s) {
    const auto w = walk(u.update_controller, u.state_map.at(s), 400);
    const auto stop = std::find(w.begin(), w.end(), "stopOldSpec");
    const auto start = std::find(w.begin(), w.end(), "startNewSpec");
    const auto reconf = std::find(w.begin(), w.end(), "reconfigure");
    ASSERT_NE(start, w.end()) << "from " << s;
    ASSERT_NE(stop, w.end()) << "from " << s;
    ASSERT_NE(reconf, w.end()) << "from " << s;
    // Theta_1: nothing moves nor senses between stopOldSpec and startNewSpec.
    if (stop < start) {
      for (auto i = stop; i != start; ++i) EXPECT_FALSE(moves_or_senses.count(*i)) << *i << " from " << s;
    }
    // Theta_2: the reconfigure after startNewSpec; Theta_3: the iterator reset right before it.
    EXPECT_LT(start, reconf) << "from " << s;
    const auto reset = std::find(w.begin(), start, "reset_iterator");
    EXPECT_NE(reset, start) << "from " << s;
    for (auto i = reset; i != start; ++i) EXPECT_NE(*i, "has_next") << "from " << s;
    // After it: C covered (every location removed), no post, no spin, then home.
    const auto after = std::vector<std::string>(start, w.end());
    EXPECT_EQ(std::count(after.begin(), after.end(), "remove_next"), 6) << "from " << s;
    for (const auto& a : after) EXPECT_TRUE(a != "go[8]" && a != "go[6]" && a != "spin") << a << " from " << s;
    EXPECT_NE(std::find(after.begin(), after.end(), "landed"), after.end()) << "from " << s;
  }
}

TEST(LookoutMission, RefusesWrongKindsAndOptionsWithThePath) {
  const std::string head = R"({"grid": {"columns": 3, "rows": 3}, "regions": {"A": [0, 1], "B": [4], "Z": [8]}, )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + R"("mission": {"lookout": ["A"], "patrol": ["B"]}})", "looks out, covers a region or patrols regions"},
      {head + R"("mission": {"lookout": []}})", "a non-empty list of regions"},
      {head + R"("mission": {"lookout": ["A", "A"]}})", "region 'A' is listed twice at $.mission.lookout[1]"},
      {head + R"("mission": {"lookout": ["Q"]}})", "unknown region 'Q' at $.mission.lookout[0]"},
      {head + R"("mission": {"patrol": ["A"], "spin": true}})",
       R"(only a lookout mission spins (give "lookout") at $.mission.spin)"},
      {head + R"("mission": {"lookout": ["A"]}, "update": {"patrol": ["B"]}})",
       "the update of a lookout mission is a cover mission"},
      {head + R"("mission": {"lookout": ["A"]}, "update": {"cover": "B", "reconfigure_when_sensors_idle": true}})",
       "no sensor changes at the reconfigure at $.update.reconfigure_when_sensors_idle"},
      {head + R"("mission": {"lookout": ["A"]}, "update": {"cover": "B", "camera_down": 1}})", "$.update.camera_down"},
      {head + R"("mission": {"patrol": ["A"]}, "update": {"patrol": ["B"], "camera_down": true}})",
       "only a cover mission's update has this transition option at $.update.camera_down"},
      {head + R"("mission": {"lookout": ["A"]}, "updates": [{"cover": "B"}, {"cover": "Z"}]})",
       "a lookout mission has one update"},
      {head + R"("mission": {"controller": "OffPost", "lookout": ["A"]}})", "is a name the model of the mission uses"},
  };
  expect_refused(cases);
}

TEST(SurveyMission, TheSearchIsLowWithTheCameraDownAndLandsOnlyOnTheFind) {
  auto m = mission_from_json(R"({"grid": {"columns": 3, "rows": 2, "cell_size": 10, "altitude": 20},
      "regions": {"All": {"rows": [0, 1], "columns": [0, 2]}},
      "mission": {"controller": "Patrol", "survey": "All"},
      "update": {"name": "Rescue", "controller": "Search", "search": "All", "altitude": 4, "speed": 3}})");
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_TRUE(m.value().surveys());
  const auto modules = nlohmann::json::parse(mission_modules(m.value()));
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& mod : modules.at("modules")) by_id[mod.at("id")] = mod;
  EXPECT_EQ(by_id.at("motion").at("parameters").at("altitude"), 20.0);
  EXPECT_EQ(by_id.at("motion_low").at("parameters").at("altitude"), 4.0);
  EXPECT_EQ(by_id.at("motion_low").at("parameters").at("speed"), 3.0);
  EXPECT_EQ(by_id.at("flight").at("parameters").at("heights"), nlohmann::json({4.0, 20.0}));
  EXPECT_EQ(by_id.at("red").at("kind"), "red_detector");
  EXPECT_EQ(modules.at("update_modules").at("bind"), nlohmann::json({"motion_low", "camera", "red"}));
  EXPECT_EQ(modules.at("update_modules").at("unbind"), nlohmann::json({"motion"}));
  auto model = lts::compile_model_text(mission_model(m.value()), "survey.lts");
  for (const auto& d : model.diagnostics()) ADD_FAILURE() << spec::format(d);
  ASSERT_TRUE(model.ok());
  auto patrol = synthesis::synthesise_in_model(model, "Patrol");
  ASSERT_TRUE(patrol.ok()) << patrol.reason();
  ASSERT_TRUE(patrol.value().realizable) << patrol.value().reason();
  auto upd = dcu::synthesise_update_in_model(model, "Rescue");
  ASSERT_TRUE(upd.ok()) << upd.reason();
  const auto& o = upd.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  // From every old state: between stopOldSpec and startNewSpec only height changes, no move before
  // the reconfigure; land only right after red_found.
  const auto& u = *o.update;
  for (StateId s = 0; s < upd.value().old_controller.lts().num_states(); ++s) {
    const auto w = walk(u.update_controller, u.state_map.at(s), 300);
    const auto stop = std::find(w.begin(), w.end(), "stopOldSpec");
    const auto start = std::find(w.begin(), w.end(), "startNewSpec");
    const auto reconf = std::find(w.begin(), w.end(), "reconfigure");
    ASSERT_TRUE(stop != w.end() && start != w.end() && reconf != w.end()) << "from " << s;
    for (auto i = std::min(stop, start); i != std::max(stop, start); ++i)
      EXPECT_TRUE(i->rfind("go[", 0) != 0 && *i != "process_image" && *i != "land") << *i << " from " << s;
    for (auto i = stop; i < reconf; ++i) EXPECT_NE(i->rfind("go[", 0), 0u) << *i << " from " << s;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (w[i] == "land") {
        const auto last = std::find(w.rbegin() + static_cast<std::ptrdiff_t>(w.size() - i), w.rend(), "red_found");
        EXPECT_NE(last, w.rend()) << "land without a find, from " << s;
      }
  }
  const std::string head =
      R"({"grid": {"columns": 3, "rows": 3, "altitude": 20}, "regions": {"A": [0, 1], "B": [4]}, )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + R"("mission": {"survey": "A", "patrol": ["B"]}})", "surveys, searches, covers a region or patrols"},
      {head + R"("mission": {"survey": "Q"}})", "unknown region 'Q' at $.mission.survey"},
      {head + R"("mission": {"survey": "A"}, "update": {"patrol": ["B"]}})",
       "the update of a survey mission is a search"},
      {head + R"("mission": {"patrol": ["A"]}, "update": {"search": "B"}})",
       "only the update of a survey mission searches"},
      {head + R"("mission": {"survey": "A"}, "update": {"search": "B", "altitude": 30}})", "$.update.altitude"},
      {head + R"("mission": {"survey": "A"}, "update": {"search": "B", "prompt": true}})",
       "a search's transition is fixed"},
      {head + R"("mission": {"patrol": ["A"]}, "update": {"patrol": ["B"], "altitude": 3}})",
       "only a search has its own height and speed at $.update.altitude"},
      {head + R"("mission": {"controller": "AT3_1", "survey": "A"}})", "is a name the model of the mission uses"},
  };
  expect_refused(cases);
}

TEST(Mission, RegionsAndBlockedCellsAsPolygonsAndBitmaps) {
  // A 4 x 3 grid of 10 m cells from (0, 0): cell centres at x = 5, 15, 25, 35 and y = 5, 15, 25.
  auto m = mission_from_json(R"({"grid": {"columns": 4, "rows": 3, "cell_size": 10},
      "blocked": {"bitmap": ["....", ".#..", "...."]},
      "regions": {"Tri": {"polygon": [[0, 0], [22, 0], [0, 22]]},
                  "Map": {"bitmap": ["#..x", "....", "1..."]}},
      "mission": {"patrol": ["Tri", "Map"]}})");
  ASSERT_TRUE(m.ok()) << m.reason();
  EXPECT_FALSE(m.value().free[5]);  // row 1 (the middle string), column 1
  EXPECT_EQ(m.value().free_cells(), 11u);
  // Centres (5,5), (15,5), (5,15) are inside the triangle; (15,15) is on the far side of its hypotenuse.
  EXPECT_EQ(m.value().regions.at("Tri"), (std::vector<std::uint32_t>{0, 1, 4}));
  // The first string is the northernmost row (row 2): cells 8 and 11; the last is row 0: cell 0.
  EXPECT_EQ(m.value().regions.at("Map"), (std::vector<std::uint32_t>{0, 8, 11}));
  const std::string head = R"({"grid": {"columns": 4, "rows": 3, "cell_size": 10}, "mission": {"patrol": ["R"]}, )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + R"("regions": {"R": {"polygon": [[0, 0], [1, 1]]}}})", "at least 3 [x, y] points at $.regions.R.polygon"},
      {head + R"("regions": {"R": {"polygon": [[100, 100], [110, 100], [100, 110]]}}})",
       "the polygon holds the centre of no cell"},
      {head + R"("regions": {"R": {"bitmap": ["....", "...."]}}})", "a list of 3 strings"},
      {head + R"("regions": {"R": {"bitmap": ["....", "...", "...."]}}})",
       "a row of 3 characters; the grid has 4 columns at $.regions.R.bitmap[1]"},
      {head + R"("regions": {"R": {"bitmap": ["....", "..?.", "...."]}}})", "character '?' at column 2"},
      {head + R"("regions": {"R": {"polygon": [[0, 0], [9, 0], [0, 9]], "rows": [0, 1]}}})", "$.regions.R"},
      {head + R"("regions": {"R": "cells"}})", "{\"polygon\": [[x, y], ...]} or {\"bitmap\""},
  };
  expect_refused(cases);
}

}  // namespace
}  // namespace ama::discretizer
