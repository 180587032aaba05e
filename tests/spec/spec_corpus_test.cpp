// Cross-module tests of the specification language: every corpus model compiles, golden models
// give hand-computed state counts, malformed models give located errors, and `ama-ground check`
// reports the same through its text and JSON interfaces.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ama/lts/model.hpp"
#include "ama/lts/operators.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = AMA_SHARED_DIR "/corpus/mtsa";
const fs::path kHere = AMA_SOURCE_DIR "/tests/spec";
const fs::path kTool = AMA_BINARY_DIR "/bin/ama-ground";

std::string diags(const ama::lts::CompiledModel& m) {
  std::string s;
  for (const auto& d : m.diagnostics()) s += ama::spec::format(d) + "\n";
  return s;
}

bool is_template(const fs::path& p) { return p.filename().string().find("emplate") != std::string::npos; }

std::vector<fs::path> corpus_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(kCorpus)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".lts" || ext == ".fsp")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

struct Run {
  int status = -1;
  std::string out;
};

Run run_tool(const std::string& args) {
  const fs::path tmp = fs::temp_directory_path() / ("ama_spec_test_" + std::to_string(::getpid()) + ".out");
  const std::string cmd = "'" + kTool.string() + "' " + args + " > '" + tmp.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(tmp);
  std::stringstream ss;
  ss << in.rdbuf();
  r.out = ss.str();
  fs::remove(tmp);
  return r;
}

// Every model of the corpus compiles; every process and composite that needs no synthesised
// controller is built. Templates (with `$placeholders` and undefined sizes) must fail with located errors.
TEST(SpecCorpus, EveryModelCompiles) {
  const auto files = corpus_files();
  ASSERT_GE(files.size(), 90u);
  std::size_t built = 0;
  ama::lts::CompileOptions options;
  options.undefined_as_stop = true;  // the MTSA test models that refer to undefined local processes
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    auto m = ama::lts::compile_model_file(f, options);
    m.set_state_limit(5'000'000);
    if (is_template(f)) {
      ASSERT_FALSE(m.ok());
      for (const auto& d : m.diagnostics()) {
        EXPECT_GE(d.location.line, 1);
        EXPECT_GE(d.location.column, 1);
      }
      continue;
    }
    EXPECT_TRUE(m.ok()) << diags(m);
    EXPECT_FALSE(m.definitions().empty());
    for (const auto& d : m.definitions()) {
      using K = ama::lts::DefinitionKind;
      if (d.kind == K::controller || d.kind == K::heuristic || d.kind == K::updating_controller) continue;
      auto r = m.lts(d.name);
      if (!r) {
        // Only composites that use a controller may stay unbuilt.
        EXPECT_NE(r.reason().find("not been synthesised"), std::string::npos) << d.name << ": " << r.reason();
        continue;
      }
      ++built;
      EXPECT_GE(r.value()->num_states(), 1u);
    }
    EXPECT_TRUE(m.ok()) << diags(m);
    // Every controller definition names a known spec and an environment that builds.
    for (const auto& c : m.controllers()) {
      EXPECT_NE(m.find_controller_spec(c.spec), nullptr) << c.name;
      EXPECT_TRUE(m.lts(c.environment).ok()) << c.name << " env " << c.environment;
    }
  }
  EXPECT_GT(built, 300u);
}

// A reference to an undefined local process is an error at the reference by default (as LTSA
// with warnings as errors); --undefined-as-stop (CompileOptions::undefined_as_stop) reads it as
// STOP with a warning. 17 of MTSA's GR(1) test models rely on it; they build with the option.
// References outside the defined indices (BAT[-1] of the DCU case studies) stay warnings.
TEST(SpecCorpus, UndefinedLocalProcessesAreErrorsUnlessReadAsStop) {
  std::size_t undefined = 0, outside = 0;
  for (const auto& f : corpus_files()) {
    if (is_template(f)) continue;
    SCOPED_TRACE(f.string());
    auto strict = ama::lts::compile_model_file(f);
    strict.set_state_limit(5'000'000);
    for (const auto& d : strict.definitions()) (void)strict.lts(d.name);
    bool refused = false;
    for (const auto& d : strict.diagnostics()) {
      if (d.message.find("is outside the defined indices") != std::string::npos) {
        EXPECT_EQ(d.severity, ama::spec::Severity::warning);
        ++outside;
      }
      if (d.message.find("is not defined in") == std::string::npos) continue;
      EXPECT_EQ(d.severity, ama::spec::Severity::error) << d.message;
      EXPECT_NE(d.message.find("--undefined-as-stop"), std::string::npos) << d.message;
      EXPECT_EQ(d.location.file, f.string());
      EXPECT_GE(d.location.line, 1);
      EXPECT_GE(d.location.column, 1);
      refused = true;
    }
    if (!refused) continue;
    ++undefined;
    EXPECT_NE(f.string().find("/gr1/"), std::string::npos) << "only MTSA's GR(1) test models use them";
    ama::lts::CompileOptions options;
    options.undefined_as_stop = true;
    auto lenient = ama::lts::compile_model_file(f, options);
    for (const auto& d : lenient.definitions()) (void)lenient.lts(d.name);
    EXPECT_TRUE(lenient.ok()) << diags(lenient);
    bool warned = false;
    for (const auto& d : lenient.diagnostics())
      warned = warned ||
               (d.severity == ama::spec::Severity::warning && d.message.find("treated as STOP") != std::string::npos);
    EXPECT_TRUE(warned);
  }
  EXPECT_EQ(undefined, 17u);
  EXPECT_GE(outside, 4u);
}

