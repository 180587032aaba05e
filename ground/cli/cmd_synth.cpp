// ama-ground synth: synthesise the controllers of an MTSA model (GR(1) with safety), verify them,
// and write them in the controller file format.
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "ama/common/cli.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/lts/model.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/station/zero_time.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "model_cli.hpp"
#include "update_cli.hpp"

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

int run_synth(const std::vector<std::string>& argv) {
  ama::cli::Args args(
      argv,
      ama::cli::with_model_options(
          {"--controller", "-o", "--out", "--old-controller", "--modules", "--strategy", "--max-controller"}),
      ama::cli::with_model_flags({"--json", "--no-verify", "--strict", "--breadth-first", "--no-symmetry"}));
  const bool strict = args.flag("--strict");
  std::optional<ama::station::ModulesFile> modules;
  if (auto m = args.value("--modules")) {
    auto f = ama::station::read_modules_file(*m);
    if (!f) {
      std::cerr << "ama-ground synth: " << f.reason() << "\n";
      return 1;
    }
    modules = std::move(f).value();
  }
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one model file");
  const bool json = args.flag("--json");
  const auto out_path = args.value("-o") ? args.value("-o") : args.value("--out");
  auto model = ama::cli::compile_model(args, args.positionals()[0]);
  std::size_t printed = 0;
  ama::cli::print_new_diagnostics(model, printed);
  if (!model.ok()) return 1;

  std::vector<std::string> names;
  if (auto one = args.value("--controller")) {
    names.push_back(*one);
  } else {
    for (const auto& c : model.controllers()) names.push_back(c.name);
    for (const auto& u : model.updating_controllers()) names.push_back(u.name);
  }
  if (names.empty()) {
    std::cerr << args.positionals()[0] << ": no controller or heuristic definition\n";
    return 1;
  }
  ama::synthesis::SynthesisOptions options;
  options.verify = !args.flag("--no-verify");
  options.guided = !args.flag("--breadth-first");
  options.symmetry = !args.flag("--no-symmetry");
  if (args.value("--max-controller")) {
    const double n = args.number_or("--max-controller", 0);
    if (!(n >= 1)) throw ama::cli::UsageError("--max-controller must be at least 1");
    options.max_controller_states = static_cast<std::size_t>(n);
  }
  if (auto st = args.value("--strategy")) {
    if (*st == "monolithic")
      options.strategy = ama::synthesis::Strategy::monolithic;
    else if (*st == "on-the-fly")
      options.strategy = ama::synthesis::Strategy::on_the_fly;
    else if (*st != "auto")
      throw ama::cli::UsageError("--strategy takes monolithic, on-the-fly or auto, not '" + *st + "'");
  }
  // Progress on stderr, only for runs longer than a second.
  const auto started = std::chrono::steady_clock::now();
  if (!args.flag(ama::cli::kQuiet))
    options.progress = [started](const char* stage, std::size_t count) {
      if (std::chrono::steady_clock::now() - started < std::chrono::seconds(1)) return;
      std::cerr << "  " << stage << ": " << count << (std::string(stage) == "solve" ? " steps\n" : " states\n");
    };
  nlohmann::json results = nlohmann::json::array();
  int status = 0;
  for (const auto& name : names) {
    if (model.find_updating_controller(name)) {
      nlohmann::json j;
      std::optional<std::string> file = out_path;
      if (file && names.size() > 1) {
        std::filesystem::create_directories(*file);
        file = (std::filesystem::path(*file) / (name + ".json")).string();
      }
      status |= ama::cli::synth_update(model, name, args.value("--old-controller"), file, json, j, options.strategy,
                                       options.guided);
      ama::cli::print_new_diagnostics(model, printed);
      if (!j.contains("result")) return 1;
      results.push_back(std::move(j));
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto r = ama::synthesis::synthesise_in_model(model, name, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool located = ama::cli::print_new_diagnostics(model, printed);
    if (!r) {
      if (!located) std::cerr << args.positionals()[0] << ": error: " << r.reason() << "\n";
      return 1;
    }
    const auto& o = r.value();
    nlohmann::json j;
    j["controller"] = name;
    j["result"] = o.realizable ? "realizable" : "unrealizable";
    j["game_states"] = o.game_states;
    j["game_transitions"] = o.game_transitions;
    j["strategy"] = o.strategy;
    if (o.strategy == "on-the-fly") {
      j["states_expanded"] = o.states_expanded;
      j["game_solves"] = o.game_solves;
    }
    if (!o.note.empty()) j["note"] = o.note;
    if (!o.symmetry.empty()) {
      j["symmetry"] = o.symmetry;
      if (o.realizable) j["symmetric_controller_states"] = o.symmetric_controller_states;
    }
    if (o.realizable) j["controller_built"] = o.controller.has_value();
    j["controller_states"] = o.controller_states;
    j["controller_transitions"] = o.controller_transitions;
    j["seconds"] = seconds;
    j["peak_rss_mb"] = peak_rss_mb();
    j["reason"] = o.reason();
    if (o.verification) {
      j["verified"] = o.verification->ok();
      j["checked"] = o.verification->checked;
      j["verified_states"] = o.verification->product_states;
      j["verified_plant_states"] = o.verification->environment_states;
      if (!o.verification->ok()) {
        j["verification_failure"] =
            std::string(ama::synthesis::to_string(o.verification->failed)) + ": " + o.verification->message;
        status = 1;
      }
    }
    if (o.explanation) {
      j["trace"] = o.explanation->trace;
      j["cycle"] = o.explanation->cycle;
    }
    bool refused = false;
    if (o.controller) {
      const ama::Controller bound = modules ? ama::station::with_bindings(*o.controller, *modules) : *o.controller;
      if (const auto loop = ama::station::zero_time_loop(bound, modules ? &*modules : nullptr)) {
        std::cerr << args.positionals()[0] << ": " << (strict ? "error: " : "warning: ")
                  << ama::station::zero_time_message("controller " + name, *loop) << "\n";
        j["zero_time_loop"] = *loop;
        if (strict) {
          refused = true;
          status = 1;
        }
      }
    }
    if (o.realizable && !o.controller && out_path) {
      std::cerr << args.positionals()[0] << ": error: controller " << name << " not written: " << o.note << "\n";
      status = 1;
    }
    if (o.controller && out_path && !refused) {
      std::filesystem::path p(*out_path);
      if (names.size() > 1) {
        std::filesystem::create_directories(p);
        p /= name + ".json";
      }
      auto w = ama::write_file_atomic(p, ama::controller_to_json(*o.controller));
      if (!w) {
        std::cerr << p.string() << ": error: " << w.reason() << "\n";
        return 1;
      }
      j["file"] = p.string();
    }
    if (!json) {
      std::cout << name << ": " << j["result"].get<std::string>() << "\n";
      if (o.strategy == "on-the-fly")
        std::cout << "  game (on the fly): " << o.game_states << " states reached, " << o.states_expanded
                  << " expanded, " << o.game_transitions << " transitions, " << o.game_solves << " partial solves\n";
      else
        std::cout << "  game: " << o.game_states << " states, " << o.game_transitions << " transitions\n";
      if (!o.symmetry.empty())
        std::cout << "  symmetry: " << o.symmetry << " (explored as one"
                  << (o.realizable
                          ? "; the controller over them: " + std::to_string(o.symmetric_controller_states) + " states)"
                          : "; the play below is on the parts' own states)")
                  << "\n";
      if (!o.note.empty()) std::cout << "  note: " << o.note << "\n";
      if (o.realizable && o.controller)
        std::cout << "  controller: " << o.controller_states << " states, " << o.controller_transitions
                  << " transitions" << (j.contains("file") ? " -> " + j["file"].get<std::string>() : "") << "\n";
      else
        std::cout << "  reason: " << o.reason() << "\n";
      std::cout << "  time: " << seconds << " s (build " << o.build_seconds << " s, solve " << o.solve_seconds
                << " s), peak memory: " << j["peak_rss_mb"].get<double>() << " MB\n";
      if (o.verification) {
        if (o.verification->ok())
          std::cout << "  verified: all checks hold (" << o.verification->product_states << " states of C || E, "
                    << o.verification->environment_states << " of E)\n";
        else
          std::cout << "  verification FAILED: " << j["verification_failure"].get<std::string>()
                    << "\n    trace: " << join(o.verification->trace) << "\n";
      }
    }
    results.push_back(std::move(j));
  }
  if (json) std::cout << (results.size() == 1 ? results[0] : results).dump(2) << "\n";
  return status;
}

const ama::cli::Registration kSynth{ama::cli::Command{
    "synth", "synthesise the controllers of a model (GR(1), safety) and verify them",
    "synth FILE [--controller NAME] [-o OUT] [--json] [--no-verify] [--old-controller "
    "DEPLOYED.json]\n"
    "            [--modules modules.json] [--strict] [--strategy monolithic|on-the-fly|auto]\n"
    "            [--breadth-first] [--no-symmetry] [--max-controller N] [--max-states N] [--max-memory MB]\n"
    "            [--quiet] [--undefined-as-stop]\n"
    "  Synthesises every `controller` / `heuristic` definition of FILE (or only NAME), prints\n"
    "  realizable or unrealizable (with the reason), game and controller sizes, time and peak memory.\n"
    "  -o OUT writes the controller file (a folder of NAME.json when there are several).\n"
    "  `heuristic` definitions are synthesised on the fly: the game over the environment's parallel\n"
    "  parts is explored from the initial state, the states closest to the liveness goals first\n"
    "  (--breadth-first: in breadth-first order), and solved on the explored part until the initial\n"
    "  state is known to win or lose; the plant is never composed whole, and the verifier checks the\n"
    "  controller on the closed loop of the parts. `controller` definitions compose the plant and\n"
    "  solve the whole game (monolithic). --strategy forces either; the answer is the same, the\n"
    "  controller may differ. A nondeterministic composition is always played monolithic (on the\n"
    "  controller's knowledge of the state), with a note. --json gives strategy, states_expanded.\n"
    "  On the fly, interchangeable parts (copies of one process with their own actions, which every\n"
    "  other part, property and fluent treats alike: Mouse(m), Airplane(p)) are explored as one, a\n"
    "  state for each class of symmetric states (--no-symmetry: every state); the controller is then\n"
    "  unfolded onto the parts' own states, up to --max-controller states (default 4,194,304):\n"
    "  past that, the answer and the controller's size over the classes are told, no file written.\n"
    "  For an `updatingController` NAME, synthesises the dynamic controller update (C' and the state\n"
    "  map f) and writes the update file; --old-controller pins it to the controller running on the\n"
    "  vehicle (f is then in that file's states; a controller that does not fit the model is refused).\n"
    "  The update goes on the fly when its old controller is a `heuristic` (the old and mapping\n"
    "  environments stay parts; --strategy forces either), with a note when it must compose them.\n"
    "  A controller that can cycle forever through actions that take no time on board (logical\n"
    "  actions and the iterator's and region sensors' questions and answers, e.g. has_next, no_next,\n"
    "  has_next, ...) gets a warning naming the cycle; --strict makes it an error (exit 1, no file\n"
    "  written). --modules decides by the bindings: actions bound to no module or only to iterator /\n"
    "  region_sensor modules take no time; without it, by those actions' names (docs/synthesis.md).\n"
    "  An updatingController whose oldController is another one is an update of that update: the\n"
    "  chain is synthesised from the model and f is over the earlier update's C' (docs/dcu.md).\n" +
        std::string(ama::cli::kModelUsage) +
        "  Exit status: 0 on definite answers, 1 on model errors, a failed verification or (--strict) a\n"
        "  zero-time loop.",
    run_synth}};

}  // namespace
