// JSON nested 100,000 deep in every file the project reads and in every JSON field of a package:
// refused before anything is built, with the depth and where (docs/wire.md, "Limits").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/module.hpp"
#include "ama/sim/airframe.hpp"
#include "ama/sim/plan.hpp"
#include "ama/sim/simulation.hpp"
#include "ama/sim/world.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/wire/adapter.hpp"
#include "onboard_core.hpp"

namespace {

namespace fs = std::filesystem;
using ama::json_input::kMaxJsonDepth;

constexpr std::size_t kDeep = 100000;
std::string deep_array() { return std::string(kDeep, '[') + std::string(kDeep, ']'); }
// A file whose value at `key` is the deep array: the depth counts from the top of the document.
std::string deep_in(const std::string& key) { return "{\"" + key + "\": " + deep_array() + "}"; }

void expect_depth_error(const std::string& reason, const std::string& what) {
  EXPECT_NE(reason.find("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels"), std::string::npos)
      << what << ": " << reason;
  EXPECT_NE(reason.find("line 1, column "), std::string::npos) << what << ": " << reason;
}

TEST(DeepJson, DepthErrorNamesLineColumnAndByte) {
  EXPECT_FALSE(ama::json_input::depth_error("{\"a\": [[1, 2], {\"b\": []}]}"));
  EXPECT_FALSE(ama::json_input::depth_error(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']')));
  // brackets inside strings (and escaped quotes) do not count
  EXPECT_FALSE(ama::json_input::depth_error("[\"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"]"));
  const auto e = ama::json_input::depth_error("{\n  \"x\":\n" + std::string(kMaxJsonDepth + 5, '['));
  ASSERT_TRUE(e);
  // the first bracket past the limit: object on line 1 is level 1, so level 257 is the 256th '['
  EXPECT_NE(e->find("at line 3, column " + std::to_string(kMaxJsonDepth)), std::string::npos) << *e;
  EXPECT_THROW((void)ama::json_input::parse(deep_array()), ama::json_input::InputError);
  std::string why;
  EXPECT_TRUE(ama::json_input::parse_or_discarded(deep_array(), &why).is_discarded());
  expect_depth_error(why, "parse_or_discarded");
  EXPECT_EQ(ama::json_input::parse_or_discarded("[[1]]")[0][0], 1);
}

TEST(DeepJson, EveryFileReaderRefusesIt) {
  expect_depth_error(ama::controller_from_json(deep_in("states")).reason(), "controller file");
  expect_depth_error(ama::update_from_json(deep_in("update_id")).reason(), "update file");
  expect_depth_error(ama::discretizer::mission_from_json(deep_in("regions")).reason(), "mission file");
  expect_depth_error(ama::station::modules_file_from_json(deep_in("modules")).reason(), "modules file");
  expect_depth_error(ama::sim::parse_world(deep_in("obstacles")).reason(), "world file");
  expect_depth_error(ama::sim::parse_plan(deep_in("waypoints")).reason(), "plan file");
  expect_depth_error(ama::sim::parse_airframe(deep_in("body")).reason(), "airframe file");
  expect_depth_error(ama::onboard::module_package_from_json(deep_in("parameters")).reason(), "stored module");
  expect_depth_error(ama::wire::raw_body_from_json(deep_in("actions")).reason(), "controller document");
}

TEST(DeepJson, ModulePackageParametersAreRefusedByTheDecoder) {
  std::string vehicle = "uav1", id = "grid", kind = "grid_motion", params = deep_in("cells"), empty;
  ama_wire_ModulePackage m{};
  m.vehicle_id = vehicle.data();
  m.module_id = id.data();
  m.schema_version = ama::wire::kSchemaVersion;
  m.sequence_number = 1;
  m.kind = kind.data();
  m.parameters_json = params.data();
  m.signer = empty.data();
  const auto r = ama::wire::from_wire(m);
  ASSERT_FALSE(r.ok());
  expect_depth_error(r.reason(), "module package");
  EXPECT_NE(r.reason().find("module 'grid': parameters_json"), std::string::npos) << r.reason();
  std::string shallow = "{\"cells\": {}}";
  m.parameters_json = shallow.data();
  EXPECT_TRUE(ama::wire::from_wire(m).ok());
}

TEST(DeepJson, OnboardCoreRefusesDeepModuleParametersAndKeepsRunning) {
  const fs::path dir = fs::temp_directory_path() / ("ama_deep_json_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ama::sim::Simulation simulation(ama::sim::WorldSpec{}, ama::sim::SimulationOptions{240.0, 1, false});
  const auto v = simulation.add_vehicle(ama::sim::VehicleSpec{}, ama::sim::load_airframe("large_quad").value());
  ama::sim::SimVehicleLink link(simulation, v);
  {
    ama::onboard::OnboardCore core(link, dir);
    ama::ModuleContent m;
    m.module_id = "deep";
    m.kind = "grid_motion";
    m.parameters_json = deep_in("cells");
    const auto r = core.store_module(m);
    EXPECT_FALSE(r.accepted);
    expect_depth_error(r.reason, "store_module");
    EXPECT_FALSE(fs::exists(dir / "modules" / "deep.json"));
  }
  // A stored module file nested too deep is reported at start and ignored, not a crash.
  fs::create_directories(dir / "modules");
  std::ofstream(dir / "modules" / "deep.json") << deep_in("parameters");
  ama::onboard::OnboardCore again(link, dir);
  ASSERT_EQ(again.load_errors().size(), 1u);
  expect_depth_error(again.load_errors()[0], "stored module at start");
  fs::remove_all(dir);
}

TEST(DeepJson, RenderRefusesADeepFlightRecord) {
  const fs::path dir = fs::temp_directory_path() / ("ama_deep_render_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "flight.json") << deep_in("events");
  const std::string cmd = std::string(AMA_BINARY_DIR) + "/bin/ama-ground render " + (dir / "flight.json").string() +
                          " --modules " + AMA_SOURCE_DIR "/tests/system/data/example3_modules.json" + " -o " +
                          (dir / "out.png").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(dir / "out.txt");
  const std::string out((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) != 0) << out;
  expect_depth_error(out, "render");
  EXPECT_FALSE(fs::exists(dir / "out.png"));
  fs::remove_all(dir);
}

}  // namespace
