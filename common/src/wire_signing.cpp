#include <string_view>

#include "ama/common/sha256.hpp"
#include "ama/wire/signing.hpp"

namespace ama::wire {
namespace {

class Payload {
 public:
  Payload(const char* kind, const char* vehicle_id, std::uint32_t schema_version, std::uint64_t sequence) {
    bytes_ = "AMA-SIG-1";
    str(kind);
    str(vehicle_id);
    u64(schema_version);
    u64(sequence);
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  }
  void str(const char* s) { str(std::string_view(s ? s : "")); }
  void str(std::string_view s) {
    u64(s.size());
    bytes_.append(s);
  }
  void strings(const dds_sequence_string& seq) {
    const std::uint32_t n = seq._buffer ? seq._length : 0;
    u64(n);
    for (std::uint32_t i = 0; i < n; ++i) str(seq._buffer[i]);
  }
  void body(const ama_wire_ControllerBody& b) {
    str(b.controller_id);
    str(b.name);
    str(b.hash);  // the content (actions, states, transitions) as the vehicle checks it against this hash
    const std::uint32_t n = b.bindings._buffer ? b.bindings._length : 0;
    u64(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      str(b.bindings._buffer[i].action);
      str(b.bindings._buffer[i].module_id);
    }
  }
  std::string take() && { return std::move(bytes_); }

 private:
  std::string bytes_;
};

}  // namespace

std::string signing_payload(const ama_wire_ControllerPackage& m) {
  Payload p("controller", m.vehicle_id, m.schema_version, m.sequence_number);
  p.body(m.controller);
  p.strings(m.modules);
  p.u64(m.replace ? 1 : 0);
  return std::move(p).take();
}

std::string signing_payload(const ama_wire_UpdatePackage& m) {
  Payload p("update", m.vehicle_id, m.schema_version, m.sequence_number);
  p.str(m.update_id);
  p.str(m.old_controller_id);
  p.str(m.old_controller_hash);
  p.body(m.update_controller);
  const std::uint32_t n = m.state_map._buffer ? m.state_map._length : 0;
  p.u64(n);
  for (std::uint32_t i = 0; i < n; ++i) p.u64(m.state_map._buffer[i]);
  p.strings(m.modules_bind);
  p.strings(m.modules_unbind);
  return std::move(p).take();
}

std::string signing_payload(const ama_wire_ModulePackage& m) {
  Payload p("module", m.vehicle_id, m.schema_version, m.sequence_number);
  p.str(m.module_id);
  p.str(m.kind);
  p.str(m.parameters_json);
  const std::uint32_t n = m.payload._buffer ? m.payload._length : 0;
  p.str(sha256_hex(std::string_view(reinterpret_cast<const char*>(m.payload._buffer), n)));
  return std::move(p).take();
}

std::string signing_payload(const ama_wire_Command& m) {
  Payload p("command", m.vehicle_id, m.schema_version, m.command_id);
  p.u64(static_cast<std::uint64_t>(m.kind));
  p.str(m.argument);
  return std::move(p).take();
}

}  // namespace ama::wire
