#include <nlohmann/json.hpp>

#include "ama/common/json_input.hpp"
#include "ama/common/sha256.hpp"
#include "ama/wire/adapter.hpp"
#include "ama/wire/enum_field.hpp"

namespace ama::wire {

BodyStorage::BodyStorage(const Controller& c) : id_(c.id().value), name_(c.name()), hash_(c.hash()) {
  const auto& alpha = c.alphabet();
  action_names_ = alpha.names();
  actions_.resize(alpha.size());
  for (LabelId l = 0; l < alpha.size(); ++l) actions_[l] = {wire_str(action_names_[l]), c.controllable(l)};
  const auto& lts = c.lts();
  transitions_.reserve(lts.num_transitions());
  for (StateId s = 0; s < lts.num_states(); ++s)
    for (const auto& e : lts.out(s)) transitions_.push_back({s, e.label, e.target});
  binding_strings_.reserve(c.bindings().size() * 2);
  for (const auto& b : c.bindings()) {
    binding_strings_.push_back(b.action);
    binding_strings_.push_back(b.module);
  }
  for (std::size_t i = 0; i < c.bindings().size(); ++i)
    bindings_.push_back({wire_str(binding_strings_[2 * i]), wire_str(binding_strings_[2 * i + 1])});
  body_.controller_id = wire_str(id_);
  body_.name = wire_str(name_);
  body_.hash = wire_str(hash_);
  body_.actions = {static_cast<std::uint32_t>(actions_.size()), static_cast<std::uint32_t>(actions_.size()),
                   actions_.data(), false};
  body_.num_states = static_cast<std::uint32_t>(lts.num_states());
  body_.initial_state = lts.initial();
  body_.transitions = {static_cast<std::uint32_t>(transitions_.size()), static_cast<std::uint32_t>(transitions_.size()),
                       transitions_.data(), false};
  body_.bindings = {static_cast<std::uint32_t>(bindings_.size()), static_cast<std::uint32_t>(bindings_.size()),
                    bindings_.data(), false};
}

BodyStorage::BodyStorage(RawBody raw) : id_(std::move(raw.id)), name_(std::move(raw.name)), hash_(std::move(raw.hash)) {
  for (auto& [n, c] : raw.actions) action_names_.push_back(n);
  for (std::size_t i = 0; i < raw.actions.size(); ++i)
    actions_.push_back({wire_str(action_names_[i]), raw.actions[i].second});
  transitions_ = std::move(raw.transitions);
  body_.controller_id = wire_str(id_);
  body_.name = wire_str(name_);
  body_.hash = wire_str(hash_);
  body_.actions = {static_cast<std::uint32_t>(actions_.size()), static_cast<std::uint32_t>(actions_.size()),
                   actions_.data(), false};
  body_.num_states = raw.num_states;
  body_.initial_state = raw.initial_state;
  body_.transitions = {static_cast<std::uint32_t>(transitions_.size()), static_cast<std::uint32_t>(transitions_.size()),
                       transitions_.data(), false};
  body_.bindings = {0, 0, nullptr, false};
}

Result<RawBody> raw_body_from_json(std::string_view text) {
  try {
    const auto j = json_input::parse(text);
    RawBody r;
    r.id = j.at("id").get<std::string>();
    r.name = j.at("name").get<std::string>();
    r.hash = j.at("hash").get<std::string>();
    for (const auto& a : j.at("actions"))
      r.actions.emplace_back(a.at("name").get<std::string>(), a.at("controllable").get<bool>());
    r.num_states = j.at("states").get<std::uint32_t>();
    r.initial_state = j.at("initial").get<std::uint32_t>();
    for (const auto& t : j.at("transitions"))
      r.transitions.push_back(
          {t.at(0).get<std::uint32_t>(), t.at(1).get<std::uint32_t>(), t.at(2).get<std::uint32_t>()});
    return r;
  } catch (const std::exception& e) {
    return Failure{std::string("cannot read controller document: ") + e.what()};
  }
}

StringSeq::StringSeq(std::vector<std::string> v) : values_(std::move(v)) {
  for (auto& s : values_) ptrs_.push_back(wire_str(s));
}

dds_sequence_string StringSeq::seq() const {
  return {static_cast<std::uint32_t>(ptrs_.size()), static_cast<std::uint32_t>(ptrs_.size()),
          const_cast<char**>(ptrs_.data()), false};
}

OutgoingControllerPackage::OutgoingControllerPackage(const Controller& c, std::string vehicle_id,
                                                     std::uint64_t sequence_number, std::vector<std::string> modules,
                                                     bool replace)
    : vehicle_id_(std::move(vehicle_id)), body_(c), modules_(std::move(modules)) {
  fill(sequence_number);
  msg_.replace = replace;
}

OutgoingControllerPackage::OutgoingControllerPackage(RawBody raw, std::string vehicle_id, std::uint64_t sequence_number)
    : vehicle_id_(std::move(vehicle_id)), body_(std::move(raw)) {
  fill(sequence_number);
}

void OutgoingControllerPackage::fill(std::uint64_t sequence_number) {
  msg_.vehicle_id = wire_str(vehicle_id_);
  msg_.schema_version = kSchemaVersion;
  msg_.sequence_number = sequence_number;
  msg_.controller = body_.body();
  msg_.modules = modules_.seq();
}

Result<Controller> body_from_wire(const ama_wire_ControllerBody& b) {
  if (auto size = check_controller_size(b.num_states, b.actions._length, b.transitions._length); !size)
    return Failure{size.reason()};
  if (b.actions._length > 0 && b.actions._buffer == nullptr) return Failure{"malformed action list"};
  if (b.transitions._length > 0 && b.transitions._buffer == nullptr) return Failure{"malformed transition list"};
  if (b.bindings._length > 0 && b.bindings._buffer == nullptr) return Failure{"malformed binding list"};
  if (b.initial_state >= b.num_states)
    return Failure{"initial state " + std::to_string(b.initial_state) + " is not a state (" +
                   std::to_string(b.num_states) + " states)"};
  std::vector<std::string> names;
  std::vector<bool> controllable;
  names.reserve(b.actions._length);
  controllable.reserve(b.actions._length);
  for (std::uint32_t i = 0; i < b.actions._length; ++i) {
    names.push_back(from_wire_str(b.actions._buffer[i].name));
    if (names.back().empty()) return Failure{"action " + std::to_string(i) + " has an empty name"};
    controllable.push_back(b.actions._buffer[i].controllable);
  }
  std::size_t twice = 0;
  auto indexed = Alphabet::from_names(std::move(names), twice);
  if (!indexed) return Failure{"action '" + from_wire_str(b.actions._buffer[twice].name) + "' listed twice"};
  Alphabet alphabet = std::move(*indexed);
  // Transitions in the order the sender writes them (by source, each row sorted by (action,
  // target) without duplicates) become the CSR arrays at once; any other order is sorted.
  bool canonical = true;
  for (std::uint32_t i = 0; i < b.transitions._length; ++i) {
    const auto& t = b.transitions._buffer[i];
    if (t.source >= b.num_states || t.target >= b.num_states)
      return Failure{"dangling transition " + std::to_string(i) + " (" + std::to_string(t.source) + " -> " +
                     std::to_string(t.target) + ", " + std::to_string(b.num_states) + " states)"};
    if (t.action >= alphabet.size())
      return Failure{"transition " + std::to_string(i) + " has unknown action " + std::to_string(t.action)};
    if (i > 0 && canonical) {
      const auto& p = b.transitions._buffer[i - 1];
      canonical = p.source < t.source ||
                  (p.source == t.source && (p.action < t.action || (p.action == t.action && p.target < t.target)));
    }
  }
  std::optional<Lts> lts;
  if (canonical) {
    std::vector<std::uint32_t> offsets(std::size_t{b.num_states} + 1, 0);
    std::vector<Edge> edges(b.transitions._length);
    for (std::uint32_t i = 0; i < b.transitions._length; ++i) {
      const auto& t = b.transitions._buffer[i];
      ++offsets[std::size_t{t.source} + 1];
      edges[i] = Edge{t.action, t.target};
    }
    for (std::size_t s = 0; s < b.num_states; ++s) offsets[s + 1] += offsets[s];
    std::string why;
    lts = Lts::from_csr(b.initial_state, alphabet.size(), std::move(offsets), std::move(edges), why);
    if (!lts) return Failure{why};
  } else {
    LtsBuilder builder(b.num_states);
    builder.set_initial(b.initial_state);
    for (LabelId l = 0; l < alphabet.size(); ++l) builder.add_label(l);
    for (std::uint32_t i = 0; i < b.transitions._length; ++i) {
      const auto& t = b.transitions._buffer[i];
      builder.add_transition(t.source, t.action, t.target);
    }
    lts = std::move(builder).build();
  }
  std::vector<ActionBinding> bindings;
  for (std::uint32_t i = 0; i < b.bindings._length; ++i)
    bindings.push_back({from_wire_str(b.bindings._buffer[i].action), from_wire_str(b.bindings._buffer[i].module_id)});
  const std::string claimed_hash = from_wire_str(b.hash);
  auto made = Controller::make(from_wire_str(b.name), std::move(alphabet), std::move(controllable), std::move(*lts),
                               std::move(bindings), from_wire_str(b.controller_id));
  if (!made) return Failure{made.reason()};
  if (made.value().id().value.empty()) return Failure{"controller has no id"};
  if (made.value().hash() != claimed_hash)
    return Failure{"hash mismatch: package says '" + claimed_hash + "', content is " + made.value().hash()};
  return made;
}

namespace {
std::vector<std::string> strings_from_wire(const dds_sequence_string& s) {
  std::vector<std::string> out;
  if (s._buffer == nullptr) return out;
  out.reserve(s._length);
  for (std::uint32_t i = 0; i < s._length; ++i) out.push_back(from_wire_str(s._buffer[i]));
  return out;
}
Result<bool> check_version(std::uint32_t v) {
  if (v != kSchemaVersion)
    return Failure{"unknown schema version " + std::to_string(v) + " (this onboard speaks " +
                   std::to_string(kSchemaVersion) + ")"};
  return true;
}
}  // namespace

Result<ReceivedControllerPackage> from_wire(const ama_wire_ControllerPackage& m) {
  if (auto v = check_version(m.schema_version); !v) return Failure{v.reason()};
  auto c = body_from_wire(m.controller);
  if (!c) return Failure{c.reason()};
  ReceivedControllerPackage r;
  r.vehicle_id = from_wire_str(m.vehicle_id);
  r.sequence_number = m.sequence_number;
  r.controller = std::move(c).value();
  r.modules = strings_from_wire(m.modules);
  r.replace = m.replace;
  return r;
}

OutgoingUpdatePackage::OutgoingUpdatePackage(const ControllerUpdate& u, std::string vehicle_id,
                                             std::uint64_t sequence_number)
    : vehicle_id_(std::move(vehicle_id)),
      update_id_(u.update_id),
      old_id_(u.old_controller_id.value),
      old_hash_(u.old_controller_hash),
      body_(u.update_controller),
      state_map_(u.state_map.targets()),
      bind_(u.modules_bind),
      unbind_(u.modules_unbind) {
  msg_.vehicle_id = wire_str(vehicle_id_);
  msg_.schema_version = kSchemaVersion;
  msg_.sequence_number = sequence_number;
  msg_.update_id = wire_str(update_id_);
  msg_.old_controller_id = wire_str(old_id_);
  msg_.old_controller_hash = wire_str(old_hash_);
  msg_.update_controller = body_.body();
  msg_.state_map = {static_cast<std::uint32_t>(state_map_.size()), static_cast<std::uint32_t>(state_map_.size()),
                    state_map_.data(), false};
  msg_.modules_bind = bind_.seq();
  msg_.modules_unbind = unbind_.seq();
}

Result<ReceivedUpdatePackage> from_wire(const ama_wire_UpdatePackage& m) {
  if (auto v = check_version(m.schema_version); !v) return Failure{v.reason()};
  auto c = body_from_wire(m.update_controller);
  if (!c) return Failure{c.reason()};
  if (m.state_map._length > kMaxStates) return Failure{"state map larger than the limit"};
  if (m.state_map._length > 0 && m.state_map._buffer == nullptr) return Failure{"malformed state map"};
  ReceivedUpdatePackage r;
  r.vehicle_id = from_wire_str(m.vehicle_id);
  r.sequence_number = m.sequence_number;
  r.update.update_id = from_wire_str(m.update_id);
  r.update.old_controller_id.value = from_wire_str(m.old_controller_id);
  r.update.old_controller_hash = from_wire_str(m.old_controller_hash);
  const auto n = c.value().lts().num_states();
  std::vector<StateId> targets(m.state_map._buffer, m.state_map._buffer + m.state_map._length);
  for (std::size_t i = 0; i < targets.size(); ++i)
    if (targets[i] >= n)
      return Failure{"state map sends old state " + std::to_string(i) + " to " + std::to_string(targets[i]) +
                     ", not a state of the update controller"};
  r.update.state_map = StateMap(std::move(targets));
  r.update.update_controller = std::move(c).value();
  r.update.modules_bind = strings_from_wire(m.modules_bind);
  r.update.modules_unbind = strings_from_wire(m.modules_unbind);
  return r;
}

OutgoingModulePackage::OutgoingModulePackage(ModuleContent m, std::string vehicle_id, std::uint64_t sequence_number)
    : vehicle_id_(std::move(vehicle_id)), content_(std::move(m)) {
  msg_.vehicle_id = wire_str(vehicle_id_);
  msg_.module_id = wire_str(content_.module_id);
  msg_.schema_version = kSchemaVersion;
  msg_.sequence_number = sequence_number;
  msg_.kind = wire_str(content_.kind);
  msg_.parameters_json = wire_str(content_.parameters_json);
  msg_.payload = {static_cast<std::uint32_t>(content_.payload.size()),
                  static_cast<std::uint32_t>(content_.payload.size()), content_.payload.data(), false};
}

Result<ReceivedModulePackage> from_wire(const ama_wire_ModulePackage& m) {
  if (auto v = check_version(m.schema_version); !v) return Failure{v.reason()};
  if (m.payload._length > 0 && m.payload._buffer == nullptr) return Failure{"malformed payload"};
  if (m.payload._length > kMaxModulePayload) return Failure{"module payload larger than the limit"};
  ReceivedModulePackage r;
  r.vehicle_id = from_wire_str(m.vehicle_id);
  r.sequence_number = m.sequence_number;
  r.module.module_id = from_wire_str(m.module_id);
  r.module.kind = from_wire_str(m.kind);
  r.module.parameters_json = from_wire_str(m.parameters_json);
  if (r.module.module_id.empty()) return Failure{"module package has no module id"};
  if (r.module.kind.empty()) return Failure{"module '" + r.module.module_id + "' has no kind"};
  if (auto e = json_input::depth_error(r.module.parameters_json))
    return Failure{"module '" + r.module.module_id + "': parameters_json: " + *e};
  r.module.payload.assign(m.payload._buffer, m.payload._buffer + m.payload._length);
  return r;
}

// ------------------------------------------------------------------ status, events, telemetry, acks, commands

namespace {

ama_wire_OnboardMode mode_to_wire(VehicleMode m) {
  switch (m) {
    case VehicleMode::idle:
      return ama_wire_MODE_IDLE;
    case VehicleMode::launching:
      return ama_wire_MODE_LAUNCHING;
    case VehicleMode::running:
      return ama_wire_MODE_RUNNING;
    case VehicleMode::updating:
      return ama_wire_MODE_UPDATING;
    case VehicleMode::fallback:
      return ama_wire_MODE_FALLBACK;
    case VehicleMode::done:
      return ama_wire_MODE_DONE;
  }
  return ama_wire_MODE_IDLE;
}

std::optional<VehicleMode> mode_from_wire(long long m) {
  switch (m) {
    case ama_wire_MODE_IDLE:
      return VehicleMode::idle;
    case ama_wire_MODE_LAUNCHING:
      return VehicleMode::launching;
    case ama_wire_MODE_RUNNING:
      return VehicleMode::running;
    case ama_wire_MODE_UPDATING:
      return VehicleMode::updating;
    case ama_wire_MODE_FALLBACK:
      return VehicleMode::fallback;
    case ama_wire_MODE_DONE:
      return VehicleMode::done;
  }
  return std::nullopt;
}

ama_wire_UpdatePhase phase_to_wire(UpdatePhase p) {
  switch (p) {
    case UpdatePhase::none:
      return ama_wire_PHASE_NONE;
    case UpdatePhase::hot_swapped:
      return ama_wire_PHASE_HOT_SWAPPED;
    case UpdatePhase::old_stopped:
      return ama_wire_PHASE_OLD_STOPPED;
    case UpdatePhase::reconfigured:
      return ama_wire_PHASE_RECONFIGURED;
    case UpdatePhase::new_started:
      return ama_wire_PHASE_NEW_STARTED;
  }
  return ama_wire_PHASE_NONE;
}

std::optional<UpdatePhase> phase_from_wire(long long p) {
  switch (p) {
    case ama_wire_PHASE_NONE:
      return UpdatePhase::none;
    case ama_wire_PHASE_HOT_SWAPPED:
      return UpdatePhase::hot_swapped;
    case ama_wire_PHASE_OLD_STOPPED:
      return UpdatePhase::old_stopped;
    case ama_wire_PHASE_RECONFIGURED:
      return UpdatePhase::reconfigured;
    case ama_wire_PHASE_NEW_STARTED:
      return UpdatePhase::new_started;
  }
  return std::nullopt;
}

ama_wire_AckResult ack_to_wire(AckResult r) {
  switch (r) {
    case AckResult::accepted:
      return ama_wire_ACK_ACCEPTED;
    case AckResult::rejected:
      return ama_wire_ACK_REJECTED;
    case AckResult::in_progress:
      return ama_wire_ACK_IN_PROGRESS;
    case AckResult::failed:
      return ama_wire_ACK_FAILED;
  }
  return ama_wire_ACK_REJECTED;
}

std::optional<AckResult> ack_from_wire(long long r) {
  switch (r) {
    case ama_wire_ACK_ACCEPTED:
      return AckResult::accepted;
    case ama_wire_ACK_REJECTED:
      return AckResult::rejected;
    case ama_wire_ACK_IN_PROGRESS:
      return AckResult::in_progress;
    case ama_wire_ACK_FAILED:
      return AckResult::failed;
  }
  return std::nullopt;
}

ama_wire_CommandKind command_to_wire(OperatorCommand c) {
  switch (c) {
    case OperatorCommand::start:
      return ama_wire_CMD_START;
    case OperatorCommand::abort:
      return ama_wire_CMD_ABORT;
    case OperatorCommand::hold:
      return ama_wire_CMD_HOLD;
    case OperatorCommand::land:
      return ama_wire_CMD_LAND;
    case OperatorCommand::rtl:
      return ama_wire_CMD_RTL;
    case OperatorCommand::resume:
      return ama_wire_CMD_RESUME;
  }
  return ama_wire_CMD_HOLD;
}

std::optional<OperatorCommand> command_from_wire(long long k) {
  switch (k) {
    case ama_wire_CMD_START:
      return OperatorCommand::start;
    case ama_wire_CMD_ABORT:
      return OperatorCommand::abort;
    case ama_wire_CMD_HOLD:
      return OperatorCommand::hold;
    case ama_wire_CMD_LAND:
      return OperatorCommand::land;
    case ama_wire_CMD_RTL:
      return OperatorCommand::rtl;
    case ama_wire_CMD_RESUME:
      return OperatorCommand::resume;
  }
  return std::nullopt;
}

}  // namespace

std::string schema_problem(std::uint32_t version) {
  if (version == kSchemaVersion) return {};
  return "schema version " + std::to_string(version) + " (this side speaks " + std::to_string(kSchemaVersion) + ")";
}

OutgoingStatus::OutgoingStatus(VehicleStatus s) : value_(std::move(s)), bound_(value_.bound_modules) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.time = value_.time;
  msg_.mode = mode_to_wire(value_.mode);
  msg_.controller_id = wire_str(value_.controller_id);
  msg_.controller_hash = wire_str(value_.controller_hash);
  msg_.controller_state = value_.controller_state;
  msg_.update_id = wire_str(value_.update_id);
  msg_.update_phase = phase_to_wire(value_.update_phase);
  msg_.bound_modules = bound_.seq();
  msg_.last_error = wire_str(value_.last_error);
  msg_.last_sequence = value_.last_sequence;
}

