#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

bool SafetyModule::performs(std::string_view action) const {
  return action == "hold" || action == "return_to_launch" || action == "land";
}

StartResult SafetyModule::start(std::string_view action, ModuleContext& context) {
  const bool on_ground = context.state().landed;
  if (action == "hold") {
    if (on_ground) return StartResult::answered("held");
    command_ = context.send(vehicle::VehicleCommand::hold(0));
    hold_until_ = context.time() + hold_time_s_;
    return StartResult::until({"held"});
  }
  if (on_ground) return StartResult::answered("landed");
  awaiting_landing_ = true;
  command_ =
      context.send(action == "land" ? vehicle::VehicleCommand::land(0) : vehicle::VehicleCommand::return_to_launch(0));
  return StartResult::until({"landed"});
}

void SafetyModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (hold_until_) {
    if (context.time() + 1e-9 >= *hold_until_) {
      hold_until_.reset();
      command_.reset();
      out.events.emplace_back("held");
    }
    return;
  }
  if (!awaiting_landing_) return;
  const auto& s = context.state();
  // Landing is what matters here: a failsafe that replaces our RTL still ends on the ground.
  if ((command_ && context.find(*command_, vehicle::NotificationKind::completed)) || (s.landed && !s.armed)) {
    command_.reset();
    awaiting_landing_ = false;
    out.events.emplace_back("landed");
    return;
  }
  if (command_) {
    if (const auto* r = context.find(*command_, vehicle::NotificationKind::rejected)) {
      command_.reset();
      // The autopilot is already coming down on its own (battery or link failsafe): wait for it.
      if (s.mode == vehicle::FlightMode::land || s.mode == vehicle::FlightMode::rtl) return;
      awaiting_landing_ = false;
      out.faults.push_back("safety: " + r->reason);
    }
  }
}

}  // namespace ama::onboard
