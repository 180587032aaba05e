#pragma once
/// Command-line parsing shared by the ama binaries: positionals, `--name value`, `--flag`.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ama::cli {

/// Thrown for usage errors; main prints it with the command's usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parsed arguments. Options are declared up front so that unknown ones are usage errors.
class Args {
 public:
  /// `value_options` take a value (`--out FILE` or `--out=FILE`); `flags` take none.
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& value_options,
       const std::vector<std::string>& flags);

  [[nodiscard]] const std::vector<std::string>& positionals() const { return positionals_; }
  [[nodiscard]] bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  [[nodiscard]] std::optional<std::string> value(const std::string& name) const;
  [[nodiscard]] std::string value_or(const std::string& name, const std::string& fallback) const;
  [[nodiscard]] std::string required(const std::string& name) const;
  [[nodiscard]] double number_or(const std::string& name, double fallback) const;
  /// All values given for a repeatable option.
  [[nodiscard]] std::vector<std::string> values(const std::string& name) const;

 private:
  std::vector<std::string> positionals_;
  std::multimap<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

/// The DDS domain of a command: --domain N, else $AMA_DDS_DOMAIN, else 0; a value outside 0-232
/// (or an AMA_DDS_DOMAIN that is not a number) is a UsageError.
[[nodiscard]] std::uint32_t dds_domain(const Args& args);

/// A subcommand of a binary: `name`, one-line summary, usage text, and its entry point.
struct Command {
  std::string name;
  std::string summary;
  std::string usage;
  std::function<int(const std::vector<std::string>& args)> run;
};

/// Commands register themselves at static-initialisation time (one cmd_*.cpp per command).
std::vector<Command>& registry();
struct Registration {
  explicit Registration(Command c) { registry().push_back(std::move(c)); }
};

/// Dispatches argv[1] to a registered command; prints help for `--help`, `help`, or no command.
int run_main(const std::string& program, const std::string& description, int argc, char** argv);

}  // namespace ama::cli
