#include "ama/onboard/fallback_manager.hpp"

namespace ama::onboard {

const char* to_string(FallbackReason r) {
  switch (r) {
    case FallbackReason::unexpected_event:
      return "unexpected_event";
    case FallbackReason::module_fault:
      return "module_fault";
    case FallbackReason::error_state:
      return "error_state";
    case FallbackReason::deadlock:
      return "deadlock";
    case FallbackReason::operator_request:
      return "operator_request";
    case FallbackReason::zero_time_loop:
      return "zero_time_loop";
  }
  return "?";
}

Controller default_fallback_controller() {
  Alphabet a;
  const LabelId hold = a.intern("hold");
  const LabelId held = a.intern("held");
  const LabelId rtl = a.intern("return_to_launch");
  const LabelId landed = a.intern("landed");
  LtsBuilder b(5);
  b.add_transition(0, hold, 1);
  b.add_transition(1, held, 2);
  b.add_transition(2, rtl, 3);
  b.add_transition(3, landed, 4);
  std::vector<ActionBinding> bindings;
  for (const char* name : {"hold", "held", "return_to_launch", "landed"}) bindings.push_back({name, kSafetyModuleId});
  return Controller::make("Fallback", std::move(a), {true, false, true, false}, std::move(b).build(),
                          std::move(bindings))
      .value();
}

FallbackManager::FallbackManager() : FallbackManager(default_fallback_controller()) {}

FallbackManager::FallbackManager(Controller fallback)
    : controller_(std::make_shared<const Controller>(std::move(fallback))) {}

void FallbackManager::engage(Enactor& enactor, FallbackReason reason, std::string detail, double time) {
  if (activation_) return;
  FallbackActivation a;
  a.reason = reason;
  a.detail = std::move(detail);
  a.time = time;
  a.replaced = enactor.controller().id();
  a.replaced_state = enactor.state();
  enactor.clear_events();
  enactor.replace(controller_, controller_->lts().initial());
  activation_ = std::move(a);
}

}  // namespace ama::onboard
