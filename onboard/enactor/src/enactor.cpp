#include "ama/onboard/enactor.hpp"

#include <stdexcept>

namespace ama::onboard {

const char* to_string(StepKind k) {
  switch (k) {
    case StepKind::event_taken:
      return "event_taken";
    case StepKind::action_issued:
      return "action_issued";
    case StepKind::unexpected_event:
      return "unexpected_event";
    case StepKind::waiting:
      return "waiting";
    case StepKind::deadlock:
      return "deadlock";
    case StepKind::error_state:
      return "error_state";
  }
  return "?";
}

Enactor::Enactor(ControllerPtr controller, EnactorOptions options)
    : controller_(std::move(controller)), options_(options) {
  if (!controller_ || controller_->lts().num_states() == 0) throw std::invalid_argument("Enactor: empty controller");
  state_.state = controller_->lts().initial();
}

void Enactor::replace(ControllerPtr controller, StateId state) {
  if (!controller || state >= controller->lts().num_states()) throw std::invalid_argument("Enactor: bad replacement");
  controller_ = std::move(controller);
  state_.state = state;
  state_.rotation.clear();
}

// Index (into out(state)) of the edge the choice rule picks, or nothing when no controllable
// action is enabled. Edges are sorted by (label, target): the first edge of each distinct
// controllable label is a candidate, in label order.
std::optional<std::size_t> Enactor::choose_edge(std::uint32_t& rotation_out) const {
  const auto edges = controller_->lts().out(state_.state);
  std::uint32_t distinct = 0;
  std::optional<std::size_t> first;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (!controller_->controllable(edges[i].label)) continue;
    if (i > 0 && edges[i - 1].label == edges[i].label) continue;
    if (!first) first = i;
    ++distinct;
  }
  rotation_out = 0;
  if (distinct <= 1 || options_.choice == ChoiceRule::first) return first;
  const auto it = state_.rotation.find(state_.state);
  const std::uint32_t taken = it == state_.rotation.end() ? 0 : it->second;
  const std::uint32_t wanted = taken % distinct;
  rotation_out = taken + 1;
  std::uint32_t seen = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (!controller_->controllable(edges[i].label)) continue;
    if (i > 0 && edges[i - 1].label == edges[i].label) continue;
    if (seen++ == wanted) return i;
  }
  return first;
}

std::optional<LabelId> Enactor::chosen_action() const {
  std::uint32_t rotation = 0;
  const auto i = choose_edge(rotation);
  if (!i) return std::nullopt;
  return controller_->lts().out(state_.state)[*i].label;
}

bool Enactor::take(LabelId label) {
  const auto next = controller_->lts().successor(state_.state, label);
  if (!next) return false;
  state_.state = *next;
  ++state_.transitions_taken;
  return true;
}

EnactorStep Enactor::step(bool may_act) {
  EnactorStep r;
  r.from = state_.state;
  r.to = state_.state;
  const Lts& lts = controller_->lts();
  if (lts.is_error(state_.state)) {
    r.kind = StepKind::error_state;
    return r;
  }
  if (!queue_.empty()) {
    std::string name = std::move(queue_.front());
    queue_.pop_front();
    const auto label = controller_->alphabet().find(name);
    if (label) {
      r.label = *label;
      // An event is taken only when uncontrollable: a module cannot perform the controller's actions.
      if (!controller_->controllable(*label)) {
        if (const auto next = lts.successor(state_.state, *label)) {
          state_.state = *next;
          ++state_.transitions_taken;
          r.kind = StepKind::event_taken;
          r.to = *next;
          return r;
        }
      }
    }
    r.kind = StepKind::unexpected_event;
    r.unexpected_name = std::move(name);
    return r;
  }
  if (!may_act) {
    r.kind = StepKind::waiting;
    return r;
  }
  const auto edges = lts.out(state_.state);
  if (edges.empty()) {
    r.kind = StepKind::deadlock;
    return r;
  }
  std::uint32_t rotation = 0;
  const auto i = choose_edge(rotation);
  if (!i) {
    r.kind = StepKind::waiting;
    return r;
  }
  if (rotation != 0) state_.rotation[state_.state] = rotation;
  const Edge e = edges[*i];
  state_.state = e.target;
  ++state_.transitions_taken;
  r.kind = StepKind::action_issued;
  r.label = e.label;
  r.to = e.target;
  return r;
}

}  // namespace ama::onboard
