// Fuzz targets over the wire: the vehicle's checks and decoders of every package and the command,
// on messages as Cyclone DDS delivers them (fuzz_input.hpp builds them from the bytes).
#include <string>

#include "ama/wire/adapter.hpp"
#include "ama/wire/signing.hpp"
#include "fuzz_input.hpp"
#include "harnesses.hpp"

namespace ama::fuzz {

namespace {

// Claimed sizes are capped: what a package may claim is the decoder's limit (docs/wire.md); the
// fuzzer explores content, not the cost of a claim at the limit.
constexpr std::uint32_t kStates = 4096;
constexpr std::uint32_t kElements = 512;

ama_wire_ControllerBody body(FuzzInput& in) {
  ama_wire_ControllerBody b{};
  b.controller_id = in.str();
  b.name = in.str();
  b.hash = in.str(80);
  in.seq<ama_wire_Action>(b.actions, kElements, [&] { return ama_wire_Action{in.str(16), in.boolean()}; });
  b.num_states = in.count(kStates);
  b.initial_state = in.count(kStates);
  in.seq<ama_wire_Transition>(b.transitions, kElements, [&] {
    return ama_wire_Transition{in.count(kStates), in.count(kElements), in.count(kStates)};
  });
  in.seq<ama_wire_Binding>(b.bindings, kElements, [&] { return ama_wire_Binding{in.str(16), in.str(16)}; });
  return b;
}

void strings(FuzzInput& in, dds_sequence_string& s) {
  in.seq<char*>(s, kElements, [&] { return in.str(16); });
}

void signature(FuzzInput& in, char*& signer, dds_sequence_octet& sig) {
  signer = in.str(40);
  in.seq<std::uint8_t>(sig, 80, [&] { return in.byte(); });
}

// What the vehicle does with every message before acting on it: its signature check (no keys are
// trusted here, so every message is refused, after the payload is built) and its signing payload.
template <class M>
void check_signature(const M& m) {
  const signing::TrustedKeys none;
  require(!wire::signature_problem(m, none).empty(), "an untrusted message is refused");
  (void)wire::signing_payload(m);
}

}  // namespace

int wire_controller(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  ama_wire_ControllerPackage m{};
  m.vehicle_id = in.str();
  m.schema_version = in.boolean() ? wire::kSchemaVersion : in.u32();
  m.sequence_number = in.u64();
  m.controller = body(in);
  strings(in, m.modules);
  m.replace = in.boolean();
  signature(in, m.signer, m.signature);
  check_signature(m);
  auto r = wire::from_wire(m);
  if (r)
    require(r.value().controller.lts().num_states() == m.controller.num_states, "states as claimed");
  else
    require(!r.reason().empty(), "a refused package says why");
  return 0;
}

int wire_update(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  ama_wire_UpdatePackage m{};
  m.vehicle_id = in.str();
  m.schema_version = in.boolean() ? wire::kSchemaVersion : in.u32();
  m.sequence_number = in.u64();
  m.update_id = in.str();
  m.old_controller_id = in.str();
  m.old_controller_hash = in.str(80);
  m.update_controller = body(in);
  in.seq<std::uint32_t>(m.state_map, kStates, [&] { return in.count(kStates); });
  strings(in, m.modules_bind);
  strings(in, m.modules_unbind);
  signature(in, m.signer, m.signature);
  check_signature(m);
  auto r = wire::from_wire(m);
  if (!r) require(!r.reason().empty(), "a refused package says why");
  return 0;
}

int wire_module(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  ama_wire_ModulePackage m{};
  m.vehicle_id = in.str();
  m.module_id = in.str();
  m.schema_version = in.boolean() ? wire::kSchemaVersion : in.u32();
  m.sequence_number = in.u64();
  m.kind = in.str();
  m.parameters_json = in.str(4096);
  in.seq<std::uint8_t>(m.payload, 4096, [&] { return in.byte(); });
  signature(in, m.signer, m.signature);
  check_signature(m);
  auto r = wire::from_wire(m);
  if (r)
    require(!r.value().module.module_id.empty() && !r.value().module.kind.empty(), "a module has an id and a kind");
  else
    require(!r.reason().empty(), "a refused package says why");
  return 0;
}

int wire_command(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  ama_wire_Command m{};
  m.vehicle_id = in.str();
  m.schema_version = in.boolean() ? wire::kSchemaVersion : in.u32();
  m.command_id = in.u64();
  m.kind = static_cast<ama_wire_CommandKind>(in.byte() % 6);
  m.argument = in.str(256);
  signature(in, m.signer, m.signature);
  check_signature(m);
  (void)wire::from_wire_str(m.argument);
  return 0;
}

}  // namespace ama::fuzz
