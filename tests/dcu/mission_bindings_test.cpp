// The missions the repository flies (demo, flight tests) with their modules files: every
// controllable action that the deployed controller and the update controller C' take is
// performed by a module or is logical (what `deploy` and `update` check before publishing), and
// none of them can cycle forever through actions that take no time on board.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ama/dcu/model_update.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/station/zero_time.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama {
namespace {

struct Mission {
  const char* model;
  const char* modules;
  const char* update;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

TEST(MissionBindings, EveryControllableActionIsPerformedAndNoZeroTimeLoop) {
  const std::vector<Mission> missions{
      {"tests/dcu/models/example3_surveillance.lts", "tests/system/data/example3_modules.json", "UpdBottom"},
      {"tests/dcu/models/example1_delivery.lts", "tests/system/data/example1_modules.json", "Upd"},
      {"tests/dcu/models/example2_reconfiguring_delivery.lts", "tests/system/data/example2_modules.json", "Upd"},
      {"tests/system/models/s3_lookout_to_cover.lts", "tests/system/data/s3_modules.json", "Upd"},
      {"tests/system/models/s4_search_and_rescue.lts", "tests/system/data/s4_modules.json", "Upd"},
      {"tests/system/models/s4_search_and_rescue_48.lts", "tests/system/data/s4_48_modules.json", "Upd"},
  };
  for (const auto& m : missions) {
    SCOPED_TRACE(m.model);
    const std::string root = AMA_SOURCE_DIR "/";
    auto modules = station::read_modules_file(root + m.modules);
    ASSERT_TRUE(modules.ok()) << modules.reason();
    auto model = lts::compile_model_file(root + m.model);
    ASSERT_TRUE(model.ok());
    auto old = synthesis::synthesise_in_model(model, "OldController");
    ASSERT_TRUE(old.ok() && old.value().realizable) << (old.ok() ? old.value().reason() : old.reason());
    const Controller deployed = station::with_bindings(*old.value().controller, modules.value());
    EXPECT_EQ(join(station::unperformed_actions(deployed, modules.value())), "");
    const auto old_loop = station::zero_time_loop(deployed, &modules.value());
    EXPECT_FALSE(old_loop.has_value()) << join(*old_loop);

    auto fresh = lts::compile_model_file(root + m.model);
    dcu::ModelUpdateOptions options;
    options.deployed = &deployed;
    auto upd = dcu::synthesise_update_in_model(fresh, m.update, options);
    ASSERT_TRUE(upd.ok()) << upd.reason();
    ASSERT_TRUE(upd.value().outcome.realizable && upd.value().outcome.update) << upd.value().outcome.reason();
    const Controller c2 = station::with_update_bindings(upd.value().outcome.update->update_controller, modules.value());
    EXPECT_EQ(join(station::unperformed_actions(c2, modules.value())), "");
    const auto new_loop = station::zero_time_loop(c2, &modules.value());
    EXPECT_FALSE(new_loop.has_value()) << join(*new_loop);
  }
}

}  // namespace
}  // namespace ama
