#include "ama/onboard/onboard_runtime.hpp"

#include <algorithm>
#include <cstdio>

namespace ama::onboard {

const char* to_string(LogKind k) {
  switch (k) {
    case LogKind::deployed:
      return "deployed";
    case LogKind::action:
      return "action";
    case LogKind::event:
      return "event";
    case LogKind::unexpected_event:
      return "unexpected_event";
    case LogKind::ignored_event:
      return "ignored_event";
    case LogKind::completed:
      return "completed";
    case LogKind::hot_swap:
      return "hot_swap";
    case LogKind::update_rejected:
      return "update_rejected";
    case LogKind::phase:
      return "phase";
    case LogKind::reconfigured:
      return "reconfigured";
    case LogKind::module_fault:
      return "module_fault";
    case LogKind::fallback:
      return "fallback";
    case LogKind::vehicle_failsafe:
      return "vehicle_failsafe";
    case LogKind::finished:
      return "finished";
  }
  return "?";
}

const char* to_string(Segment s) {
  switch (s) {
    case Segment::old_mission:
      return "old";
    case Segment::update:
      return "update";
    case Segment::new_mission:
      return "new";
    case Segment::fallback:
      return "fallback";
  }
  return "?";
}

std::vector<ModulePackage> default_fallback_modules() {
  return {ModulePackage{kSafetyModuleId, "safety", nlohmann::json{{"hold_time_s", 3.0}}, {}}};
}

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

OnboardRuntime::OnboardRuntime(vehicle::VehicleLink& link, ModuleRegistry registry, RuntimeOptions options,
                               Controller fallback, std::vector<ModulePackage> fallback_modules)
    : link_(link),
      options_(std::move(options)),
      loader_(std::move(registry)),
      fallback_(std::move(fallback)),
      updates_(options_.vocabulary),
      context_(link, next_command_id_, cursor_) {
  for (auto& p : fallback_modules) {
    auto r = loader_.store(std::move(p));
    if (!r) last_error_ = "fallback module: " + r.reason();
  }
  observe();
}

Result<bool> OnboardRuntime::store_module(ModulePackage package) { return loader_.store(std::move(package)); }

Result<bool> OnboardRuntime::deploy(Controller controller) {
  BindingTable table(controller);
  for (const auto& m : table.modules())
    if (!loader_.is_stored(m)) return Failure{"controller needs module '" + m + "', which is not stored"};
  if (controller.lts().num_states() == 0) return Failure{"controller has no states"};
  auto bound = loader_.bind_exactly(table.modules(), context_);
  if (!bound) return Failure{bound.reason()};
  auto c = std::make_shared<const Controller>(std::move(controller));
  if (enactor_) {
    enactor_->clear_events();
    enactor_->replace(c, c->lts().initial());
  } else {
    enactor_ = std::make_unique<Enactor>(c, options_.enactor);
  }
  table_ = std::move(table);
  fallback_.reset();
  updates_.clear();
  awaited_.clear();
  burst_.clear();
  finished_ = false;
  segment_ = Segment::old_mission;
  add_log(LogKind::deployed, enactor_->state(), enactor_->state(), c->name(), {}, join(loader_.bound()));
  return true;
}

OnboardRuntime::RuntimeAcceptance OnboardRuntime::accept_update(ControllerUpdate update) {
  RuntimeAcceptance a;
  if (!enactor_) {
    a.decision.status = UpdateStatus::no_running_controller;
    a.decision.reason = "no controller deployed";
  } else if (fallback_.active()) {
    a.decision.status = UpdateStatus::fallback_active;
    a.decision.reason = "the fallback controller is flying";
  } else {
    Acceptance accepted = updates_.accept(*enactor_, std::move(update));
    a.decision = std::move(accepted.decision);
    if (accepted.update) {
      BindingTable table(*accepted.update->update_controller(), table_.bindings());
      a.update = AcceptedRuntimeUpdate{std::move(*accepted.update), std::move(table)};
    }
  }
  if (!a.decision.accepted()) {
    const StateId s = enactor_ ? enactor_->state() : 0;
    add_log(LogKind::update_rejected, s, s, to_string(a.decision.status), {}, a.decision.reason);
  }
  return a;
}

UpdateDecision OnboardRuntime::apply_update(AcceptedRuntimeUpdate update) {
  UpdateDecision d;
  if (!enactor_ || fallback_.active()) {
    d.status = enactor_ ? UpdateStatus::fallback_active : UpdateStatus::no_running_controller;
    d.reason = enactor_ ? "the fallback controller is flying" : "no controller deployed";
  } else {
    d = updates_.hot_swap(*enactor_, std::move(update.update));
  }
  if (!d.accepted()) {
    const StateId s = enactor_ ? enactor_->state() : 0;
    add_log(LogKind::update_rejected, s, s, to_string(d.status), {}, d.reason);
    return d;
  }
  table_ = std::move(update.table);
  segment_ = Segment::update;
  finished_ = false;
  // The old controller's id for the log, then its memory freed: both after the swap.
  const ControllerPtr old = updates_.take_retired();
  const std::string old_id = old ? old->id().value : std::string{};
  char buf[160];
  std::snprintf(buf, sizeof buf, "old state %u, f = %u, continues at %u (%s)", d.old_state, d.mapped_state, d.new_state,
                d.mode == StateMapMode::fire_begin_update ? "beginUpdate" : "direct");
  add_log(LogKind::hot_swap, d.old_state, d.new_state, options_.vocabulary.begin_update, {},
          "from " + old_id + ": " + buf);
  return d;
}

UpdateDecision OnboardRuntime::submit_update(ControllerUpdate update) {
  RuntimeAcceptance a = accept_update(std::move(update));
  if (!a.update) return a.decision;
  return apply_update(std::move(*a.update));
}

void OnboardRuntime::abort(std::string why) {
  if (!enactor_) return;
  engage_fallback(FallbackReason::operator_request, std::move(why));
  enact();
}

void OnboardRuntime::add_log(LogKind kind, StateId before, StateId after, std::string label, std::string module,
                             std::string detail) {
  LogEntry e;
  e.time = time_;
  e.kind = kind;
  if (enactor_) e.controller_id = enactor_->controller().id().value;
  e.state_before = before;
  e.state_after = after;
  e.label = std::move(label);
  e.module = std::move(module);
  e.detail = std::move(detail);
  e.position = context_.state().position;
  log_.push_back(std::move(e));
}

void OnboardRuntime::observe() {
  context_.observe(link_.state(), link_.take_notifications(), link_.take_frame());
  time_ = context_.time();
  for (const auto& n : context_.notifications()) {
    if (n.kind == vehicle::NotificationKind::completed) burst_.clear();  // time was spent physically
    if (n.kind == vehicle::NotificationKind::failsafe) {
      const StateId s = enactor_ ? enactor_->state() : 0;
      add_log(LogKind::vehicle_failsafe, s, s, n.reason);
    }
  }
  if (time_ + 1e-9 >= next_sample_) {
    trajectory_.push_back({time_, context_.state().position, segment_, context_.state().battery_pct});
    next_sample_ = time_ + options_.trajectory_period_s;
  }
}

void OnboardRuntime::step() {
  if (enactor_ && !finished_) {
    reports_.clear();
    loader_.poll(context_, reports_);
    for (const auto& r : reports_) {
      if (r.fault) {
        const StateId s = enactor_->state();
        add_log(LogKind::module_fault, s, s, {}, r.module, r.name);
        if (!fallback_.active()) engage_fallback(FallbackReason::module_fault, r.module + ": " + r.name);
      } else {
        accept_event(r.module, r.name);
      }
    }
    enact();
  }
  link_.send_heartbeat();
  link_.advance(options_.tick_s);
  observe();
}

void OnboardRuntime::run_for(double seconds) {
  const double until = time_ + seconds;
  while (time_ + 1e-9 < until) step();
}

void OnboardRuntime::accept_event(const std::string& module, const std::string& name) {
  const Controller& c = enactor_->controller();
  const auto label = c.alphabet().find(name);
  const bool modelled = label && table_.binds(*label, module);
  if (const auto a = awaited_.find(module);
      a != awaited_.end() && std::find(a->second.begin(), a->second.end(), name) != a->second.end()) {
    awaited_.erase(a);
    if (!modelled) {
      const StateId s = enactor_->state();
      add_log(LogKind::completed, s, s, name, module, "the end of an action the controller does not model");
      return;
    }
  }
  if (!modelled) {
    const StateId s = enactor_->state();
    const std::string* owner = label ? table_.module_of(*label) : nullptr;
    add_log(LogKind::ignored_event, s, s, name, module,
            owner ? "bound to module " + *owner : "no binding in the running controller");
    return;
  }
  enactor_->post_event(name);
}

void OnboardRuntime::enact() {
  for (std::size_t i = 0; i < options_.max_transitions_per_tick && !finished_; ++i) {
    const EnactorStep s = enactor_->step(awaited_.empty());
    switch (s.kind) {
      case StepKind::event_taken:
        add_log(LogKind::event, s.from, s.to, enactor_->controller().alphabet().name(*s.label));
        (void)count_step();
        break;
      case StepKind::action_issued:
        dispatch(s);
        (void)count_step();
        break;
      case StepKind::unexpected_event: {
        add_log(LogKind::unexpected_event, s.from, s.to, s.unexpected_name);
        if (!fallback_.active())
          engage_fallback(FallbackReason::unexpected_event, s.unexpected_name + " is not enabled in state " +
                                                                std::to_string(s.from) + " of " +
                                                                enactor_->controller().id().value);
        break;
      }
      case StepKind::waiting:
        return;
      case StepKind::deadlock:
      case StepKind::error_state: {
        const bool on_ground = context_.state().landed;
        if (fallback_.active() || (on_ground && s.kind == StepKind::deadlock)) {
          finished_ = true;
          add_log(LogKind::finished, s.from, s.to, {}, {}, on_ground ? "on the ground" : "airborne");
          return;
        }
        engage_fallback(s.kind == StepKind::deadlock ? FallbackReason::deadlock : FallbackReason::error_state,
                        "state " + std::to_string(s.from) + " of " + enactor_->controller().id().value);
        break;
      }
    }
  }
}

void OnboardRuntime::dispatch(const EnactorStep& s) {
  const std::string& name = enactor_->controller().alphabet().name(*s.label);
  const std::string* module = table_.performer_of(*s.label, loader_);
  add_log(LogKind::action, s.from, s.to, name, module ? *module : std::string{});
  const std::size_t action_entry = log_.size() - 1;
  if (const auto phase = updates_.observe(*enactor_, s)) {
    add_log(LogKind::phase, s.to, s.to, to_string(*phase));
    if (*phase == UpdatePhase::new_started) segment_ = Segment::new_mission;
    if (*phase == UpdatePhase::reconfigured) {
      const auto& p = *updates_.progress();
      auto r = loader_.reconfigure(p.modules_bind, p.modules_unbind, context_);
      if (!r) {
        last_error_ = r.reason();
        add_log(LogKind::module_fault, s.to, s.to, name, {}, r.reason());
        engage_fallback(FallbackReason::module_fault, "reconfigure: " + r.reason());
        return;
      }
      std::erase_if(awaited_, [&](const auto& a) { return !loader_.is_bound(a.first); });
      add_log(LogKind::reconfigured, s.to, s.to, name, {},
              "bound [" + join(p.modules_bind) + "] unbound [" + join(p.modules_unbind) + "] now [" +
                  join(loader_.bound()) + "]");
    }
  }
  if (!module) return;  // an action no module performs completes at once
  StartResult r = loader_.start(*module, name, context_);
  if (!r.ok) {
    last_error_ = r.fault;
    add_log(LogKind::module_fault, s.to, s.to, name, *module, r.fault);
    if (!fallback_.active()) engage_fallback(FallbackReason::module_fault, *module + ": " + r.fault);
    return;
  }
  // An action whose end the controller does not model (e.g. a grab with no `grabbed` event)
  // holds the controller's next action until the module reports that end.
  if (!r.completions.empty()) {
    const Controller& c = enactor_->controller();
    const bool modelled = std::any_of(r.completions.begin(), r.completions.end(), [&](const std::string& e) {
      const auto label = c.alphabet().find(e);
      return label && table_.binds(*label, *module);
    });
    if (!modelled) {
      awaited_[*module] = r.completions;
      log_[action_entry].detail = "until " + join(r.completions) + " (not in the model)";
    }
  }
  for (const auto& e : r.events) accept_event(*module, e);
}

void OnboardRuntime::engage_fallback(FallbackReason reason, std::string detail) {
  if (fallback_.active()) return;
  const StateId before = enactor_->state();
  fallback_.engage(*enactor_, reason, detail, time_);
  updates_.clear();
  awaited_.clear();
  table_ = BindingTable(enactor_->controller());
  auto r = loader_.bind_exactly(table_.modules(), context_);
  if (!r) last_error_ = "fallback modules: " + r.reason();
  segment_ = Segment::fallback;
  finished_ = false;
  add_log(LogKind::fallback, before, enactor_->state(), to_string(reason), {}, std::move(detail));
}

bool OnboardRuntime::count_step() {
  if (options_.max_steps_per_second == 0 || fallback_.active()) return false;
  burst_.push_back(time_);
  const auto recent = std::lower_bound(burst_.begin(), burst_.end(), time_ - 1.0 + 1e-9);
  burst_.erase(burst_.begin(), recent);
  if (burst_.size() <= options_.max_steps_per_second) return false;
  const std::size_t n = burst_.size();
  burst_.clear();
  const std::string last = log_.empty() ? std::string{} : log_.back().label;
  engage_fallback(FallbackReason::zero_time_loop,
                  std::to_string(n) +
                      " discrete steps within 1 s of simulated time with no vehicle command "
                      "completed (a loop through actions that take no time; last: " +
                      last + ")");
  return true;
}

RuntimeStatus OnboardRuntime::status() const {
  RuntimeStatus s;
  s.time = time_;
  s.deployed = enactor_ != nullptr;
  if (enactor_) {
    s.controller_id = enactor_->controller().id();
    s.state = enactor_->state();
  }
  s.finished = finished_;
  s.fallback = fallback_.activation();
  s.update = updates_.progress();
  s.segment = segment_;
  s.bound_modules = loader_.bound();
  for (const auto& a : awaited_) s.awaited_modules.push_back(a.first);
  s.last_error = last_error_;
  return s;
}

nlohmann::json to_json(const LogEntry& e) {
  nlohmann::json j{{"time", e.time},         {"kind", to_string(e.kind)}, {"controller", e.controller_id},
                   {"from", e.state_before}, {"to", e.state_after},       {"label", e.label},
                   {"position", e.position}};
  if (!e.module.empty()) j["module"] = e.module;
  if (!e.detail.empty()) j["detail"] = e.detail;
  return j;
}

nlohmann::json to_json(const TrajectorySample& s) {
  return nlohmann::json{
      {"time", s.time}, {"position", s.position}, {"segment", to_string(s.segment)}, {"battery", s.battery_pct}};
}

std::string format_log_entry(const LogEntry& e) {
  char head[96];
  std::snprintf(head, sizeof head, "%9.3f %-16s", e.time, to_string(e.kind));
  std::string s = head;
  s += " " + e.label;
  s += " " + std::to_string(e.state_before) + "->" + std::to_string(e.state_after);
  s += " (" + e.controller_id + ")";
  if (!e.module.empty()) s += " " + e.module;
  char pos[80];
  std::snprintf(pos, sizeof pos, " at (%.1f, %.1f, %.1f)", e.position[0], e.position[1], e.position[2]);
  s += pos;
  if (!e.detail.empty()) s += " : " + e.detail;
  return s;
}

}  // namespace ama::onboard
