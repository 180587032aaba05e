#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

bool FlightModule::performs(std::string_view action) const {
  const auto n = parse_indexed(action);
  return (n.indices.empty() && (n.base == "takeoff" || n.base == "land")) ||
         (n.base == "height" && n.indices.size() == 1);
}

StartResult FlightModule::start(std::string_view action, ModuleContext& context) {
  const auto n = parse_indexed(action);
  const auto& s = context.state();
  if (n.base == "takeoff") {
    if (s.armed && !s.landed) return StartResult::answered("takeoff_done");
    if (!s.armed) arm_ = context.send(vehicle::VehicleCommand::arm(0));
    command_ = context.send(vehicle::VehicleCommand::takeoff(0, takeoff_altitude_));
    pending_event_ = "takeoff_done";
    return StartResult::until({pending_event_});
  }
  if (n.base == "land") {
    if (!s.armed && s.landed) return StartResult::answered("landed");
    command_ = context.send(vehicle::VehicleCommand::land(0));
    pending_event_ = "landed";
    return StartResult::until({pending_event_});
  }
  const auto k = detail::parse_index(n.indices[0]);
  if (!k || *k >= heights_.size()) return StartResult::failed(std::string(action) + ": no such height");
  command_ = context.send(vehicle::VehicleCommand::go_to(0, s.position[0], s.position[1], s.home[2] + heights_[*k]));
  pending_event_ = format_indexed("height_reached", n.indices, n.dotted);
  return StartResult::until({pending_event_});
}

void FlightModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (arm_) {
    if (const auto* r = context.find(*arm_, vehicle::NotificationKind::rejected)) {
      out.faults.push_back("arm rejected: " + r->reason);
      arm_.reset();
      command_.reset();
      return;
    }
    if (context.find(*arm_, vehicle::NotificationKind::completed)) arm_.reset();
  }
  if (detail::settle(context, command_, pending_event_, pending_event_ == "landed" ? "land" : "flight", out))
    command_.reset();
}

}  // namespace ama::onboard
