#include "ama/onboard/update_manager.hpp"

namespace ama::onboard {

const char* to_string(UpdateStatus s) {
  switch (s) {
    case UpdateStatus::accepted:
      return "accepted";
    case UpdateStatus::wrong_controller_id:
      return "wrong_controller_id";
    case UpdateStatus::wrong_controller_hash:
      return "wrong_controller_hash";
    case UpdateStatus::empty_update_controller:
      return "empty_update_controller";
    case UpdateStatus::state_map_size:
      return "state_map_size";
    case UpdateStatus::state_map_out_of_range:
      return "state_map_out_of_range";
    case UpdateStatus::state_map_into_error:
      return "state_map_into_error";
    case UpdateStatus::begin_update_not_enabled:
      return "begin_update_not_enabled";
    case UpdateStatus::no_running_controller:
      return "no_running_controller";
    case UpdateStatus::fallback_active:
      return "fallback_active";
    case UpdateStatus::update_in_transition:
      return "update_in_transition";
  }
  return "?";
}

namespace {

UpdateDecision reject(UpdateStatus s, std::string reason, std::optional<StateId> state = std::nullopt) {
  UpdateDecision d;
  d.status = s;
  d.reason = std::move(reason);
  d.offending_state = state;
  return d;
}

}  // namespace

UpdateDecision validate_update(const Controller& running, const ControllerUpdate& update,
                               const UpdateVocabulary& vocabulary) {
  if (!(update.old_controller_id == running.id()))
    return reject(UpdateStatus::wrong_controller_id, "update is for controller '" + update.old_controller_id.value +
                                                         "', running '" + running.id().value + "'");
  if (update.old_controller_hash != running.hash())
    return reject(UpdateStatus::wrong_controller_hash,
                  "update is for hash " + update.old_controller_hash + ", running " + running.hash());
  const Lts& old_lts = running.lts();
  const Lts& new_lts = update.update_controller.lts();
  if (new_lts.num_states() == 0)
    return reject(UpdateStatus::empty_update_controller, "update controller has no states");
  const auto& targets = update.state_map.targets();
  if (targets.size() != old_lts.num_states())
    return reject(UpdateStatus::state_map_size, "state map has " + std::to_string(targets.size()) +
                                                    " entries, running controller has " +
                                                    std::to_string(old_lts.num_states()) + " states");
  // beginUpdate counts only when some transition of C_u carries it.
  std::optional<LabelId> begin = update.update_controller.alphabet().find(vocabulary.begin_update);
  if (begin && !new_lts.has_label(*begin)) begin.reset();
  UpdateDecision d;
  d.mode = begin ? StateMapMode::fire_begin_update : StateMapMode::direct;
  const std::size_t n_new = new_lts.num_states();
  for (std::size_t s = 0; s < targets.size(); ++s) {
    const auto old_state = static_cast<StateId>(s);
    if (old_lts.is_error(old_state)) continue;
    const StateId t = targets[s];
    if (t >= n_new)
      return reject(UpdateStatus::state_map_out_of_range,
                    "f(" + std::to_string(s) + ") = " + std::to_string(t) +
                        " is not a state of the update controller (" + std::to_string(n_new) + " states)",
                    old_state);
    if (new_lts.is_error(t))
      return reject(UpdateStatus::state_map_into_error,
                    "f(" + std::to_string(s) + ") = " + std::to_string(t) + " is the update controller's error state",
                    old_state);
    if (begin && !new_lts.successor(t, *begin))
      return reject(UpdateStatus::begin_update_not_enabled,
                    vocabulary.begin_update + " is not enabled at f(" + std::to_string(s) + ") = " + std::to_string(t),
                    old_state);
  }
  return d;
}

std::optional<UpdateDecision> UpdateManager::in_transition(const Enactor& enactor) const {
  if (!progress_ || progress_->complete() || !(progress_->update_controller_id == enactor.controller().id()))
    return std::nullopt;
  std::string missing;
  const auto& q = *progress_;
  for (const auto& [done, name] : {std::pair{q.old_stopped || !q.has_stop_old, &vocabulary_.stop_old},
                                   std::pair{q.reconfigured || !q.has_reconfigure, &vocabulary_.reconfigure},
                                   std::pair{q.new_started || !q.has_start_new, &vocabulary_.start_new}})
    if (!done) missing += (missing.empty() ? "" : ", ") + *name;
  return reject(UpdateStatus::update_in_transition, "the running update " + progress_->update_id +
                                                        " has not completed (" + missing +
                                                        " not yet issued); an update of it is accepted once it has");
}

Acceptance UpdateManager::accept(const Enactor& enactor, ControllerUpdate update) const {
  Acceptance a;
  a.decision = validate_update(enactor.controller(), update, vocabulary_);
  if (!a.decision.accepted()) return a;
  if (auto busy = in_transition(enactor)) {
    a.decision = std::move(*busy);
    return a;
  }
  AcceptedUpdate u;
  u.running_ = enactor.controller_ptr();
  UpdateProgress& p = u.progress_;
  p.update_id = std::move(update.update_id);
  p.old_controller_id = enactor.controller().id();
  p.update_controller_id = update.update_controller.id();
  p.modules_bind = std::move(update.modules_bind);
  p.modules_unbind = std::move(update.modules_unbind);
  const auto& names = update.update_controller.alphabet();
  p.has_stop_old = names.find(vocabulary_.stop_old).has_value();
  p.has_reconfigure = names.find(vocabulary_.reconfigure).has_value();
  p.has_start_new = names.find(vocabulary_.start_new).has_value();
  u.mode_ = a.decision.mode;
  if (u.mode_ == StateMapMode::fire_begin_update) u.begin_ = names.find(vocabulary_.begin_update);
  u.state_map_ = std::move(update.state_map);
  u.update_controller_ = std::make_shared<const Controller>(std::move(update.update_controller));
  a.update = std::move(u);
  return a;
}

UpdateDecision UpdateManager::hot_swap(Enactor& enactor, AcceptedUpdate update) {
  if (enactor.controller_ptr() != update.running_)
    return reject(UpdateStatus::wrong_controller_id, "update " + update.progress_.update_id +
                                                         " was accepted for controller '" +
                                                         update.progress_.old_controller_id.value + "', running '" +
                                                         enactor.controller().id().value + "'");
  if (auto busy = in_transition(enactor)) return std::move(*busy);
  UpdateDecision d;
  d.mode = update.mode_;
  d.old_state = enactor.state();
  // accept() established f total over the running controller's states, into C_u's non-error
  // states, and beginUpdate enabled at every f-image.
  d.mapped_state = update.state_map_.targets()[d.old_state];
  ControllerPtr previous = enactor.controller_ptr();
  enactor.replace(std::move(update.update_controller_), d.mapped_state);
  if (d.mode == StateMapMode::fire_begin_update && update.begin_) (void)enactor.take(*update.begin_);
  d.new_state = enactor.state();
  progress_ = std::move(update.progress_);
  retired_ = std::move(previous);
  return d;
}

UpdateDecision UpdateManager::try_hot_swap(Enactor& enactor, ControllerUpdate update) {
  Acceptance a = accept(enactor, std::move(update));
  if (!a.update) return a.decision;
  return hot_swap(enactor, std::move(*a.update));
}

std::optional<UpdatePhase> UpdateManager::observe(const Enactor& enactor, const EnactorStep& step) {
  if (!progress_ || step.kind != StepKind::action_issued || !step.label) return std::nullopt;
  const std::string& name = enactor.controller().alphabet().name(*step.label);
  if (name == vocabulary_.stop_old) {
    progress_->old_stopped = true;
    return UpdatePhase::old_stopped;
  }
  if (name == vocabulary_.reconfigure) {
    progress_->reconfigured = true;
    return UpdatePhase::reconfigured;
  }
  if (name == vocabulary_.start_new) {
    progress_->new_started = true;
    return UpdatePhase::new_started;
  }
  return std::nullopt;
}

}  // namespace ama::onboard