Result<VehicleStatus> from_wire(const ama_wire_OnboardStatus& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"status in " + p};
  VehicleStatus v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.time = m.time;
  const auto mode = mode_from_wire(enum_field(m.mode));
  if (!mode) return Failure{"status with unknown mode " + std::to_string(enum_field(m.mode))};
  v.mode = *mode;
  v.controller_id = from_wire_str(m.controller_id);
  v.controller_hash = from_wire_str(m.controller_hash);
  v.controller_state = m.controller_state;
  v.update_id = from_wire_str(m.update_id);
  const auto phase = phase_from_wire(enum_field(m.update_phase));
  if (!phase) return Failure{"status with unknown update phase " + std::to_string(enum_field(m.update_phase))};
  v.update_phase = *phase;
  if (m.bound_modules._buffer)
    for (std::uint32_t i = 0; i < m.bound_modules._length; ++i)
      v.bound_modules.push_back(from_wire_str(m.bound_modules._buffer[i]));
  v.last_error = from_wire_str(m.last_error);
  v.last_sequence = m.last_sequence;
  return v;
}

OutgoingEvent::OutgoingEvent(VehicleEvent e) : value_(std::move(e)) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.event_number = value_.number;
  msg_.time = value_.time;
  msg_.controller_id = wire_str(value_.controller_id);
  msg_.state_before = value_.state_before;
  msg_.state_after = value_.state_after;
  msg_.action = wire_str(value_.action);
  msg_.controllable = value_.controllable;
  for (std::size_t i = 0; i < 3; ++i) msg_.position[i] = value_.position[i];
}

