#include <numbers>

#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

bool SpinModule::performs(std::string_view action) const { return action == "spin"; }

StartResult SpinModule::start(std::string_view /*action*/, ModuleContext& context) {
  command_ = context.send(vehicle::VehicleCommand::spin(0, rate_deg_s_ * std::numbers::pi / 180.0, turns_));
  return StartResult::until({"spin_done"});
}

void SpinModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (detail::settle(context, command_, "spin_done", "spin", out)) command_.reset();
}

}  // namespace ama::onboard
