#pragma once
// The model-reading option shared by the subcommands that read an MTSA/FSP model.

#include <cstddef>
#include <iostream>
#include <string>

#include "ama/common/cli.hpp"
#include "ama/lts/model.hpp"

namespace ama::cli {

inline constexpr const char* kUndefinedAsStop = "--undefined-as-stop";

inline constexpr const char* kModelUsage =
    "  --undefined-as-stop: a reference to a local process that is not defined (`b -> D` with no\n"
    "  `D = ...`) is read as STOP with a warning, as older MTSA models expect; by default it is an\n"
    "  error at the reference.\n";

/// Compiles `file` with the options given on the command line.
inline lts::CompiledModel compile_model(const Args& args, const std::string& file) {
  lts::CompileOptions options;
  options.undefined_as_stop = args.flag(kUndefinedAsStop);
  return lts::compile_model_file(file, options);
}

/// Prints to stderr the diagnostics of `model` from the `printed`-th on (those that building
/// processes on demand added, e.g. during synthesis) and moves `printed` past them. Returns
/// whether one of them is an error.
inline bool print_new_diagnostics(const lts::CompiledModel& model, std::size_t& printed) {
  bool error = false;
  const auto& diags = model.diagnostics();
  for (; printed < diags.size(); ++printed) {
    std::cerr << spec::format(diags[printed]) << "\n";
    error = error || diags[printed].severity == spec::Severity::error;
  }
  return error;
}

}  // namespace ama::cli
