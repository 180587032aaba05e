#include "ama/common/controller.hpp"

#include <bit>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <unordered_map>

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
  // Offsets then edges (label, target), little-endian uint32 each: on a little-endian machine the
  // arrays themselves.
  if constexpr (std::endian::native == std::endian::little) {
    static_assert(sizeof(Edge) == 8 && offsetof(Edge, label) == 0 && offsetof(Edge, target) == 4);
    h.update(lts.offsets().data(), lts.offsets().size() * sizeof(std::uint32_t));
    h.update(lts.edges().data(), lts.edges().size() * sizeof(Edge));
  } else {
    for (auto o : lts.offsets()) put_u32(h, o);
    for (const auto& e : lts.edges()) {
      put_u32(h, e.label);
      put_u32(h, e.target);
    }
  }
  return "sha256:" + h.hex_digest();
}

std::vector<ActionBinding> BindingList::to_vector() const {
  std::vector<ActionBinding> out;
  out.reserve(size());
  for (std::size_t i = 0; i < size(); ++i) out.push_back((*this)[i]);
  return out;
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
  std::vector<BindingIndex> index;
  index.reserve(bindings.size());
  std::vector<std::string> modules;
  std::unordered_map<std::string_view, std::uint32_t> module_index;
  std::uint32_t last = 0;  // consecutive bindings mostly name the same module
  for (const auto& b : bindings) {
    const auto l = actions.find(b.action);
    if (!l) return Failure{"binding names unknown action '" + b.action + "'"};
    if (modules.empty() || modules[last] != b.module) {
      const auto [it, added] = module_index.try_emplace(b.module, static_cast<std::uint32_t>(modules.size()));
      if (added) modules.push_back(b.module);
      last = it->second;
    }
    index.push_back({*l, last});
  }
  return make_indexed(std::move(name), std::move(actions), std::move(controllable), std::move(lts), std::move(index),
                      std::move(modules), std::move(id));
}

Result<Controller> Controller::make_indexed(std::string name, Alphabet actions, std::vector<bool> controllable, Lts lts,
                                            std::vector<BindingIndex> bindings,
                                            std::vector<std::string> binding_modules, std::string id) {
  if (controllable.size() != actions.size())
    return Failure{"controllable flags (" + std::to_string(controllable.size()) + ") do not match the " +
                   std::to_string(actions.size()) + " actions"};
  if (lts.num_states() == 0) return Failure{"controller has no states"};
  for (const auto& e : lts.edges())
    if (e.label >= actions.size()) return Failure{"transition label " + std::to_string(e.label) + " is not an action"};
  for (const auto& b : bindings) {
    if (b.action >= actions.size())
      return Failure{"binding names action " + std::to_string(b.action) + ", not an action"};
    if (b.module >= binding_modules.size())
      return Failure{"binding names module " + std::to_string(b.module) + " of " +
                     std::to_string(binding_modules.size())};
  }
  Controller c;
  c.hash_ = controller_content_hash(name, actions, controllable, lts);
  c.id_.value = id.empty() ? name + "@" + c.hash_.substr(7, 12) : std::move(id);
  c.name_ = std::move(name);
  c.alphabet_ = std::move(actions);
  c.controllable_ = std::move(controllable);
  c.lts_ = std::move(lts);
  c.binding_index_ = std::move(bindings);
  c.binding_modules_ = std::move(binding_modules);
  return c;
}

}  // namespace ama
