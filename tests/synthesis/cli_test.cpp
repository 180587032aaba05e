// ama-ground synth / verify on corpus models: exit codes, JSON keys, and verify on what synth wrote.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_ground.hpp"

namespace {

namespace fs = std::filesystem;

using ama::test::Run;
Run run(const std::string& args) { return ama::test::run_ground(args, "2>/dev/null"); }

std::string corpus(const std::string& rel) { return std::string(AMA_SHARED_DIR) + "/corpus/mtsa/gr1/" + rel; }

TEST(SynthCli, RealizableJsonThenVerify) {
  const fs::path out = fs::temp_directory_path() / "ama_synth_cli_test_ctrl.json";
  fs::remove(out);
  const auto r = run("synth " + corpus("realizable/GR1Test45.lts") + " --json -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("result"), "realizable");
  EXPECT_GT(j.at("game_states").get<int>(), 0);
  EXPECT_GT(j.at("controller_states").get<int>(), 0);
  EXPECT_TRUE(j.contains("seconds"));
  EXPECT_TRUE(j.contains("peak_rss_mb"));
  EXPECT_TRUE(j.contains("reason"));
  ASSERT_TRUE(fs::exists(out));
  const auto v =
      run("verify " + corpus("realizable/GR1Test45.lts") + " --controller DirectedController " + out.string());
  EXPECT_EQ(v.status, 0) << v.out;
  // The same file against a model with other controllable actions fails a named check.
  const auto bad =
      run("verify " + corpus("unrealizable/GR1Test11.lts") + " --controller DirectedController " + out.string());
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("failed"), std::string::npos);
  fs::remove(out);
}

TEST(SynthCli, InterchangeablePartsAreToldAndTheirControllerVerifiedOrNotWrittenPastTheLimit) {
  // CM-3-3: the cats and the mice explored as one; the controller unfolded onto the parts' own
  // states, written, and verified by `verify` from the model. Past --max-controller only its size
  // over the classes: -o is then an error and no file is written.
  const std::string model = std::string(AMA_SHARED_DIR) + "/corpus/mtsa/dcs/CM-3-3.fsp";
  const fs::path out = fs::temp_directory_path() / "ama_synth_cli_test_sym.json";
  fs::remove(out);
  const auto r = run("synth " + model + " --controller DirectedController --json -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("symmetry"),
            "3 interchangeable parts (cat[0].move[0] ... cat[2].move[0]), 3 interchangeable parts (mouse[0].move[0] "
            "... mouse[2].move[0])");
  EXPECT_TRUE(j.at("controller_built").get<bool>());
  EXPECT_GT(j.at("controller_states").get<int>(), j.at("symmetric_controller_states").get<int>());
  EXPECT_TRUE(j.at("verified").get<bool>());
  ASSERT_TRUE(fs::exists(out));
  const auto v = run("verify " + model + " --controller DirectedController " + out.string());
  EXPECT_EQ(v.status, 0) << v.out;
  fs::remove(out);
  const auto capped =
      run("synth " + model + " --controller DirectedController --max-controller 100 -o " + out.string());
  EXPECT_EQ(capped.status, 1) << capped.out;
  EXPECT_NE(capped.out.find("symmetry: "), std::string::npos) << capped.out;
  EXPECT_NE(capped.out.find("not built"), std::string::npos) << capped.out;
  EXPECT_FALSE(fs::exists(out));
  const auto every = run("synth " + model + " --controller DirectedController --no-symmetry --json");
  ASSERT_EQ(every.status, 0) << every.out;
  const auto k = nlohmann::json::parse(every.out);
  EXPECT_FALSE(k.contains("symmetry"));
  EXPECT_GT(k.at("game_states").get<int>(), j.at("game_states").get<int>());
  EXPECT_EQ(run("synth " + model + " --max-controller 0").status, 2);
}

TEST(SynthCli, UnrealizableIsADefiniteAnswer) {
  const auto r = run("synth " + corpus("unrealizable/GR1Test11.lts") + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("result"), "unrealizable");
  EXPECT_NE(j.at("reason").get<std::string>().find("liveness"), std::string::npos);
  const auto text = run("synth " + corpus("unrealizable/GR1Test11.lts"));
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("unrealizable"), std::string::npos);
}

