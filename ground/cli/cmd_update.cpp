// ama-ground update MODEL --controller UPD --vehicle ID [--modules modules.json]: synthesise a
// Dynamic Controller Update against the controller the vehicle runs, publish it, wait for the hot-swap.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <iostream>
#include <map>

#include "ama/common/cli.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/station/controller_cache.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/station/station.hpp"
#include "ama/station/zero_time.hpp"
#include "domain.hpp"
#include "model_cli.hpp"
#include "refused.hpp"
#include "station_actions.hpp"
#include "station_cli.hpp"
#include "station_plugin.hpp"

namespace {

// Bindings of `c` by action name, as the running controller binds them (used without a modules file).
ama::Controller bind_like(const ama::Controller& c, const ama::Controller& running) {
  std::map<std::string, std::string> by_action;
  for (const auto& b : running.bindings()) by_action[b.action] = b.module;
  std::vector<ama::ActionBinding> bindings;
  for (const auto& name : c.alphabet().names())
    if (auto it = by_action.find(name); it != by_action.end()) bindings.push_back({name, it->second});
  return ama::Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(), std::move(bindings),
                               c.id().value)
      .value();
}

/// --follow: the update's phases as the vehicle reports them, until its new mission started (0) or
/// `seconds` passed (4).
int follow(ama::station::Station& station, std::ostream& report, const std::string& vehicle,
           const std::string& update_id, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
  auto phase = ama::UpdatePhase::hot_swapped;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto s = station.status(vehicle, std::chrono::milliseconds(500));
    if (!s || s->update_id != update_id || s->update_phase == phase) continue;
    phase = s->update_phase;
    report << "phase " << ama::to_string(phase) << " at vehicle time " << s->time << " s\n" << std::flush;
    if (phase == ama::UpdatePhase::new_started) return 0;
  }
  report << "timeout: " << update_id << " on " << vehicle << " did not start its new mission within " << seconds
         << " s (last phase " << ama::to_string(phase) << ")\n";
  return 4;
}

}  // namespace

