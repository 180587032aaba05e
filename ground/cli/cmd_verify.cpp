// ama-ground verify: check a controller file against its environment in a model, independently
// of the synthesiser (explicit C || E: ERROR, deadlock, blocked uncontrollable actions, fair cycles).
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/lts/model.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "ama/synthesis/verify.hpp"
#include "ama/verify/model_loop.hpp"
#include "model_cli.hpp"
#include "update_cli.hpp"

namespace {

void print_actions(const char* title, const std::vector<std::string>& v) {
  std::cout << "  " << title << ":";
  if (v.empty()) std::cout << " (none)";
  for (const auto& a : v) std::cout << " " << a;
  std::cout << "\n";
}

int run_verify(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, ama::cli::with_model_options({"--controller", "--old-controller"}),
                      ama::cli::with_model_flags({}));
  if (args.positionals().size() != 2) throw ama::cli::UsageError("expected MODEL and CONTROLLER_FILE");
  const std::string name = args.required("--controller");
  auto model = ama::cli::compile_model(args, args.positionals()[0]);
  for (const auto& d : model.diagnostics()) std::cerr << ama::spec::format(d) << "\n";
  if (!model.ok()) return 2;
  if (model.find_updating_controller(name))
    return ama::cli::verify_update_file(model, name, args.positionals()[1], args.value("--old-controller"));
  if (!model.find_controller(name)) {
    std::cerr << args.positionals()[0] << ": error: no controller, heuristic or updatingController definition named "
              << name << "\n";
    return 2;
  }
  auto text = ama::read_file(args.positionals()[1]);
  if (!text) {
    std::cerr << args.positionals()[1] << ": error: " << text.reason() << "\n";
    return 2;
  }
  auto controller = ama::controller_from_document(text.value());
  if (!controller) {
    std::cerr << args.positionals()[1] << ": error: " << controller.reason() << "\n";
    return 2;
  }
  auto loop = ama::verify::controller_loop(model, name, controller.value());
  if (!loop) {
    std::cerr << args.positionals()[0] << ": error: " << loop.reason() << "\n";
    return 2;
  }
  const auto report = ama::verify::verify(loop.value());
  if (report.ok()) {
    std::cout << "ok: " << controller.value().id().value << " controls " << name
              << ": no ERROR, no deadlock, no blocked uncontrollable action, every fair cycle meets every guarantee ("
              << report.product_states << " states of C || E)\n";
    return 0;
  }
  std::cout << "failed: " << ama::synthesis::to_string(report.failed) << ": " << report.message << "\n";
  print_actions("trace", report.trace);
  if (report.failed == ama::synthesis::VerifyCheck::fair_cycle) print_actions("cycle", report.cycle);
  return 1;
}

const ama::cli::Registration kVerify{
    ama::cli::Command{"verify", "check a controller file against a model's controller definition",
                      "verify MODEL --controller NAME CONTROLLER_FILE [--old-controller DEPLOYED.json]\n"
                      "                         [--max-states N] [--max-memory MB] [--quiet] [--undefined-as-stop]\n"
                      "  Composes the controller with the environment of NAME's definition and checks: no ERROR,\n"
                      "  no deadlock, no blocked uncontrollable action, every cycle that meets all assumptions meets\n"
                      "  all guarantees. For an `updatingController` NAME, CONTROLLER_FILE is an update file: C_u is\n"
                      "  rebuilt from the old controller, f and C' and checked from every hot-swap point.\n" +
                          std::string(ama::cli::kModelUsage) +
                          "  Exit status: 0 when every check holds, 1 naming the failed check with a\n"
                          "  counterexample, 2 when the model or the file cannot be read.",
                      run_verify}};

}  // namespace
