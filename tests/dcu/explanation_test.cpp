// Unrealizable controllers and updates say which requirement is to blame, in model vocabulary:
// a goal inside a no-fly zone names the goal, its cell fluent and the no-fly property.
#include <gtest/gtest.h>

#include "ama/dcu/model_update.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::dcu {
namespace {

const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/nofly_goal.lts";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Explanation, AGoalInsideANoFlyZoneNamesBoth) {
  auto model = lts::compile_model_file(kModel);
  ASSERT_TRUE(model.ok());
  auto r = synthesis::synthesise_in_model(model, "NewC");
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_FALSE(r.value().realizable);
  const auto why = r.value().reason();
  EXPECT_TRUE(has(why, "VisitFar")) << why;
  EXPECT_TRUE(has(why, "At[3]")) << why;
  EXPECT_TRUE(has(why, "NoFly3")) << why;
  EXPECT_FALSE(has(why, "VisitHome (")) << "the goal that can be met is not blamed: " << why;
}

TEST(Explanation, AnUpdateWhoseNewGoalIsInsideTheNewNoFlyZoneBlamesTheGoalNotTheCompletion) {
  auto model = lts::compile_model_file(kModel);
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "Upd");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  EXPECT_FALSE(o.realizable);
  const auto why = o.reason();
  EXPECT_EQ(why.rfind("(3) new mission liveness", 0), 0u) << why;
  EXPECT_TRUE(has(why, "VisitFar (At[3])")) << why;
  EXPECT_TRUE(has(why, "NoFly3")) << why;
}

TEST(Explanation, RealizableAndUnexplainableGamesGiveNoCulprit) {
  auto model = lts::compile_model_file(kModel);
  ASSERT_TRUE(model.ok());
  auto spec = synthesis::game_spec_from_model(model, "OldC");
  ASSERT_TRUE(spec.ok()) << spec.reason();
  EXPECT_TRUE(synthesis::diagnose_unrealizable(spec.value()).empty());
}

}  // namespace
}  // namespace ama::dcu
