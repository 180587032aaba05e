#include "ama/common/vehicle_messages.hpp"

#include "ama/common/sha256.hpp"

namespace ama {

const char* to_string(VehicleMode m) {
  switch (m) {
    case VehicleMode::idle:
      return "idle";
    case VehicleMode::launching:
      return "launching";
    case VehicleMode::running:
      return "running";
    case VehicleMode::updating:
      return "updating";
    case VehicleMode::fallback:
      return "fallback";
    case VehicleMode::done:
      return "done";
  }
  return "?";
}

const char* to_string(UpdatePhase p) {
  switch (p) {
    case UpdatePhase::none:
      return "none";
    case UpdatePhase::hot_swapped:
      return "hot_swapped";
    case UpdatePhase::old_stopped:
      return "old_stopped";
    case UpdatePhase::reconfigured:
      return "reconfigured";
    case UpdatePhase::new_started:
      return "new_started";
  }
  return "?";
}

const char* to_string(OperatorCommand c) {
  switch (c) {
    case OperatorCommand::start:
      return "start";
    case OperatorCommand::abort:
      return "abort";
    case OperatorCommand::hold:
      return "hold";
    case OperatorCommand::land:
      return "land";
    case OperatorCommand::rtl:
      return "rtl";
    case OperatorCommand::resume:
      return "resume";
  }
  return "?";
}

const char* to_string(AckResult r) {
  switch (r) {
    case AckResult::accepted:
      return "accepted";
    case AckResult::rejected:
      return "rejected";
    case AckResult::in_progress:
      return "in_progress";
    case AckResult::failed:
      return "failed";
  }
  return "?";
}

std::optional<OperatorCommand> operator_command_from_string(std::string_view s) {
  for (auto c : {OperatorCommand::start, OperatorCommand::abort, OperatorCommand::hold, OperatorCommand::land,
                 OperatorCommand::rtl, OperatorCommand::resume})
    if (s == to_string(c)) return c;
  return std::nullopt;
}

std::optional<UpdatePhase> update_phase_from_string(std::string_view s) {
  for (auto p : {UpdatePhase::none, UpdatePhase::hot_swapped, UpdatePhase::old_stopped, UpdatePhase::reconfigured,
                 UpdatePhase::new_started})
    if (s == to_string(p)) return p;
  if (s == "stopped_old") return UpdatePhase::old_stopped;
  if (s == "started_new") return UpdatePhase::new_started;
  return std::nullopt;
}

std::string module_content_hash(const ModuleContent& m) {
  std::string canonical = "ama-module-v1";
  for (const std::string* f : {&m.module_id, &m.kind, &m.parameters_json}) {
    const auto n = static_cast<std::uint32_t>(f->size());
    for (int i = 0; i < 4; ++i) canonical.push_back(static_cast<char>((n >> (8 * i)) & 0xffu));
    canonical += *f;
  }
  canonical.append(m.payload.begin(), m.payload.end());
  return "sha256:" + sha256_hex(canonical);
}

}  // namespace ama