Result<VehicleEvent> from_wire(const ama_wire_DiscreteEvent& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"event in " + p};
  VehicleEvent v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.number = m.event_number;
  v.time = m.time;
  v.controller_id = from_wire_str(m.controller_id);
  v.state_before = m.state_before;
  v.state_after = m.state_after;
  v.action = from_wire_str(m.action);
  v.controllable = m.controllable;
  for (std::size_t i = 0; i < 3; ++i) v.position[i] = m.position[i];
  return v;
}

OutgoingTelemetry::OutgoingTelemetry(VehicleTelemetry t) : value_(std::move(t)) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.time = value_.time;
  for (std::size_t i = 0; i < 3; ++i) {
    msg_.position[i] = value_.position[i];
    msg_.velocity[i] = value_.velocity[i];
  }
  for (std::size_t i = 0; i < 4; ++i) msg_.attitude[i] = value_.attitude[i];
  msg_.battery_pct = value_.battery_pct;
  msg_.battery_voltage = value_.battery_voltage;
  msg_.flight_mode = wire_str(value_.flight_mode);
  msg_.armed = value_.armed;
  msg_.landed = value_.landed;
}

Result<VehicleTelemetry> from_wire(const ama_wire_Telemetry& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"telemetry in " + p};
  VehicleTelemetry v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.time = m.time;
  for (std::size_t i = 0; i < 3; ++i) {
    v.position[i] = m.position[i];
    v.velocity[i] = m.velocity[i];
  }
  for (std::size_t i = 0; i < 4; ++i) v.attitude[i] = m.attitude[i];
  v.battery_pct = m.battery_pct;
  v.battery_voltage = m.battery_voltage;
  v.flight_mode = from_wire_str(m.flight_mode);
  v.armed = m.armed;
  v.landed = m.landed;
  return v;
}