// `b -> D` with no local process D (GR1Test25): an error at the reference by default, naming the
// option; with --undefined-as-stop it is read as STOP (a warning) and the known answer holds.
TEST(SynthCli, AnUndefinedLocalProcessIsAnErrorUnlessReadAsStop) {
  const std::string model = corpus("realizable/GR1Test25.lts");
  const auto strict = ama::test::run_ground("synth " + model, "2>&1");
  EXPECT_EQ(strict.status, 1) << strict.out;
  EXPECT_NE(strict.out.find("GR1Test25.lts:3:22: error: process 'D' is not defined in 'Ejemplo'"), std::string::npos)
      << strict.out;
  EXPECT_NE(strict.out.find("--undefined-as-stop"), std::string::npos) << strict.out;
  const auto check = ama::test::run_ground("check " + model, "2>&1");
  EXPECT_EQ(check.status, 1) << check.out;
  EXPECT_NE(check.out.find("3:22"), std::string::npos) << check.out;
  const auto lenient = ama::test::run_ground("synth " + model + " --undefined-as-stop", "2>&1");
  EXPECT_EQ(lenient.status, 0) << lenient.out;
  EXPECT_NE(lenient.out.find("warning: process 'D' is not defined in 'Ejemplo'; treated as STOP"), std::string::npos)
      << lenient.out;
  EXPECT_NE(lenient.out.find("DirectedController: realizable"), std::string::npos) << lenient.out;
}

// deploy refuses, before anything is sent, a controller whose controllable actions no module
// performs: with no --modules, and with a pattern that binds nothing ("goto[*]" for go[i]).
TEST(DeployCli, AControllableActionNoModulePerformsIsRefused) {
  const fs::path dir = fs::temp_directory_path() / "ama_deploy_unbound_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string key = (dir / "key.pem").string();
  ASSERT_EQ(ama::test::run_ground("keygen " + key, "2>&1").status, 0);
  const std::string model = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";
  const std::string common = " --controller OldController --vehicle uav1 --timeout 1 --domain 231 --signing-key " +
                             key + " --cache " + (dir / "cache").string();
  const auto bare = ama::test::run_ground("deploy " + model + common, "2>&1");
  EXPECT_EQ(bare.status, 1) << bare.out;
  EXPECT_NE(bare.out.find("refused: controller OldController: no module performs the controllable actions go["),
            std::string::npos)
      << bare.out;
  EXPECT_NE(bare.out.find("Give --modules"), std::string::npos) << bare.out;
  EXPECT_FALSE(fs::exists(dir / "cache")) << "nothing cached for a refused controller";

  const fs::path typo = dir / "modules.json";
  {
    std::FILE* f = std::fopen(typo.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"modules": [{"id": "motion", "kind": "grid_motion",
      "parameters": {"origin": [-5, -5], "cell_size": 10, "columns": 2, "rows": 3, "altitude": 10},
      "actions": ["goto[*]", "arrived[*]"]}]})",
               f);
    std::fclose(f);
  }
  const auto wrong = ama::test::run_ground("deploy " + model + common + " --modules " + typo.string(), "2>&1");
  EXPECT_EQ(wrong.status, 1) << wrong.out;
  EXPECT_NE(wrong.out.find("no module performs the controllable actions go["), std::string::npos) << wrong.out;
  EXPECT_NE(wrong.out.find("\"logical\": [\"go[0]\", ...]"), std::string::npos) << wrong.out;

  // Every action performed, but has_next / no_next (the iterator answers at once) can loop:
  // --strict refuses the controller before anything is sent.
  const fs::path loop_modules = dir / "loop_modules.json";
  {
    std::FILE* f = std::fopen(loop_modules.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"modules": [{"id": "motion", "kind": "grid_motion",
      "parameters": {"origin": [0, 0], "cell_size": 10, "columns": 2, "rows": 1, "altitude": 10},
      "actions": ["go[*]", "arrived[*]"]},
      {"id": "it", "kind": "iterator", "parameters": {"locations": [1]}, "actions": ["has_next", "yes_next", "no_next"]}]})",
               f);
    std::fclose(f);
  }
  const auto strict =
      ama::test::run_ground("deploy " AMA_SOURCE_DIR "/tests/synthesis/models/iterator_zero_time.lts" +
                                std::string(" --controller ZeroController --vehicle uav1 --timeout 1 "
                                            "--domain 231 --strict --signing-key ") +
                                key + " --cache " + (dir / "cache").string() + " --modules " + loop_modules.string(),
                            "2>&1");
  EXPECT_EQ(strict.status, 1) << strict.out;
  EXPECT_NE(strict.out.find("ama-ground deploy: refused: controller ZeroController can cycle forever through actions "
                            "that take no time on board: has_next, no_next"),
            std::string::npos)
      << strict.out;
  EXPECT_FALSE(fs::exists(dir / "cache"));
  fs::remove_all(dir);
}

