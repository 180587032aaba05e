// ama-ground deploy MODEL --controller NAME --vehicle ID [--modules modules.json]: synthesise, verify,
// bind, publish the modules then the controller, wait for the acks, keep a copy in the cache.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/lts/model.hpp"
#include "ama/station/controller_cache.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/station/station.hpp"
#include "ama/station/zero_time.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "domain.hpp"
#include "model_cli.hpp"
#include "refused.hpp"
#include "station_actions.hpp"
#include "station_cli.hpp"
#include "station_plugin.hpp"

namespace ama::cli {

int deploy(const std::vector<std::string>& argv, std::ostream& report, std::ostream& notes) {
  ama::cli::Args args(argv,
                      ama::cli::with_model_options(ama::with_station_options(
                          {"--controller", "--vehicle", "--modules", "--cache", "--timeout", "--domain"})),
                      ama::cli::with_model_flags({"--strict", "--replace"}));
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one MODEL file");
  const std::string model_file = args.positionals()[0];
  const std::string name = args.required("--controller");
  const std::string vehicle = args.required("--vehicle");
  const double timeout_s = args.number_or("--timeout", 20.0);
  if (timeout_s <= 0) throw ama::cli::UsageError("--timeout must be positive");
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  const ama::station::ControllerCache cache(args.value_or("--cache", ama::station::ControllerCache::default_dir()));
  const auto key = ama::cli_signing_key(args);  // before the synthesis: fail early without one

  ama::station::ModulesFile modules;
  if (auto m = args.value("--modules")) {
    auto f = ama::station::read_modules_file(*m);
    if (!f) {
      notes << "ama-ground deploy: " << f.reason() << "\n";
      return 1;
    }
    modules = std::move(f).value();
  }

  auto model = ama::cli::compile_model(args, model_file);
  std::size_t printed = 0;
  ama::cli::print_new_diagnostics(model, printed, notes);
  if (!model.ok()) return 1;
  auto r = ama::synthesis::synthesise_in_model(model, name, {});
  const bool located = ama::cli::print_new_diagnostics(model, printed, notes);
  if (!r) {
    if (!located) notes << model_file << ": error: " << r.reason() << "\n";
    return 1;
  }
  const auto& o = r.value();
  if (!o.realizable || !o.controller) {
    notes << name << ": unrealizable: " << o.reason() << "\n";
    return 1;
  }
  if (o.verification && !o.verification->ok()) {
    notes << name << ": verification FAILED: " << ama::synthesis::to_string(o.verification->failed) << ": "
          << o.verification->message << "\n";
    return 1;
  }
  const ama::Controller c = ama::station::with_bindings(*o.controller, modules);
  if (const auto missing = ama::station::unperformed_actions(c, modules); !missing.empty()) {
    notes << "ama-ground deploy: refused: "
          << ama::station::unperformed_message("controller " + name, missing, args.value("--modules").has_value())
          << "\n";
    return 1;
  }
  if (const auto loop = ama::station::zero_time_loop(c, &modules)) {
    const bool strict = args.flag("--strict");
    notes << "ama-ground deploy: " << (strict ? "refused: " : "warning: ")
          << ama::station::zero_time_message("controller " + name, *loop) << "\n";
    if (strict) return 1;
  }
  const auto bound = ama::station::bound_module_ids(c.bindings());
  notes << name << ": realizable, verified; controller " << c.id().value << " (" << c.lts().num_states() << " states, "
        << c.lts().num_transitions() << " transitions), " << c.bindings().size() << " bound actions\n";
  if (auto w = cache.store(c); !w) {
    notes << "ama-ground deploy: cannot cache the controller: " << w.reason() << "\n";
    return 1;
  }

  ama::station::Station station(ama::cli_domain(args), key);
  for (const auto& m : modules.modules) {
    const auto out = station.upload_module(ama::station::module_content(m), vehicle, timeout);
    if (out.result != ama::station::UploadResult::accepted) {
      report << "module " << m.id << (out.result == ama::station::UploadResult::rejected ? " rejected by " : ": ")
             << (out.result == ama::station::UploadResult::rejected ? vehicle + ": " : std::string()) << out.reason
             << "\n";
      return out.result == ama::station::UploadResult::rejected ? 3 : 4;
    }
    notes << "module " << m.id << " (" << m.kind << ") stored on " << vehicle << "\n";
  }
  const bool replace = args.flag("--replace");
  const auto out = station.upload(c, vehicle, timeout, bound, replace);
  if (out.result != ama::station::UploadResult::accepted) return ama::refused_exit(out, vehicle, report);
  notes << "accepted by " << vehicle << (out.detail.empty() ? "" : ": " + out.detail) << "\n";
  report << c.id().value << "\n";
  return 0;
}

}  // namespace ama::cli

namespace {

int run_deploy(const std::vector<std::string>& argv) { return ama::cli::deploy(argv, std::cout, std::cerr); }

const ama::cli::station_plugin::Registration reg{"deploy", run_deploy};

}  // namespace
