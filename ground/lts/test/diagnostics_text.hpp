#pragma once
// The diagnostics of a compiled model as text, one per line, for test failure messages.
#include <string>

#include "ama/lts/model.hpp"

namespace ama::lts::test {

inline std::string diags(const CompiledModel& m) {
  std::string s;
  for (const auto& d : m.diagnostics()) s += spec::format(d) + "\n";
  return s;
}

}  // namespace ama::lts::test
