#pragma once
/// The Update Manager: checks that a ControllerUpdate is an update of the running controller and
/// hot-swaps it into the Enactor atomically (between two events): map the current state through
/// f, fire beginUpdate, continue with C_u. It then reports the transition phases (stopOldSpec,
/// reconfigure, startNewSpec) as the enactor issues them. Rejections never touch the enactor.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/vehicle_messages.hpp"
#include "ama/onboard/enactor.hpp"

namespace ama::onboard {

/// The action names of the update protocol (MTSA's names by default).
struct UpdateVocabulary {
  std::string begin_update = "beginUpdate";
  std::string stop_old = "stopOldSpec";
  std::string reconfigure = "reconfigure";
  std::string start_new = "startNewSpec";
};

enum class UpdateStatus : std::uint8_t {
  accepted,
  wrong_controller_id,       ///< old_controller_id is not the running controller's id
  wrong_controller_hash,     ///< old_controller_hash is not the running controller's hash
  empty_update_controller,   ///< C_u has no states
  state_map_size,            ///< f does not have one entry per state of the running controller
  state_map_out_of_range,    ///< some f(s) is not a state of C_u
  state_map_into_error,      ///< some f(s) is C_u's error state
  begin_update_not_enabled,  ///< C_u has beginUpdate, but not at some f(s)
  no_running_controller,     ///< nothing deployed yet (reported by the runtime)
  fallback_active,           ///< the fallback controller flies; updates need a new deployment
  update_in_transition,      ///< the running controller is an update that has not completed yet
};

[[nodiscard]] const char* to_string(UpdateStatus s);

/// How f is read: C_u contains beginUpdate (fire it from f(s)), or it does not (f(s) is the state
/// to continue from).
enum class StateMapMode : std::uint8_t { fire_begin_update, direct };

/// Outcome of validation (and, when accepted by try_hot_swap, of the swap itself).
struct UpdateDecision {
  UpdateStatus status = UpdateStatus::accepted;
  std::string reason;  ///< human readable, empty when accepted
  StateMapMode mode = StateMapMode::fire_begin_update;
  std::optional<StateId> offending_state;  ///< the old state that fails the check
  // Filled by try_hot_swap when accepted:
  StateId old_state = 0;     ///< state of the running controller at the swap
  StateId mapped_state = 0;  ///< f(old_state), in C_u
  StateId new_state = 0;     ///< state of C_u after beginUpdate (= mapped_state in direct mode)
  [[nodiscard]] bool accepted() const { return status == UpdateStatus::accepted; }
};

/// Checks `update` against `running` without changing anything: ids, hash, f total over the
/// running controller's states (the error state excepted), f into C_u's non-error states, and
/// beginUpdate enabled at every f-image when C_u has beginUpdate.
[[nodiscard]] UpdateDecision validate_update(const Controller& running, const ControllerUpdate& update,
                                             const UpdateVocabulary& vocabulary = {});

/// An update being carried out: which phases happened, and what to bind at reconfigure.
struct UpdateProgress {
  std::string update_id;
  ControllerId old_controller_id;
  ControllerId update_controller_id;
  std::vector<std::string> modules_bind;
  std::vector<std::string> modules_unbind;
  bool old_stopped = false;
  bool reconfigured = false;
  bool new_started = false;
  /// Which of the phases the update controller can perform (an action it does not have is no phase of it).
  bool has_stop_old = true, has_reconfigure = true, has_start_new = true;
  [[nodiscard]] bool complete() const {
    return (old_stopped || !has_stop_old) && (reconfigured || !has_reconfigure) && (new_started || !has_start_new);
  }
};

/// An update validated against one running controller and ready to be swapped in: C_u shared,
/// f, the mode and beginUpdate's label resolved, the phases C_u has. Made by
/// UpdateManager::accept(); swapping it in costs O(1) whatever the sizes (a pointer exchange, one
/// lookup in f, one transition).
class AcceptedUpdate {
 public:
  [[nodiscard]] const ControllerPtr& running() const { return running_; }  ///< validated against this
  [[nodiscard]] const ControllerPtr& update_controller() const { return update_controller_; }
  [[nodiscard]] const StateMap& state_map() const { return state_map_; }
  [[nodiscard]] StateMapMode mode() const { return mode_; }
  [[nodiscard]] const UpdateProgress& progress() const { return progress_; }

 private:
  friend class UpdateManager;
  ControllerPtr running_;
  ControllerPtr update_controller_;
  StateMap state_map_;
  StateMapMode mode_ = StateMapMode::fire_begin_update;
  std::optional<LabelId> begin_;
  UpdateProgress progress_;  ///< update id, modules, phases present; nothing done yet
};

/// The outcome of UpdateManager::accept(): the decision, and the update when accepted.
struct Acceptance {
  UpdateDecision decision;
  std::optional<AcceptedUpdate> update;
};

class UpdateManager {
 public:
  explicit UpdateManager(UpdateVocabulary vocabulary = {}) : vocabulary_(std::move(vocabulary)) {}

  /// Checks `update` against the enactor's running controller, once and completely (validate_update,
  /// and no update of it in transition); changes nothing. The work is proportional to the sizes.
  [[nodiscard]] Acceptance accept(const Enactor& enactor, ControllerUpdate update) const;
  /// Swaps an accepted update in between two events: maps the current state through f, fires
  /// beginUpdate and continues with C_u. Nothing is validated again but what may have changed
  /// since accept() (the enactor still runs the controller it was accepted against, no update in
  /// transition): O(1). Refused, nothing changed, otherwise. The replaced controller is kept
  /// (take_retired()) so that freeing it is no part of the swap.
  UpdateDecision hot_swap(Enactor& enactor, AcceptedUpdate update);
  /// The controller the last swap replaced (if nothing else holds it, the caller frees it when it
  /// drops the pointer, outside the swap).
  [[nodiscard]] ControllerPtr take_retired() { return std::move(retired_); }
  /// accept() then hot_swap(). An update of a running update is accepted only once that update
  /// completed (stopOldSpec, reconfigure and startNewSpec issued): its state map is defined for
  /// those states only.
  UpdateDecision try_hot_swap(Enactor& enactor, ControllerUpdate update);

  /// Reports the phase an enactor step completes (call it for every step after a hot-swap).
  std::optional<UpdatePhase> observe(const Enactor& enactor, const EnactorStep& step);

  /// The update in progress or last carried out, if any.
  [[nodiscard]] const std::optional<UpdateProgress>& progress() const { return progress_; }
  [[nodiscard]] const UpdateVocabulary& vocabulary() const { return vocabulary_; }
  /// Forgets the update (e.g. when the fallback controller takes over) and the replaced controller.
  void clear() {
    progress_.reset();
    retired_.reset();
  }

 private:
  /// Refused when the running update has not completed; nothing when `enactor` may take an update.
  [[nodiscard]] std::optional<UpdateDecision> in_transition(const Enactor& enactor) const;

  UpdateVocabulary vocabulary_;
  std::optional<UpdateProgress> progress_;
  ControllerPtr retired_;  ///< the controller the last swap replaced
};

}  // namespace ama::onboard
