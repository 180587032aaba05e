#pragma once
/// The Controller Enactor: runs one immutable Controller, holding its current state apart
/// (EnactorState), issuing controllable actions and advancing on uncontrollable events taken one
/// at a time from a FIFO queue. Pure: no DDS, no threads, no vehicle.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "ama/common/controller.hpp"

namespace ama::onboard {

/// A running controller is shared, never changed.
using ControllerPtr = std::shared_ptr<const Controller>;

/// How the enactor picks among several controllable actions enabled in one state.
enum class ChoiceRule : std::uint8_t {
  first,        ///< always the lowest action id (then lowest target)
  round_robin,  ///< per state, the next action after the one taken there last time (fair)
};

struct EnactorOptions {
  ChoiceRule choice = ChoiceRule::round_robin;
};

/// The running part of enactment: the current state and the choice memory.
struct EnactorState {
  StateId state = 0;
  std::uint64_t transitions_taken = 0;
  /// round_robin: state -> how many times an action was chosen there (only states with > 1 choice).
  std::unordered_map<StateId, std::uint32_t> rotation;
};

enum class StepKind : std::uint8_t {
  event_taken,       ///< the oldest queued event was enabled and taken
  action_issued,     ///< no event was queued; the chosen controllable action was taken
  unexpected_event,  ///< the oldest queued event is not enabled here (dequeued, state unchanged)
  waiting,           ///< nothing queued, no controllable action enabled; events are expected
  deadlock,          ///< no transition leaves the current state
  error_state,       ///< the current state is the controller's error state
};

/// The outcome of one Enactor::step().
struct EnactorStep {
  StepKind kind = StepKind::waiting;
  StateId from = 0;
  StateId to = 0;
  std::optional<LabelId> label;  ///< the action or event taken; for unexpected events when the name is known
  std::string unexpected_name;   ///< unexpected_event: the name as reported
};

[[nodiscard]] const char* to_string(StepKind k);

class Enactor {
 public:
  explicit Enactor(ControllerPtr controller, EnactorOptions options = {});

  [[nodiscard]] const Controller& controller() const { return *controller_; }
  [[nodiscard]] const ControllerPtr& controller_ptr() const { return controller_; }
  [[nodiscard]] StateId state() const { return state_.state; }
  [[nodiscard]] const EnactorState& enactor_state() const { return state_; }
  [[nodiscard]] const EnactorOptions& options() const { return options_; }

  /// Appends an uncontrollable event (by action name) to the FIFO queue.
  void post_event(std::string name) { queue_.push_back(std::move(name)); }
  [[nodiscard]] std::size_t queued_events() const { return queue_.size(); }
  void clear_events() { queue_.clear(); }

  /// One unit of enactment: the oldest queued event if there is one, otherwise the chosen
  /// controllable action of the current state (see docs/onboard.md, "choice rule"). With
  /// `may_act` false only a queued event is taken; with none queued the step is `waiting`.
  EnactorStep step(bool may_act = true);

  /// The controllable action step() would issue now with an empty queue (no state change).
  [[nodiscard]] std::optional<LabelId> chosen_action() const;
  /// Takes the transition labelled `label` from the current state now (bypassing the queue);
  /// fails, leaving the state unchanged, when it is not enabled.
  bool take(LabelId label);

  /// Replaces the controller and places it in `state` (must be in range); the choice memory is
  /// reset, queued events are kept (they are names and are read against the new alphabet).
  void replace(ControllerPtr controller, StateId state);

 private:
  [[nodiscard]] std::optional<std::size_t> choose_edge(std::uint32_t& rotation_out) const;

  ControllerPtr controller_;
  EnactorOptions options_;
  EnactorState state_;
  std::deque<std::string> queue_;
};

}  // namespace ama::onboard
