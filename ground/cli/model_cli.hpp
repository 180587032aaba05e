#pragma once
// The model-reading option shared by the subcommands that read an MTSA/FSP model.

#include <cstddef>
#include <iostream>
#include <string>
#include <vector>

#include "ama/common/cli.hpp"
#include "ama/common/progress.hpp"
#include "ama/lts/model.hpp"

namespace ama::cli {

inline constexpr const char* kUndefinedAsStop = "--undefined-as-stop";

inline constexpr const char* kMaxStates = "--max-states";
inline constexpr const char* kMaxMemory = "--max-memory";
inline constexpr const char* kQuiet = "--quiet";
inline constexpr double kDefaultMaxStates = 20'000'000;

/// The value options of every subcommand that reads a model, added to its own.
inline std::vector<std::string> with_model_options(std::vector<std::string> options) {
  options.push_back(kMaxStates);
  options.push_back(kMaxMemory);
  return options;
}
/// The flags of every subcommand that reads a model, added to its own.
inline std::vector<std::string> with_model_flags(std::vector<std::string> flags) {
  flags.push_back(kUndefinedAsStop);
  flags.push_back(kQuiet);
  return flags;
}

inline constexpr const char* kModelUsage =
    "  --undefined-as-stop: a reference to a local process that is not defined (`b -> D` with no\n"
    "  `D = ...`) is read as STOP with a warning, as older MTSA models expect; by default it is an\n"
    "  error at the reference.\n"
    "  Budgets: a process, composition or game larger than --max-states (default 20,000,000) is an\n"
    "  error at its definition; when the process's memory passes --max-memory MB (default 3/4 of the\n"
    "  machine's memory, or of its cgroup's limit) the work stops naming what was being built. Work\n"
    "  that lasts more than a second prints progress to stderr (states so far, rate, memory) unless\n"
    "  --quiet.\n";

/// Applies --max-memory and --quiet (progress lines and the memory budget); returns --max-states.
inline std::size_t apply_budgets(const Args& args) {
  const double states = args.number_or(kMaxStates, kDefaultMaxStates);
  if (!(states >= 1)) throw UsageError("--max-states must be at least 1");
  progress::Settings s;
  s.out = args.flag(kQuiet) ? nullptr : &std::cerr;
  if (auto mb = args.value(kMaxMemory)) {
    const double v = args.number_or(kMaxMemory, 0);
    if (!(v >= 1)) throw UsageError("--max-memory must be at least 1 (MB), not '" + *mb + "'");
    s.max_memory_bytes = static_cast<std::size_t>(v * 1024 * 1024);
  } else {
    s.max_memory_bytes = progress::default_memory_budget();
  }
  progress::configure(s);
  return static_cast<std::size_t>(states);
}

/// Compiles `file` with the options given on the command line (and applies the budgets).
inline lts::CompiledModel compile_model(const Args& args, const std::string& file) {
  const std::size_t max_states = apply_budgets(args);
  lts::CompileOptions options;
  options.undefined_as_stop = args.flag(kUndefinedAsStop);
  auto model = lts::compile_model_file(file, options);
  model.set_state_limit(max_states);
  return model;
}

/// Prints to `to` (default stderr) the diagnostics of `model` from the `printed`-th on (those that
/// building processes on demand added, e.g. during synthesis) and moves `printed` past them.
/// Returns whether one of them is an error.
inline bool print_new_diagnostics(const lts::CompiledModel& model, std::size_t& printed, std::ostream& to = std::cerr) {
  bool error = false;
  const auto& diags = model.diagnostics();
  for (; printed < diags.size(); ++printed) {
    to << spec::format(diags[printed]) << "\n";
    error = error || diags[printed].severity == spec::Severity::error;
  }
  return error;
}

}  // namespace ama::cli
