// Fuzz targets over file inputs: the FSP front end, the JSON files the tools read, and the
// controller and update files (JSON or binary).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/lts/model.hpp"
#include "ama/sim/world.hpp"
#include "ama/spec/ast.hpp"
#include "ama/station/modules_file.hpp"
#include "harnesses.hpp"

namespace ama::fuzz {

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

namespace {
std::string text_of(const std::uint8_t* data, std::size_t size) { return {reinterpret_cast<const char*>(data), size}; }
}  // namespace

int fsp(const std::uint8_t* data, std::size_t size) {
  const std::string text = text_of(data, size);
  for (const auto& d : spec::parse(text, "fuzz.lts").diagnostics) {
    require(d.location.line >= 1 && d.location.column >= 1, "every parse diagnostic is located");
    require(!spec::format(d).empty(), "every diagnostic formats");
  }
  auto model = lts::compile_model_text(text, "fuzz.lts");
  model.set_state_limit(20'000);
  for (const auto& d : model.definitions()) {
    auto l = model.lts(d.name);
    if (l) require(l.value() != nullptr, "a built Lts");
  }
  return 0;
}

int mission(const std::uint8_t* data, std::size_t size) {
  auto m = discretizer::mission_from_json(text_of(data, size));
  if (!m) require(!m.reason().empty(), "a refused mission says why");
  return 0;
}

int modules(const std::uint8_t* data, std::size_t size) {
  auto m = station::modules_file_from_json(text_of(data, size));
  if (!m) require(!m.reason().empty(), "a refused modules file says why");
  return 0;
}

// Both readers on the same bytes (JSON or binary, told apart by content). A refusal says why; a
// binary document accepted is canonical: written again, it is the same bytes; either form read
// back from its binary form keeps its hash.
int controller_file(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = text_of(data, size);
  const bool binary = is_binary_document(bytes);
  if (auto c = controller_from_document(bytes); !c) {
    require(!c.reason().empty(), "a refused controller file says why");
  } else {
    const std::string again = controller_to_binary(c.value());
    if (binary) require(again == bytes, "an accepted binary controller is written again byte for byte");
    auto back = controller_from_binary(again);
    require(back.ok() && back.value().hash() == c.value().hash(), "a controller read back keeps its hash");
  }
  if (auto u = update_from_document(bytes); !u) {
    require(!u.reason().empty(), "a refused update file says why");
  } else {
    const std::string again = update_to_binary(u.value());
    if (binary) require(again == bytes, "an accepted binary update is written again byte for byte");
    auto back = update_from_binary(again);
    require(back.ok() && back.value() == u.value(), "an update read back is the same update");
  }
  return 0;
}

int world(const std::uint8_t* data, std::size_t size) {
  auto w = sim::parse_world(text_of(data, size));
  if (!w) require(!w.reason().empty(), "a refused world says why");
  return 0;
}

}  // namespace ama::fuzz
