#include "ama/wire/adapter.hpp"

#include <nlohmann/json.hpp>

#include "ama/common/json_input.hpp"
#include "ama/common/sha256.hpp"

namespace ama::wire {

BodyStorage::BodyStorage(const Controller& c)
    : id_(c.id().value), name_(c.name()), hash_(c.hash()) {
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
  body_.transitions = {static_cast<std::uint32_t>(transitions_.size()),
                       static_cast<std::uint32_t>(transitions_.size()), transitions_.data(), false};
  body_.bindings = {static_cast<std::uint32_t>(bindings_.size()), static_cast<std::uint32_t>(bindings_.size()),
                    bindings_.data(), false};
}

BodyStorage::BodyStorage(RawBody raw) : id_(std::move(raw.id)), name_(std::move(raw.name)), hash_(std::move(raw.hash)) {
  for (auto& [n, c] : raw.actions) action_names_.push_back(n);
  for (std::size_t i = 0; i < raw.actions.size(); ++i) actions_.push_back({wire_str(action_names_[i]), raw.actions[i].second});
  transitions_ = std::move(raw.transitions);
  body_.controller_id = wire_str(id_);
  body_.name = wire_str(name_);
  body_.hash = wire_str(hash_);
  body_.actions = {static_cast<std::uint32_t>(actions_.size()), static_cast<std::uint32_t>(actions_.size()),
                   actions_.data(), false};
  body_.num_states = raw.num_states;
  body_.initial_state = raw.initial_state;
  body_.transitions = {static_cast<std::uint32_t>(transitions_.size()),
                       static_cast<std::uint32_t>(transitions_.size()), transitions_.data(), false};
  body_.bindings = {0, 0, nullptr, false};
}

Result<RawBody> raw_body_from_json(std::string_view text) {
  try {
    const auto j = json_input::parse(text);
    RawBody r;
    r.id = j.at("id").get<std::string>();
    r.name = j.at("name").get<std::string>();
    r.hash = j.at("hash").get<std::string>();
    for (const auto& a : j.at("actions")) r.actions.emplace_back(a.at("name").get<std::string>(), a.at("controllable").get<bool>());
    r.num_states = j.at("states").get<std::uint32_t>();
    r.initial_state = j.at("initial").get<std::uint32_t>();
    for (const auto& t : j.at("transitions"))
      r.transitions.push_back({t.at(0).get<std::uint32_t>(), t.at(1).get<std::uint32_t>(), t.at(2).get<std::uint32_t>()});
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
  Alphabet alphabet;
  std::vector<bool> controllable;
  controllable.reserve(b.actions._length);
  for (std::uint32_t i = 0; i < b.actions._length; ++i) {
    const std::string name = from_wire_str(b.actions._buffer[i].name);
    if (name.empty()) return Failure{"action " + std::to_string(i) + " has an empty name"};
    if (alphabet.find(name)) return Failure{"action '" + name + "' listed twice"};
    alphabet.intern(name);
    controllable.push_back(b.actions._buffer[i].controllable);
  }
  LtsBuilder builder(b.num_states);
  builder.set_initial(b.initial_state);
  for (LabelId l = 0; l < alphabet.size(); ++l) builder.add_label(l);
  for (std::uint32_t i = 0; i < b.transitions._length; ++i) {
    const auto& t = b.transitions._buffer[i];
    if (t.source >= b.num_states || t.target >= b.num_states)
      return Failure{"dangling transition " + std::to_string(i) + " (" + std::to_string(t.source) + " -> " +
                     std::to_string(t.target) + ", " + std::to_string(b.num_states) + " states)"};
    if (t.action >= alphabet.size())
      return Failure{"transition " + std::to_string(i) + " has unknown action " + std::to_string(t.action)};
    builder.add_transition(t.source, t.action, t.target);
  }
  std::vector<ActionBinding> bindings;
  for (std::uint32_t i = 0; i < b.bindings._length; ++i)
    bindings.push_back({from_wire_str(b.bindings._buffer[i].action), from_wire_str(b.bindings._buffer[i].module_id)});
  const std::string claimed_hash = from_wire_str(b.hash);
  auto made = Controller::make(from_wire_str(b.name), std::move(alphabet), std::move(controllable),
                               std::move(builder).build(), std::move(bindings), from_wire_str(b.controller_id));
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

OutgoingModulePackage::OutgoingModulePackage(ModuleContent m, std::string vehicle_id, std::uint64_t sequence_number)
    : vehicle_id_(std::move(vehicle_id)), content_(std::move(m)) {
  msg_.vehicle_id = wire_str(vehicle_id_);
  msg_.module_id = wire_str(content_.module_id);
  msg_.schema_version = kSchemaVersion;
  msg_.sequence_number = sequence_number;
  msg_.kind = wire_str(content_.kind);
  msg_.parameters_json = wire_str(content_.parameters_json);
  msg_.payload = {static_cast<std::uint32_t>(content_.payload.size()), static_cast<std::uint32_t>(content_.payload.size()),
                  content_.payload.data(), false};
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

}  // namespace ama::wire