// Hand-computed state counts (see the comments in each golden model).
TEST(SpecGolden, HandComputedCounts) {
  int checked = 0;
  for (const auto& e : fs::directory_iterator(kHere / "golden")) {
    if (e.path().extension() != ".lts") continue;
    SCOPED_TRACE(e.path().string());
    auto m = ama::lts::compile_model_file(e.path());
    ASSERT_TRUE(m.ok()) << diags(m);
    auto expected = e.path();
    expected.replace_extension(".expected");
    std::ifstream in(expected);
    ASSERT_TRUE(in) << expected;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      std::string name, states, transitions, alphabet, error;
      ls >> name >> states >> transitions >> alphabet >> error;
      auto r = m.lts(name);
      ASSERT_TRUE(r.ok()) << name << ": " << r.reason();
      const auto& l = *r.value();
      std::size_t alpha = 0;
      for (auto x : l.alphabet())
        if (x != m.tau_label()) ++alpha;
      if (states != "-") {
        EXPECT_EQ(std::to_string(l.num_states() - (l.error_state() ? 1 : 0)), states) << name;
      }
      if (transitions != "-") {
        EXPECT_EQ(std::to_string(l.num_transitions()), transitions) << name;
      }
      if (alphabet != "-") {
        EXPECT_EQ(std::to_string(alpha), alphabet) << name;
      }
      EXPECT_EQ(ama::lts::error_reachable(l) ? "yes" : "no", error) << name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

// Corpus plants whose sizes were computed independently: the GR(1) plants by hand, the DP and TL
// plants by a separate explicit-state enumeration of hand-written component automata (sizes count
// the ERROR state, which all erroneous product states share).
TEST(SpecGolden, CorpusPlants) {
  struct Case {
    const char* file;
    const char* name;
    std::size_t states;
    std::size_t transitions;
  };
  const Case cases[] = {
      {"gr1/realizable/GR1Test10.lts", "Plant", 3, 4}, {"gr1/realizable/GR1test1.lts", "Plant", 3, 3},
      {"dcs/DP-2-2.fsp", "Plant", 140, 273},           {"dcs/DP-3-3.fsp", "Plant", 2496, 6792},
      {"dcs/TL-2-2.fsp", "Plant", 241, 962},           {"dcs/TL-3-3.fsp", "Plant", 12285, 71662},
  };
  for (const auto& c : cases) {
    auto m = ama::lts::compile_model_file(kCorpus / c.file);
    auto r = m.lts(c.name);
    ASSERT_TRUE(r.ok()) << c.file << ": " << r.reason();
    EXPECT_EQ(r.value()->num_states(), c.states) << c.file;
    EXPECT_EQ(r.value()->num_transitions(), c.transitions) << c.file;
  }
}

// Each malformed model gives at least one error located inside the file, with the CLI exiting 1.
TEST(SpecBad, MalformedModelsGiveLocatedErrors) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(kHere / "bad")) {
    if (e.path().extension() != ".lts") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const auto lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
    auto m = ama::lts::compile_model_file(e.path());
    for (const auto& d : m.definitions()) (void)m.lts(d.name);
    bool located = false;
    for (const auto& d : m.diagnostics())
      if (d.severity == ama::spec::Severity::error) {
        EXPECT_GE(d.location.line, 1);
        EXPECT_LE(d.location.line, lines);
        EXPECT_GE(d.location.column, 1);
        located = true;
      }
    EXPECT_TRUE(located) << "no error for " << e.path();
    const auto run = run_tool("check '" + e.path().string() + "'");
    EXPECT_EQ(run.status, 1) << run.out;
    EXPECT_NE(run.out.find(e.path().filename().string() + ":"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find(": error: "), std::string::npos) << run.out;
  }
  EXPECT_GE(files, 15);
}

// END, STOP and ERROR cannot name a local process: an error at the line and column of the name.
TEST(SpecBad, ReservedLocalNamesAreLocatedErrors) {
  struct Want {
    std::string file;
    int line, column;
    std::string text;
  };
  const std::vector<Want> want{{"local_named_end.lts", 2, 3, "'END' is a reserved process name"},
                               {"local_named_error.lts", 2, 3, "'ERROR' is a reserved process name"}};
  for (const auto& w : want) {
    auto m = ama::lts::compile_model_file(kHere / "bad" / w.file);
    for (const auto& d : m.definitions()) (void)m.lts(d.name);
    bool found = false;
    std::string all;
    for (const auto& d : m.diagnostics()) {
      all += std::to_string(d.location.line) + ":" + std::to_string(d.location.column) + " " + d.message + "\n";
      found = found || (d.severity == ama::spec::Severity::error && d.location.line == w.line &&
                        d.location.column == w.column && d.message.find(w.text) != std::string::npos);
    }
    EXPECT_TRUE(found) << w.file << ": want " << w.line << ":" << w.column << " " << w.text << "; got\n" << all;
  }
}

// The names inside an updatingController block are checked when the model is read, each at its
// own line and column (not only when the update is synthesised).
TEST(SpecBad, UpdatingControllerNamesAreCheckedWhereTheyAreWritten) {
  auto m = ama::lts::compile_model_file(kHere / "bad" / "update_undefined_names.lts");
  EXPECT_FALSE(m.ok());
  struct Want {
    int line, column;
    std::string text;
  };
  const std::vector<Want> want{{11, 21, "oldController 'OldSystm'"},
                               {12, 15, "mapping 'NoSuchMapping'"},
                               {14, 15, "newGoal 'Neww'"},
                               {15, 28, "transition requirement 'Tee'"}};
  for (const auto& w : want) {
    bool found = false;
    for (const auto& d : m.diagnostics())
      found = found || (d.severity == ama::spec::Severity::error && d.location.line == w.line &&
                        d.location.column == w.column && d.message.find(w.text) != std::string::npos);
    EXPECT_TRUE(found) << w.text << " at " << w.line << ":" << w.column;
  }
  bool warned = false;
  for (const auto& d : m.diagnostics())
    warned =
        warned || (d.severity == ama::spec::Severity::warning && d.message.find("nonblockng") != std::string::npos);
  EXPECT_TRUE(warned) << "a misspelt flag is reported";
  // The names that exist (oldGoal Old, transition NewSafe) are not reported.
  for (const auto& d : m.diagnostics()) {
    EXPECT_EQ(d.message.find("'Old'"), std::string::npos) << d.message;
    EXPECT_EQ(d.message.find("'NewSafe'"), std::string::npos) << d.message;
  }
}

TEST(SpecCheckCommand, JsonAndExitCodes) {
  const auto good = kHere / "golden" / "semaphore.lts";
  const auto run = run_tool("check '" + good.string() + "' --json");
  ASSERT_EQ(run.status, 0) << run.out;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_TRUE(j.contains("processes"));
  ASSERT_TRUE(j.contains("diagnostics"));
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& p : j["processes"]) by_name[p["name"].get<std::string>()] = p;
  ASSERT_TRUE(by_name.count("SEMADEMO"));
  EXPECT_EQ(by_name["SEMADEMO"]["states"], 10);
  EXPECT_EQ(by_name["SEMADEMO"]["transitions"], 12);
  EXPECT_EQ(by_name["SEMADEMO"]["alphabet"], 12);
  EXPECT_EQ(by_name["SEMADEMO"]["error_reachable"], false);
  EXPECT_EQ(by_name["BROKEN"]["error_reachable"], true);

  EXPECT_EQ(run_tool("check").status, 2);
  EXPECT_EQ(run_tool("check '" + good.string() + "' --bogus").status, 2);
  EXPECT_EQ(run_tool("check '" + good.string() + "' --assert X").status, 2);
  EXPECT_EQ(run_tool("check /nonexistent/model.lts").status, 1);
}

