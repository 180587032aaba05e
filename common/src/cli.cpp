#include "ama/common/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <iostream>

#include "ama/common/progress.hpp"

namespace ama::cli {

Args::Args(const std::vector<std::string>& argv, const std::vector<std::string>& value_options,
           const std::vector<std::string>& flags) {
  auto is_value = [&](const std::string& n) {
    return std::find(value_options.begin(), value_options.end(), n) != value_options.end();
  };
  auto is_flag = [&](const std::string& n) { return std::find(flags.begin(), flags.end(), n) != flags.end(); };
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && a != "-") {
      std::string name = a, val;
      bool has_inline = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        val = a.substr(eq + 1);
        has_inline = true;
      }
      if (is_flag(name) && !has_inline) {
        flags_[name] = true;
      } else if (is_value(name)) {
        if (!has_inline) {
          if (i + 1 >= argv.size()) throw UsageError("option " + name + " needs a value");
          val = argv[++i];
        }
        values_.emplace(name, val);
      } else {
        throw UsageError("unknown option " + name);
      }
    } else {
      positionals_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::value_or(const std::string& name, const std::string& fallback) const {
  auto v = value(name);
  return v ? *v : fallback;
}

std::string Args::required(const std::string& name) const {
  auto v = value(name);
  if (!v) throw UsageError("missing required option " + name);
  return *v;
}

double Args::number_or(const std::string& name, double fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const double d = std::stod(*v, &used);
    if (used != v->size()) throw UsageError("option " + name + " expects a number, got '" + *v + "'");
    return d;
  } catch (const std::invalid_argument&) {
    throw UsageError("option " + name + " expects a number, got '" + *v + "'");
  } catch (const std::out_of_range&) {
    throw UsageError("option " + name + " is out of range: '" + *v + "'");
  }
}

std::uint32_t dds_domain(const Args& args) {
  double fallback = 0.0;
  if (const char* env = std::getenv("AMA_DDS_DOMAIN"); env != nullptr && *env != '\0') {
    const std::string text = env;
    std::size_t used = 0;
    try {
      fallback = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size()) throw UsageError("AMA_DDS_DOMAIN expects a number, got '" + text + "'");
  }
  const double d = args.number_or("--domain", fallback);
  if (d < 0 || d > 232) throw UsageError("--domain (or AMA_DDS_DOMAIN) must be between 0 and 232");
  return static_cast<std::uint32_t>(d);
}

std::vector<std::string> Args::values(const std::string& name) const {
  std::vector<std::string> out;
  auto [b, e] = values_.equal_range(name);
  for (auto it = b; it != e; ++it) out.push_back(it->second);
  return out;
}

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

int run_main(const std::string& program, const std::string& description, int argc, char** argv) {
  auto& cmds = registry();
  std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  auto print_help = [&](std::ostream& os) {
    os << "usage: " << program << " COMMAND [ARGS...]\n\n" << description << "\n\ncommands:\n";
    for (const auto& c : cmds)
      os << "  " << c.name << std::string(c.name.size() < 10 ? 10 - c.name.size() : 1, ' ') << c.summary << "\n";
    os << "\n" << program << " COMMAND --help shows a command's usage.\n";
  };
  if (argc < 2) {
    print_help(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << program << " 0.1.0\n";
    return 0;
  }
  auto it = std::find_if(cmds.begin(), cmds.end(), [&](const Command& c) { return c.name == name; });
  if (it == cmds.end()) {
    std::cerr << program << ": unknown command '" << name << "'\n";
    print_help(std::cerr);
    return 2;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  if (std::find(args.begin(), args.end(), "--help") != args.end() ||
      std::find(args.begin(), args.end(), "-h") != args.end()) {
    std::cout << "usage: " << program << " " << it->usage << "\n";
    return 0;
  }
  try {
    return it->run(args);
  } catch (const UsageError& e) {
    std::cerr << program << " " << name << ": " << e.what() << "\nusage: " << program << " " << it->usage << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    const std::string what = progress::failed_activity();
    std::cerr << program << " " << name << ": error: out of memory" << (what.empty() ? std::string() : " while " + what)
              << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program << " " << name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ama::cli