OutgoingPackageAck::OutgoingPackageAck(PackageAnswer a) : value_(std::move(a)) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.sequence_number = value_.sequence_number;
  msg_.package_id = wire_str(value_.package_id);
  msg_.package_hash = wire_str(value_.package_hash);
  msg_.result = ack_to_wire(value_.result);
  msg_.reason = wire_str(value_.reason);
  msg_.detail = wire_str(value_.detail);
  msg_.swap_old_state = value_.swap_old_state;
  msg_.swap_new_state = value_.swap_new_state;
}

Result<PackageAnswer> from_wire(const ama_wire_PackageAck& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"package ack in " + p};
  PackageAnswer v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.sequence_number = m.sequence_number;
  v.package_id = from_wire_str(m.package_id);
  v.package_hash = from_wire_str(m.package_hash);
  const auto r = ack_from_wire(enum_field(m.result));
  if (!r) return Failure{"package ack with unknown result " + std::to_string(enum_field(m.result))};
  v.result = *r;
  v.reason = from_wire_str(m.reason);
  v.detail = from_wire_str(m.detail);
  v.swap_old_state = m.swap_old_state;
  v.swap_new_state = m.swap_new_state;
  return v;
}

OutgoingCommandAck::OutgoingCommandAck(CommandAnswer a) : value_(std::move(a)) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.command_id = value_.command_id;
  msg_.result = ack_to_wire(value_.result);
  msg_.reason = wire_str(value_.reason);
}