TEST(SpecCheckCommand, AssertOnComposite) {
  const auto file = kCorpus / "gr1" / "realizable" / "GR1Test10.lts";
  // Check = []<>S1 && []<>S2 does not hold on every run of the uncontrolled plant (it may avoid d
  // forever), but it holds on its fair runs (LTSA's and MTSA's reading).
  const auto run = run_tool("check '" + file.string() + "' --assert Check --on Plant --no-fair-choice");
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("violated"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("cycle"), std::string::npos) << run.out;
  const auto json = run_tool("check '" + file.string() + "' --assert Check --on Plant --json --no-fair-choice");
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["check"]["result"], "violated");
  EXPECT_FALSE(j["check"]["trace"].empty());
  const auto fair = run_tool("check '" + file.string() + "' --assert Check --on Plant");
  EXPECT_EQ(fair.status, 0) << fair.out;
  EXPECT_NE(fair.out.find("holds"), std::string::npos) << fair.out;
}

// Models checked against a controller: the plant restricted by a hand-written controller that
// alternates a and c satisfies Check (the controller is injected as DirectedController).
TEST(SpecCheckCommand, InjectedControllerSatisfiesCheck) {
  auto m = ama::lts::compile_model_file(kCorpus / "gr1" / "realizable" / "GR1Test10.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  auto& al = m.alphabet();
  ama::LtsBuilder b(4);
  b.add_transition(0, al.intern("a"), 1);
  b.add_transition(1, al.intern("b"), 2);
  b.add_transition(2, al.intern("c"), 3);
  b.add_transition(3, al.intern("d"), 0);
  m.define("DirectedController", std::move(b).build());
  const auto r = ama::lts::check_assert(m, "Check", "Sys");
  EXPECT_EQ(r.verdict, ama::lts::AssertCheck::Verdict::holds) << r.message;
  EXPECT_GT(r.product_states, 0u);
}

}  // namespace
