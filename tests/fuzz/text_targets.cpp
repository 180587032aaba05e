// Fuzz targets over text inputs: the FSP front end and the JSON files the tools read.
#include <cstdio>
#include <cstdlib>
#include <string>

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

int world(const std::uint8_t* data, std::size_t size) {
  auto w = sim::parse_world(text_of(data, size));
  if (!w) require(!w.reason().empty(), "a refused world says why");
  return 0;
}

}  // namespace ama::fuzz