Result<CommandAnswer> from_wire(const ama_wire_CommandAck& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"command ack in " + p};
  CommandAnswer v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.command_id = m.command_id;
  const auto r = ack_from_wire(enum_field(m.result));
  if (!r) return Failure{"command ack with unknown result " + std::to_string(enum_field(m.result))};
  v.result = *r;
  v.reason = from_wire_str(m.reason);
  return v;
}

OutgoingCommand::OutgoingCommand(CommandMessage c) : value_(std::move(c)) {
  msg_.vehicle_id = wire_str(value_.vehicle_id);
  msg_.schema_version = kSchemaVersion;
  msg_.command_id = value_.command_id;
  msg_.kind = command_to_wire(value_.kind);
  msg_.argument = wire_str(value_.argument);
}

Result<CommandMessage> from_wire(const ama_wire_Command& m) {
  if (auto p = schema_problem(m.schema_version); !p.empty()) return Failure{"command in " + p};
  CommandMessage v;
  v.vehicle_id = from_wire_str(m.vehicle_id);
  v.command_id = m.command_id;
  const auto k = command_from_wire(enum_field(m.kind));
  if (!k) return Failure{"unknown command kind " + std::to_string(enum_field(m.kind))};
  v.kind = *k;
  v.argument = from_wire_str(m.argument);
  return v;
}

}  // namespace ama::wire
