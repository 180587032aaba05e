#pragma once
/// The Fallback Manager: a preset safe controller that replaces the running one when an event
/// arrives that the running controller does not enable, a module faults, or the controller reaches
/// a state it cannot go on from.

#include <cstdint>
#include <optional>
#include <string>

#include "ama/common/controller.hpp"
#include "ama/onboard/enactor.hpp"

namespace ama::onboard {

enum class FallbackReason : std::uint8_t {
  unexpected_event,  ///< an event not enabled in the current state
  module_fault,      ///< a module could not perform an action or lost its command
  error_state,       ///< the controller reached its error state
  deadlock,          ///< no transition leaves the current state while airborne
  operator_request,  ///< commanded (abort)
  zero_time_loop,    ///< too many discrete steps in one simulated second with no physical completion
};

[[nodiscard]] const char* to_string(FallbackReason r);

/// Module id of the default fallback controller's actions.
inline constexpr const char* kSafetyModuleId = "safety";

/// The default fallback: `hold` -> `held` -> `return_to_launch` -> `landed` -> done, all bound to
/// the safety module (which holds for its configured time, then flies home and lands).
[[nodiscard]] Controller default_fallback_controller();

/// Why and when the fallback took over.
struct FallbackActivation {
  FallbackReason reason = FallbackReason::unexpected_event;
  std::string detail;
  double time = 0.0;      ///< [s]
  ControllerId replaced;  ///< the controller that was running
  StateId replaced_state = 0;
};

class FallbackManager {
 public:
  /// Uses default_fallback_controller().
  FallbackManager();
  explicit FallbackManager(Controller fallback);

  [[nodiscard]] const ControllerPtr& controller() const { return controller_; }
  /// Switches `enactor` to the fallback controller's initial state (queued events dropped) and
  /// records why. Does nothing but record when already active.
  void engage(Enactor& enactor, FallbackReason reason, std::string detail, double time);
  [[nodiscard]] bool active() const { return activation_.has_value(); }
  [[nodiscard]] const std::optional<FallbackActivation>& activation() const { return activation_; }
  /// Back to normal (a new controller was deployed).
  void reset() { activation_.reset(); }

 private:
  ControllerPtr controller_;
  std::optional<FallbackActivation> activation_;
};

}  // namespace ama::onboard