// A controller that can loop has_next, no_next, ... (answered at once by the iterator) is warned
// about; --strict refuses it; one whose every cycle flies is not.
TEST(SynthCli, ZeroTimeLoopsAreWarnedAboutAndRefusedWhenStrict) {
  const std::string model = AMA_SOURCE_DIR "/tests/synthesis/models/iterator_zero_time.lts";
  const fs::path out = fs::temp_directory_path() / "ama_zero_time_test.json";
  fs::remove(out);
  const auto warned =
      ama::test::run_ground("synth " + model + " --controller ZeroController -o " + out.string(), "2>&1");
  EXPECT_EQ(warned.status, 0) << warned.out;
  EXPECT_NE(warned.out.find("ZeroController: realizable"), std::string::npos) << warned.out;
  EXPECT_NE(warned.out.find("warning: controller ZeroController can cycle forever through actions that take no time "
                            "on board: has_next, no_next, has_next"),
            std::string::npos)
      << warned.out;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);

  const auto strict =
      ama::test::run_ground("synth " + model + " --controller ZeroController --strict -o " + out.string(), "2>&1");
  EXPECT_EQ(strict.status, 1) << strict.out;
  EXPECT_NE(strict.out.find("error: controller ZeroController can cycle forever"), std::string::npos) << strict.out;
  EXPECT_FALSE(fs::exists(out)) << "no controller file for a refused controller";

  const auto json = ama::test::run_ground("synth " + model + " --controller ZeroController --json", "2>/dev/null");
  ASSERT_EQ(json.status, 0) << json.out;
  EXPECT_EQ(nlohmann::json::parse(json.out).at("zero_time_loop"), (nlohmann::json{"has_next", "no_next"}));

  const auto flies = ama::test::run_ground("synth " + model + " --controller FliesController --strict", "2>&1");
  EXPECT_EQ(flies.status, 0) << flies.out;
  EXPECT_NE(flies.out.find("FliesController: realizable"), std::string::npos) << flies.out;
  EXPECT_EQ(flies.out.find("cycle forever"), std::string::npos) << flies.out;
}

TEST(SynthCli, ModelErrorsExitOne) {
  const fs::path bad = fs::temp_directory_path() / "ama_synth_cli_bad.lts";
  {
    FILE* f = std::fopen(bad.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("P = (a -> ", f);
    std::fclose(f);
  }
  EXPECT_EQ(run("synth " + bad.string()).status, 1);
  EXPECT_EQ(run("synth " + corpus("realizable/GR1Test45.lts") + " --controller NoSuch").status, 1);
  fs::remove(bad);
}

}  // namespace

