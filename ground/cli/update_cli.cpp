#include "update_cli.hpp"

#include <sys/resource.h>

#include <chrono>
#include <iostream>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/dcu/model_update.hpp"

namespace ama::cli {
namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

Result<std::optional<Controller>> read_deployed(const std::optional<std::string>& file) {
  if (!file) return std::optional<Controller>{};
  auto text = read_file(*file);
  if (!text) return Failure{text.reason()};
  auto c = controller_from_document(text.value());
  if (!c) return Failure{*file + ": " + c.reason()};
  return std::optional<Controller>(std::move(c).value());
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

int synth_update(lts::CompiledModel& model, const std::string& name,
                 const std::optional<std::string>& old_controller_file, const std::optional<std::string>& out,
                 bool json, nlohmann::json& j, synthesis::Strategy strategy, bool guided) {
  auto deployed = read_deployed(old_controller_file);
  if (!deployed) {
    std::cerr << "error: " << deployed.reason() << "\n";
    return 1;
  }
  dcu::ModelUpdateOptions options;
  if (deployed.value()) options.deployed = &*deployed.value();
  options.update.strategy = strategy;
  options.update.guided = guided;
  const auto started = std::chrono::steady_clock::now();
  options.update.progress = [started](const char* stage, std::size_t count) {
    if (std::chrono::steady_clock::now() - started < std::chrono::seconds(1)) return;
    std::cerr << "  " << stage << ": " << count << "\n";
  };
  auto r = dcu::synthesise_update_in_model(model, name, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!r) {
    std::cerr << "error: " << r.reason() << "\n";
    return 1;
  }
  const auto& o = r.value().outcome;
  j["controller"] = name;
  j["kind"] = "update";
  j["result"] = o.realizable ? "realizable" : "unrealizable";
  j["game_states"] = o.game_states;
  j["game_transitions"] = o.game_transitions;
  j["old_controller"] = r.value().old_controller.id().value;
  j["old_controller_hash"] = r.value().old_controller.hash();
  j["old_system_states"] = o.old_system_states;
  j["strategy"] = o.strategy;
  if (o.strategy == "on-the-fly") {
    j["states_expanded"] = o.states_expanded;
    j["game_solves"] = o.game_solves;
  }
  if (!o.note.empty()) j["strategy_note"] = o.note;
  j["controller_states"] = o.controller_states;
  j["controller_transitions"] = o.controller_transitions;
  j["state_map_size"] = o.update ? o.update->state_map.size() : 0;
  j["unreachable_old_states"] = o.unreachable_old_states;
  j["not_swappable_states"] = o.not_swappable_states;
  j["theta_given"] = o.theta_given;
  j["seconds"] = seconds;
  j["peak_rss_mb"] = peak_rss_mb();
  j["reason"] = o.reason();
  if (!r.value().note.empty()) j["note"] = r.value().note;
  if (!o.warnings.empty()) j["warnings"] = o.warnings;
  int status = 0;
  if (o.verification) {
    j["verified"] = o.verification->ok();
    j["checked"] = o.verification->checked;
    j["verified_states"] = o.verification->product_states;
    if (!o.verification->ok()) {
      j["verification_failure"] =
          std::string(synthesis::to_string(o.verification->failed)) + ": " + o.verification->message;
      status = 1;
    }
  }
  if (o.explanation) {
    j["failed_part"] = o.failed_part;
    j["trace"] = o.explanation->trace;
    j["cycle"] = o.explanation->cycle;
  }
  if (o.update) {
    j["update_id"] = o.update->update_id;
    if (out) {
      auto w = write_file_atomic(*out, update_to_json(*o.update));
      if (!w) {
        std::cerr << *out << ": error: " << w.reason() << "\n";
        return 1;
      }
      j["file"] = *out;
    }
  }
  if (!json) {
    std::cout << name << ": " << j["result"].get<std::string>() << " (dynamic controller update)\n";
    std::cout << "  old controller: " << r.value().old_controller.id().value << " ("
              << r.value().old_controller.lts().num_states() << " states)"
              << (r.value().note.empty() ? "" : "; " + r.value().note) << "\n";
    if (o.strategy == "on-the-fly")
      std::cout << "  game (on the fly): " << o.game_states << " states reached, " << o.states_expanded << " expanded, "
                << o.game_transitions << " transitions, " << o.game_solves << " partial solves\n";
    else
      std::cout << "  game: " << o.game_states << " states, " << o.game_transitions << " transitions (old system "
                << o.old_system_states << " states)\n";
    if (!o.note.empty()) std::cout << "  note: " << o.note << "\n";
    if (o.update) {
      std::cout << "  update controller C': " << o.controller_states << " states, " << o.controller_transitions
                << " transitions; state map f: " << o.update->state_map.size() << " old states"
                << (o.unreachable_old_states ? " (" + std::to_string(o.unreachable_old_states) + " never reached)" : "")
                << (o.not_swappable_states ? " (" + std::to_string(o.not_swappable_states) +
                                                 " where the running update has not completed: not hot-swapped there)"
                                           : "")
                << "; transition requirement " << (o.theta_given ? "given" : "none (true)")
                << (j.contains("file") ? " -> " + j["file"].get<std::string>() : "") << "\n";
    } else {
      std::cout << "  reason: " << o.reason() << "\n";
    }
    for (const auto& w : o.warnings) std::cout << "  warning: " << w << "\n";
    std::cout << "  time: " << seconds << " s, peak memory: " << j["peak_rss_mb"].get<double>() << " MB\n";
    if (o.verification) {
      if (o.verification->ok())
        std::cout << "  verified: all checks hold from every hot-swap point (" << o.verification->product_states
                  << " states of C_u || update environment)\n";
      else
        std::cout << "  verification FAILED: " << j["verification_failure"].get<std::string>()
                  << "\n    trace: " << join(o.verification->trace) << "\n";
    }
  }
  return status;
}

int verify_update_file(lts::CompiledModel& model, const std::string& name, const std::string& update_file,
                       const std::optional<std::string>& old_controller_file) {
  auto text = read_file(update_file);
  if (!text) {
    std::cerr << update_file << ": error: " << text.reason() << "\n";
    return 2;
  }
  auto update = update_from_document(text.value());
  if (!update) {
    std::cerr << update_file << ": error: " << update.reason() << "\n";
    return 2;
  }
  auto deployed = read_deployed(old_controller_file);
  if (!deployed) {
    std::cerr << "error: " << deployed.reason() << "\n";
    return 2;
  }
  dcu::ModelUpdateOptions options;
  if (deployed.value()) options.deployed = &*deployed.value();
  auto problem = dcu::update_problem_from_model(model, name, options);
  if (!problem) {
    std::cerr << "error: " << problem.reason() << "\n";
    return 2;
  }
  const auto report = dcu::verify_update(problem.value().problem, update.value());
  if (report.ok()) {
    std::cout << "ok: " << update.value().update_id << " updates " << update.value().old_controller_id.value << " for "
              << name << ": from every hot-swap point, old safety until stopOldSpec, the transition requirement, new "
              << "safety from startNewSpec, the update completes and the new guarantees recur ("
              << report.product_states << " states of C_u || update environment)\n";
    return 0;
  }
  std::cout << "failed: " << synthesis::to_string(report.failed) << ": " << report.message << "\n";
  std::cout << "  trace: " << join(report.trace) << "\n";
  if (!report.cycle.empty()) std::cout << "  cycle: " << join(report.cycle) << "\n";
  return 1;
}

}  // namespace ama::cli
