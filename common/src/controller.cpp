#include "ama/common/controller.hpp"

#include <cstring>

#include "ama/common/sha256.hpp"

namespace ama {
namespace {

void put_u32(Sha256& h, std::uint32_t v) {
  const std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                             static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
  h.update(b, 4);
}
void put_str(Sha256& h, const std::string& s) {
  put_u32(h, static_cast<std::uint32_t>(s.size()));
  h.update(s);
}

}  // namespace

std::string controller_content_hash(const std::string& name, const Alphabet& actions,
                                    const std::vector<bool>& controllable, const Lts& lts) {
  Sha256 h;
  h.update("ama-controller-v1", 17);
  put_str(h, name);
  put_u32(h, static_cast<std::uint32_t>(actions.size()));
  for (LabelId l = 0; l < actions.size(); ++l) {
    const std::uint8_t flag = controllable[l] ? 1 : 0;
    h.update(&flag, 1);
    put_str(h, actions.name(l));
  }
  put_u32(h, static_cast<std::uint32_t>(lts.num_states()));
  put_u32(h, lts.initial());
  put_u32(h, static_cast<std::uint32_t>(lts.num_transitions()));
  // Offsets then edges, little-endian uint32 each.
  std::vector<std::uint32_t> buf;
  buf.reserve(1 << 14);
  auto flush = [&] {
    for (auto& v : buf) put_u32(h, v);
    buf.clear();
  };
  for (auto o : lts.offsets()) {
    buf.push_back(o);
    if (buf.size() == buf.capacity()) flush();
  }
  for (const auto& e : lts.edges()) {
    buf.push_back(e.label);
    buf.push_back(e.target);
    if (buf.size() + 2 > buf.capacity()) flush();
  }
  flush();
  return "sha256:" + h.hex_digest();
}

Result<bool> check_controller_size(std::uint64_t states, std::uint64_t actions, std::uint64_t transitions) {
  if (states == 0) return Failure{"controller has no states"};
  if (states > kMaxControllerStates)
    return Failure{"controller has " + std::to_string(states) + " states, more than the limit " +
                   std::to_string(kMaxControllerStates)};
  if (actions > kMaxControllerActions)
    return Failure{"controller has " + std::to_string(actions) + " actions, more than the limit " +
                   std::to_string(kMaxControllerActions)};
  if (transitions > kMaxControllerTransitions)
    return Failure{"controller has " + std::to_string(transitions) + " transitions, more than the limit " +
                   std::to_string(kMaxControllerTransitions)};
  if (states > 2 * transitions + 1)
    return Failure{"controller claims " + std::to_string(states) + " states but its " + std::to_string(transitions) +
                   " transitions touch at most " + std::to_string(2 * transitions + 1)};
  return true;
}

Result<Controller> Controller::make(std::string name, Alphabet actions, std::vector<bool> controllable, Lts lts,
                                    std::vector<ActionBinding> bindings, std::string id) {
  if (controllable.size() != actions.size())
    return Failure{"controllable flags (" + std::to_string(controllable.size()) + ") do not match the " +
                   std::to_string(actions.size()) + " actions"};
  if (lts.num_states() == 0) return Failure{"controller has no states"};
  for (const auto& e : lts.edges())
    if (e.label >= actions.size()) return Failure{"transition label " + std::to_string(e.label) + " is not an action"};
  for (const auto& b : bindings)
    if (!actions.find(b.action)) return Failure{"binding names unknown action '" + b.action + "'"};
  Controller c;
  c.hash_ = controller_content_hash(name, actions, controllable, lts);
  c.id_.value = id.empty() ? name + "@" + c.hash_.substr(7, 12) : std::move(id);
  c.name_ = std::move(name);
  c.alphabet_ = std::move(actions);
  c.controllable_ = std::move(controllable);
  c.lts_ = std::move(lts);
  c.bindings_ = std::move(bindings);
  return c;
}

}  // namespace ama