namespace ama::cli {

int update(const std::vector<std::string>& argv, std::ostream& report, std::ostream& notes) {
  ama::cli::Args args(argv,
                      ama::cli::with_model_options(ama::with_station_options(
                          {"--controller", "--vehicle", "--modules", "--cache", "--timeout", "--domain", "--follow"})),
                      ama::cli::with_model_flags({"--strict"}));
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one MODEL file");
  const std::string model_file = args.positionals()[0];
  const std::string name = args.required("--controller");
  const std::string vehicle = args.required("--vehicle");
  const double timeout_s = args.number_or("--timeout", 20.0);
  if (timeout_s <= 0) throw ama::cli::UsageError("--timeout must be positive");
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  const double follow_s = args.number_or("--follow", 0.0);
  if (follow_s < 0) throw ama::cli::UsageError("--follow must not be negative");
  const ama::station::ControllerCache cache(args.value_or("--cache", ama::station::ControllerCache::default_dir()));
  std::optional<ama::station::ModulesFile> modules;
  if (auto m = args.value("--modules")) {
    auto f = ama::station::read_modules_file(*m);
    if (!f) {
      notes << "ama-ground update: " << f.reason() << "\n";
      return 1;
    }
    modules = std::move(f).value();
  }

  auto station = ama::cli_station(args);
  const auto status = station.status(vehicle, timeout);
  if (!status) {
    report << "timeout: no status from vehicle '" << vehicle << "' within " << timeout_s << " s\n";
    return 4;
  }
  if (status->controller_id.empty()) {
    report << "vehicle " << vehicle << " runs no controller; deploy one first\n";
    return 3;
  }
  notes << vehicle << " runs " << status->controller_id << " (" << ama::to_string(status->mode) << ", state "
        << status->controller_state << ")\n";
  auto running = cache.load(status->controller_id, status->controller_hash);
  if (!running) {
    notes << "ama-ground update: " << running.reason() << "\n";
    return 1;
  }

  auto model = ama::cli::compile_model(args, model_file);
  std::size_t printed = 0;
  ama::cli::print_new_diagnostics(model, printed, notes);
  if (!model.ok()) return 1;
  ama::dcu::ModelUpdateOptions options;
  options.deployed = &running.value();
  // An update of a running update: the chain the vehicle flew, from the cache.
  auto chain = cache.chain_of(running.value());
  if (!chain) {
    notes << "ama-ground update: " << chain.reason() << "\n";
    return 1;
  }
  if (!chain.value().second.empty()) {
    options.first = &chain.value().first;
    options.flown = chain.value().second;
    notes << vehicle << " runs update " << options.flown.back().update_id << " (" << options.flown.size()
          << " update(s) since " << options.first->id().value << " was deployed)\n";
  }
  auto r = ama::dcu::synthesise_update_in_model(model, name, options);
  const bool located = ama::cli::print_new_diagnostics(model, printed, notes);
  if (!r) {
    if (!located) notes << model_file << ": error: " << r.reason() << "\n";
    return 1;
  }
  const auto& o = r.value().outcome;
  if (!o.realizable || !o.update) {
    notes << name << ": unrealizable: " << o.reason() << "\n";
    return 1;
  }
  if (o.verification && !o.verification->ok()) {
    notes << name << ": verification FAILED: " << ama::synthesis::to_string(o.verification->failed) << ": "
          << o.verification->message << "\n";
    return 1;
  }
  ama::ControllerUpdate u = *o.update;
  u.update_controller = modules ? ama::station::with_update_bindings(u.update_controller, *modules)
                                : bind_like(u.update_controller, running.value());
  {
    // Every controllable action C' takes must be performed by a module, or be logical: those of the
    // modules file, or without one those the running controller takes unbound (accepted when it
    // was deployed).
    ama::station::ModulesFile logical;
    if (modules)
      logical = *modules;
    else
      logical.logical = ama::station::unperformed_actions(running.value(), ama::station::ModulesFile{});
    const auto missing = ama::station::unperformed_actions(u.update_controller, logical);
    if (!missing.empty()) {
      notes << "ama-ground update: refused: "
            << ama::station::unperformed_message("update controller " + u.update_controller.name(), missing,
                                                 modules.has_value())
            << "\n";
      return 1;
    }
  }
  if (const auto loop = ama::station::zero_time_loop(u.update_controller, modules ? &*modules : nullptr)) {
    const bool strict = args.flag("--strict");
    notes << "ama-ground update: " << (strict ? "refused: " : "warning: ")
          << ama::station::zero_time_message("update controller " + u.update_controller.name(), *loop) << "\n";
    if (strict) return 1;
  }
  if (modules) {
    u.modules_bind = modules->update_bind;
    u.modules_unbind = modules->update_unbind;
  }
  notes << name << ": realizable, verified; update " << u.update_id << ": C' " << u.update_controller.lts().num_states()
        << " states, f over " << u.state_map.size() << " old states; reconfigure binds [";
  for (std::size_t i = 0; i < u.modules_bind.size(); ++i) notes << (i ? ", " : "") << u.modules_bind[i];
  notes << "] unbinds [";
  for (std::size_t i = 0; i < u.modules_unbind.size(); ++i) notes << (i ? ", " : "") << u.modules_unbind[i];
  notes << "]\n";
  if (auto w = cache.store(u.update_controller); !w) {
    notes << "ama-ground update: cannot cache the update controller: " << w.reason() << "\n";
    return 1;
  }
  if (auto w = cache.store_update(u); !w) {
    notes << "ama-ground update: cannot cache the update: " << w.reason() << "\n";
    return 1;
  }
  if (modules)
    for (const auto& m : modules->modules) {
      const auto out = station.upload_module(ama::station::module_content(m), vehicle, timeout);
      if (out.result != ama::station::UploadResult::accepted) {
        report << "module " << m.id << ": " << out.reason << "\n";
        return out.result == ama::station::UploadResult::rejected ? 3 : 4;
      }
    }
  const auto out = station.upload_update(u, vehicle, timeout);
  if (out.result != ama::station::UploadResult::accepted) return ama::refused_exit(out, vehicle, report);
  report << "hot-swapped " << u.update_id << " on " << vehicle << ": old state " << out.swap_old_state << " of "
         << status->controller_id << " -> f = " << u.state_map.at(out.swap_old_state) << " -> state "
         << out.swap_new_state << " of " << u.update_controller.id().value << "\n";
  if (!out.detail.empty()) notes << "vehicle: " << out.detail << "\n";
  if (follow_s > 0) return follow(station, report, vehicle, u.update_id, follow_s);
  return 0;
}

}  // namespace ama::cli

namespace {

int run_update(const std::vector<std::string>& argv) { return ama::cli::update(argv, std::cout, std::cerr); }

const ama::cli::station_plugin::Registration reg{"update", run_update};

}  // namespace
