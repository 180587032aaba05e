// ama-ground check: compile every process and composite of an MTSA/FSP model and report sizes.
#include <iostream>
#include <nlohmann/json.hpp>

#include "ama/common/cli.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/lts/operators.hpp"
#include "model_cli.hpp"

namespace {

const char* kind_name(ama::lts::DefinitionKind k) {
  using K = ama::lts::DefinitionKind;
  switch (k) {
    case K::process:
      return "process";
    case K::composite:
      return "composite";
    case K::ltl_property:
      return "ltl_property";
    case K::constraint:
      return "constraint";
    case K::controller:
      return "controller";
    case K::heuristic:
      return "heuristic";
    case K::updating_controller:
      return "updatingController";
  }
  return "?";
}

const char* severity_name(ama::spec::Severity s) {
  return s == ama::spec::Severity::error ? "error" : s == ama::spec::Severity::warning ? "warning" : "note";
}

int run_check(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, ama::cli::with_model_options({"--assert", "--on"}),
                      ama::cli::with_model_flags({"--json", "--no-fair-choice"}));
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one model file");
  const bool json = args.flag("--json");
  const auto assert_name = args.value("--assert");
  const auto on = args.value("--on");
  if (assert_name.has_value() != on.has_value()) throw ama::cli::UsageError("--assert and --on go together");
  auto model = ama::cli::compile_model(args, args.positionals()[0]);
  // Composites that name controller or updatingController definitions get them synthesised (and
  // verified) first, as in MTSA: `check M --assert TEST_FORMULA1 --on UPDATE_CONTROLLER`.
  if (assert_name) model.set_resolver(ama::dcu::synthesising_resolver());
  nlohmann::json out;
  out["file"] = args.positionals()[0];
  out["processes"] = nlohmann::json::array();

  if (assert_name) {
    if (model.ok()) {
      const auto r = ama::lts::check_assert(model, *assert_name, *on, !args.flag("--no-fair-choice"));
      nlohmann::json c;
      c["assert"] = *assert_name;
      c["on"] = *on;
      c["product_states"] = r.product_states;
      if (r.verdict == ama::lts::AssertCheck::Verdict::error) {
        c["result"] = "error";
        c["message"] = r.message;
      } else {
        c["result"] = r.verdict == ama::lts::AssertCheck::Verdict::holds ? "holds" : "violated";
        if (r.verdict == ama::lts::AssertCheck::Verdict::violated) {
          c["trace"] = r.trace;
          c["loop_start"] = r.loop_start;
        }
      }
      out["check"] = c;
      if (!json) {
        if (r.verdict == ama::lts::AssertCheck::Verdict::error) {
          std::cout << *assert_name << " on " << *on << ": cannot check: " << r.message << "\n";
        } else if (r.verdict == ama::lts::AssertCheck::Verdict::holds) {
          std::cout << *assert_name << " on " << *on << ": holds (" << r.product_states << " product states)\n";
        } else {
          std::cout << *assert_name << " on " << *on << ": violated (" << r.product_states << " product states)\n";
          std::cout << "counterexample:\n";
          for (std::size_t i = 0; i < r.trace.size(); ++i) {
            if (i == r.loop_start) std::cout << "  -- cycle:\n";
            std::cout << "  " << r.trace[i] << "\n";
          }
          if (r.loop_start >= r.trace.size()) std::cout << "  -- deadlock (the last state repeats)\n";
        }
      }
    }
  } else {
    // Errors found by reading the model (syntax, undefined references) come before any building:
    // nothing is built, so they are reported at once however large the model's processes are.
    const bool read_errors = !model.ok();
    for (const auto& d : model.definitions()) {
      nlohmann::json p;
      p["name"] = d.name;
      p["kind"] = kind_name(d.kind);
      if (read_errors) {
        p["built"] = false;
        p["reason"] = "the model has errors";
        out["processes"].push_back(p);
        continue;
      }
      using K = ama::lts::DefinitionKind;
      if (d.kind == K::controller || d.kind == K::heuristic || d.kind == K::updating_controller) {
        p["built"] = false;
        p["reason"] = "controller synthesis required";
        out["processes"].push_back(p);
        if (!json) std::cout << d.name << " (" << kind_name(d.kind) << "): not built, needs controller synthesis\n";
        continue;
      }
      auto r = model.lts(d.name);
      if (!r) {
        p["built"] = false;
        p["reason"] = r.reason();
        out["processes"].push_back(p);
        if (!json) std::cout << d.name << " (" << kind_name(d.kind) << "): not built: " << r.reason() << "\n";
        continue;
      }
      const ama::Lts& l = *r.value();
      const bool err = ama::lts::error_reachable(l);
      std::size_t alphabet = 0;
      for (auto lab : l.alphabet())
        if (lab != model.tau_label()) ++alphabet;
      const std::size_t states = l.num_states() - (l.error_state() ? 1 : 0);
      p["built"] = true;
      p["states"] = states;
      p["transitions"] = l.num_transitions();
      p["alphabet"] = alphabet;
      p["error_reachable"] = err;
      out["processes"].push_back(p);
      if (!json)
        std::cout << d.name << " (" << kind_name(d.kind) << "): " << states << " states, " << l.num_transitions()
                  << " transitions, alphabet " << alphabet << ", ERROR " << (err ? "reachable" : "unreachable") << "\n";
    }
  }
  out["diagnostics"] = nlohmann::json::array();
  for (const auto& d : model.diagnostics()) {
    out["diagnostics"].push_back({{"file", d.location.file},
                                  {"line", d.location.line},
                                  {"column", d.location.column},
                                  {"severity", severity_name(d.severity)},
                                  {"message", d.message}});
    if (!json) std::cerr << ama::spec::format(d) << "\n";
  }
  if (json) std::cout << out.dump(2) << "\n";
  if (!model.ok()) return 1;
  if (assert_name && out["check"]["result"] != "holds") return 1;
  return 0;
}

const ama::cli::Registration kCheck{ama::cli::Command{
    "check", "compile an MTSA/FSP model and report each process, or model-check an assert",
    "check FILE [--json] [--max-states N] [--max-memory MB] [--quiet] [--undefined-as-stop]\n"
    "       ama-ground check FILE --assert NAME --on COMPOSITE [--json] [--no-fair-choice]\n"
    "  (runs are fair, as in LTSA and MTSA, unless --no-fair-choice)\n"
    "  A COMPOSITE that names `controller`, `heuristic` or `updatingController` definitions\n"
    "  (e.g. ||Sys = (DirectedController || Plant). or ||UPDATE_CONTROLLER = UpdCont.) has them\n"
    "  synthesised and verified first; an unrealizable one is reported instead of a verdict.\n" +
        std::string(ama::cli::kModelUsage) +
        "Exit status: 0 when the model compiles (and the assert holds), 1 on model errors or a violated\n"
        "assert, 2 on usage errors.",
    run_check}};

}  // namespace