namespace {

// Every subcommand listed by `ama-ground --help` prints its usage once, starting "usage: ama-ground SUB ".
TEST(GroundCli, EverySubcommandHelpPrintsUsageOnce) {
  const auto top = ama::test::run_ground("--help", "2>&1");
  ASSERT_EQ(top.status, 0) << top.out;
  const auto list_at = top.out.find("commands:\n");
  ASSERT_NE(list_at, std::string::npos) << top.out;
  std::vector<std::string> subs;
  std::size_t pos = list_at + 10;
  while (pos < top.out.size() && top.out.compare(pos, 2, "  ") == 0) {
    const auto start = pos + 2;
    const auto end = top.out.find(' ', start);
    subs.push_back(top.out.substr(start, end - start));
    pos = top.out.find('\n', pos) + 1;
  }
  ASSERT_GE(subs.size(), 10U) << top.out;
  for (const auto& sub : subs) {
    const auto r = ama::test::run_ground(sub + " --help", "2>&1");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.out;
    EXPECT_EQ(r.out.rfind("usage: ama-ground " + sub + " ", 0), 0U) << sub << ": " << r.out;
    EXPECT_EQ(r.out.find("usage:", 1), std::string::npos) << sub << " prints its usage twice: " << r.out;
  }
}

// `watch` of a vehicle nobody runs says so and exits 4 when its duration is over.
TEST(GroundCli, WatchWithNoVehicleHeardSaysSo) {
  const auto r = ama::test::run_ground("watch --vehicle nobody-here --duration 1 --domain 217", "2>&1");
  EXPECT_EQ(r.status, 4) << r.out;
  EXPECT_NE(r.out.find("no vehicle nobody-here heard in"), std::string::npos) << r.out;
}

// `render` draws with the picture plugin beside the executable: a picture of the record's size
// with it, a refusal naming the plugin's file without it (and no picture).
TEST(GroundCli, RenderDrawsWithThePluginBesideTheExecutableAndNamesItWhenMissing) {
  const fs::path dir = fs::temp_directory_path() / ("ama_render_plugin_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::FILE* f = std::fopen((dir / "flight.json").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"vehicle": "uav1", "log": [], "trajectory": [)"
               R"({"time": 0, "position": [0, 0, 10], "segment": "old"},)"
               R"({"time": 1, "position": [0, 10, 10], "segment": "old"}]})",
               f);
    std::fclose(f);
  }
  const std::string args = "render " + (dir / "flight.json").string() +
                           " --modules " AMA_SOURCE_DIR "/tests/system/data/example3_modules.json -o ";
  const auto drawn = ama::test::run_ground(args + (dir / "drawn.png").string(), "2>&1");
  EXPECT_EQ(drawn.status, 0) << drawn.out;
  EXPECT_TRUE(fs::exists(dir / "drawn.png") && fs::file_size(dir / "drawn.png") > 1000) << drawn.out;
  // The same executable alone in a directory.
  fs::copy_file(fs::path(AMA_BINARY_DIR) / "bin" / "ama-ground", dir / "ama-ground");
  const std::string alone = (dir / "ama-ground").string() + " " + args + (dir / "alone.png").string() + " 2>&1";
  std::string out;
  std::FILE* p = popen(alone.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << out;
  EXPECT_NE(out.find("the picture plugin " + (dir / "libama_viewer_plugin.so").string() + " is missing"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "alone.png"));
  fs::remove_all(dir);
}

// `render --mission` draws the mission file's grid, blocked cells and zones; an .svg output is a
// vector picture; neither --mission nor --modules is a usage error; a bad mission file is named.
TEST(GroundCli, RenderWithAMissionFileAndAsSvg) {
  const fs::path dir = fs::temp_directory_path() / ("ama_render_mission_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::FILE* f = std::fopen((dir / "flight.json").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"vehicle": "uav1", "log": [)"
               R"({"time": 5, "kind": "hot_swap", "controller": "U", "from": 0, "to": 1, "label": "",)"
               R"( "position": [400, 300, 70]}], "trajectory": [)"
               R"({"time": 0, "position": [15, 15, 0], "segment": "old", "battery": 100},)"
               R"({"time": 5, "position": [400, 300, 70], "segment": "update", "battery": 97},)"
               R"({"time": 9, "position": [700, 300, 70], "segment": "new", "battery": 95}]})",
               f);
    std::fclose(f);
  }
  const std::string base = "render " + (dir / "flight.json").string();
  const std::string mission = " --mission " AMA_SOURCE_DIR "/deploy/missions/s3_lookout.json";
  const auto svg = ama::test::run_ground(base + mission + " -o " + (dir / "s3.svg").string(), "2>&1");
  ASSERT_EQ(svg.status, 0) << svg.out;
  std::ifstream in(dir / "s3.svg");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("<?xml", 0), 0u);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  const auto png = ama::test::run_ground(base + mission + " -o " + (dir / "s3.png").string(), "2>&1");
  ASSERT_EQ(png.status, 0) << png.out;
  EXPECT_GT(fs::file_size(dir / "s3.png"), 10000u);
  const auto neither = ama::test::run_ground(base + " -o " + (dir / "x.png").string(), "2>&1");
  EXPECT_EQ(neither.status, 2) << neither.out;
  EXPECT_NE(neither.out.find("--mission MISSION.json or --modules modules.json"), std::string::npos) << neither.out;
  {
    std::FILE* f = std::fopen((dir / "bad.json").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(R"({"grid": {"columns": 2, "rows": 2}, "mission": {"patrol": ["Nowhere"]}})", f);
    std::fclose(f);
  }
  const auto bad = ama::test::run_ground(
      base + " --mission " + (dir / "bad.json").string() + " -o " + (dir / "y.png").string(), "2>&1");
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("unknown region 'Nowhere' at $.mission.patrol[0]"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "y.png"));
  fs::remove_all(dir);
}

// The commands that do not draw start without OpenCV nor cairo: the executable needs neither.
TEST(GroundCli, StartsWithoutOpenCv) {
  const auto libraries = ama::test::run_ground("--help", "2>&1", "LD_TRACE_LOADED_OBJECTS=1 ");
  ASSERT_EQ(libraries.status, 0) << libraries.out;
  EXPECT_NE(libraries.out.find("libc.so"), std::string::npos) << libraries.out;  // the list was printed
  EXPECT_EQ(libraries.out.find("opencv"), std::string::npos) << libraries.out;
  EXPECT_EQ(libraries.out.find("libcairo"), std::string::npos) << libraries.out;
}

}  // namespace
