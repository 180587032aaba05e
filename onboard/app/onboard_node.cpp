#include "onboard_node.hpp"

#include <chrono>
#include <cstdio>
#include <deque>
#include <iostream>
#include <mutex>
#include <thread>

#include "ama/common/controller_file.hpp"
#include "ama/sim/simulated_vehicle.hpp"
#include "ama/vehicle/dds_vehicle_link.hpp"
#include "ama/wire/adapter.hpp"
#include "ama/wire/topics.hpp"
#include "flight_record.hpp"
#include "package_guard.hpp"

namespace ama::onboard {
namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// A claimed id as it can travel back in an ack: bytes that are not valid UTF-8 become '?'.
std::string answerable(const char* raw) {
  std::string s = wire::from_wire_str(raw), out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    if (ok) {
      out.append(s, i, n);
      i += n;
    } else {
      out.push_back('?');
      ++i;
    }
  }
  return out;
}

}  // namespace

// Every endpoint in the vehicle's own partition; the readers keep each sample until taken (no
// writer's sample replaces another's), bounded.
constexpr std::int32_t kInbox = 64;

struct OnboardNode::Dds {
  Dds(std::uint32_t domain, const std::string& vehicle_id)
      : topics(domain),
        inbox{wire::vehicle_partition(vehicle_id), kInbox},
        out{wire::vehicle_partition(vehicle_id), 0},
        controller_reader(topics.controller, inbox),
        update_reader(topics.update, inbox),
        module_reader(topics.module, inbox),
        command_reader(topics.command, inbox),
        ack_writer(topics.package_ack, out),
        command_ack_writer(topics.command_ack, out),
        status_writer(topics.status, out),
        event_writer(topics.event, out),
        telemetry_writer(topics.telemetry, out) {}
  wire::FleetTopics topics;
  dds::EndpointOptions inbox, out;
  dds::Reader<ama_wire_ControllerPackage> controller_reader;
  dds::Reader<ama_wire_UpdatePackage> update_reader;
  dds::Reader<ama_wire_ModulePackage> module_reader;
  dds::Reader<ama_wire_Command> command_reader;
  dds::Writer<ama_wire_PackageAck> ack_writer;
  dds::Writer<ama_wire_CommandAck> command_ack_writer;
  dds::Writer<ama_wire_OnboardStatus> status_writer;
  dds::Writer<ama_wire_DiscreteEvent> event_writer;
  dds::Writer<ama_wire_Telemetry> telemetry_writer;
};

namespace {
// Creates the state directory and installs the keys to trust before the guard reads them.
std::filesystem::path prepared_state_dir(const OnboardOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.state_dir, ec);
  if (ec) throw std::runtime_error("cannot create the state directory " + o.state_dir.string() + ": " + ec.message());
  for (const auto& k : o.trust_keys) {
    auto id = signing::TrustedKeys::install(k, PackageGuard::keys_dir(o.state_dir));
    if (!id) throw std::runtime_error("--trust-key: " + id.reason());
  }
  return o.state_dir;
}

}  // namespace

OnboardNode::OnboardNode(OnboardOptions options)
    : options_(std::move(options)), guard_(prepared_state_dir(options_)), start_time_(now_s()) {
  if (!wire::valid_vehicle_id(options_.vehicle_id))
    throw std::runtime_error("vehicle id '" + options_.vehicle_id + "': use 1 to 64 of A-Z a-z 0-9 _ -");
  if (guard_.trusted().size() == 0)
    log("no trusted ground key in " + PackageGuard::keys_dir(options_.state_dir).string() +
        ": every package and command will be refused (add one with --trust-key KEY.pub)");
  else
    for (const auto& id : guard_.trusted().ids()) log("trusting ground key " + id);
  if (options_.link == VehicleLinkKind::sim) {
    sim::SimulatedVehicleOptions so;
    so.vehicle_id = options_.vehicle_id;
    so.world_file = options_.world_file;
    so.seed = options_.seed;
    so.home = options_.home;
    so.camera = options_.camera;
    auto link = sim::load_simulated_vehicle(so);
    if (!link) throw std::runtime_error(link.reason());
    vehicle_ = std::move(link).value();
  } else if (options_.link == VehicleLinkKind::dds) {
    auto link = std::make_unique<vehicle::DdsVehicleLink>(options_.vehicle_id, options_.vehicle_domain);
    log("waiting for vehicle " + options_.vehicle_id + " on DDS domain " + std::to_string(options_.vehicle_domain));
    if (!link->wait_for_vehicle(std::chrono::seconds(30))) log("no vehicle state yet; going on and listening");
    vehicle_ = std::move(link);
  }
  core_ = vehicle_ ? std::make_unique<OnboardCore>(*vehicle_, options_.state_dir)
                   : std::make_unique<OnboardCore>(options_.state_dir);
  if (vehicle_) {
    record_ = std::make_unique<FlightRecord>(options_.state_dir, options_.vehicle_id);
    if (!record_->error().empty()) log(record_->error() + " (the flight record is written at exit only)");
  }
  for (const auto& e : core_->load_errors()) log(e);
  for (const auto& n : core_->load_notes()) log(n);
  if (options_.resume && vehicle_ && core_->stored_controller()) {
    const Reply r = core_->resume_stored();
    log(r.accepted ? "resuming the stored mission " + core_->stored_controller()->id().value + ": " + r.detail
                   : "cannot resume the stored mission: " + r.reason);
  } else if (core_->stored_controller()) {
    log("resumed with stored controller " + core_->stored_controller()->id().value +
        (core_->stored_update() ? " and stored update " + core_->stored_update()->update_id +
                                      " (not flying; deploy, or START to resume the update)"
         : vehicle_ ? std::string(" (not flying; deploy or START)")
                    : std::string(" (no vehicle attached)")));
  }
  dds_ = std::make_unique<Dds>(options_.domain, options_.vehicle_id);
}

OnboardNode::~OnboardNode() = default;

void OnboardNode::log(const std::string& line) const {
  std::cerr << "ama-onboard[" << options_.vehicle_id << "]: " << line << std::endl;
}

CoreStatus OnboardNode::current_status() const {
  CoreStatus s = core_->status();
  if (!core_->attached()) s.time = now_s() - start_time_;  // nothing flies: the node's own clock
  return s;
}

void OnboardNode::publish_status() {
  const CoreStatus s = current_status();
  VehicleStatus st;
  st.vehicle_id = options_.vehicle_id;
  st.time = s.time;
  st.mode = s.mode;
  st.controller_id = s.controller_id;
  st.controller_hash = s.controller_hash;
  st.controller_state = s.state;
  st.update_id = s.update_id;
  st.update_phase = s.update_phase.value_or(UpdatePhase::none);
  st.bound_modules = s.bound_modules;
  st.last_error = !last_error_.empty() ? last_error_ : s.last_error;
  {
    const std::lock_guard lock(guard_mutex_);
    st.last_sequence = guard_.last_sequence();
  }
  const wire::OutgoingStatus out(std::move(st));
  dds_->status_writer.write(out.message());
  last_published_ = s;
}

void OnboardNode::send_ack(std::uint64_t seq, const std::string& id, const std::string& hash, const Reply& r) {
  PackageAnswer a;
  a.vehicle_id = options_.vehicle_id;
  a.sequence_number = seq;
  a.package_id = id;
  a.package_hash = hash;
  a.result = r.accepted ? AckResult::accepted : AckResult::rejected;
  a.reason = r.reason;
  a.detail = r.detail;
  a.swap_old_state = r.swap_old_state;
  a.swap_new_state = r.swap_new_state;
  const wire::OutgoingPackageAck out(std::move(a));
  dds_->ack_writer.write(out.message());
}

// The intake thread checks (signature, sequence number) and decodes each package; the flight
// loop applies the result between two ticks and answers. Nothing of a package is decoded on the loop.

OnboardNode::Applied OnboardNode::refusal(const char* what, std::uint64_t seq, std::string id, std::string hash,
                                          std::string reason) {
  return [this, what, seq, id = std::move(id), hash = std::move(hash), reason = std::move(reason)] {
    last_error_ = std::string("refused ") + what + " '" + id + "': " + reason;
    log(last_error_);
    send_ack(seq, id, hash, Reply::refused(reason));
  };
}

OnboardNode::Applied OnboardNode::intake_controller(const ama_wire_ControllerPackage& m) {
  const std::string claimed_id = answerable(m.controller.controller_id);
  const std::string claimed_hash = answerable(m.controller.hash);
  const std::uint64_t seq = m.sequence_number;
  // Signature and sequence number first: nothing of an unauthorised package is parsed.
  if (auto admitted = admit(m, seq); !admitted)
    return refusal("controller", seq, claimed_id, claimed_hash, admitted.reason());
  auto received = std::make_shared<Result<wire::ReceivedControllerPackage>>(wire::from_wire(m));
  return [this, seq, claimed_id, claimed_hash, received] {
    Reply reply;
    if (!*received) {
      reply = Reply::refused(received->reason());
    } else {
      reply = core_->deploy(received->value().controller, received->value().replace);
    }
    if (reply.accepted) {
      last_error_.clear();
      const auto& c = received->value().controller;
      log("accepted controller " + c.id().value + " (" + std::to_string(c.lts().num_states()) + " states, " +
          std::to_string(c.lts().num_transitions()) + " transitions)" +
          (reply.detail.empty() ? "" : ": " + reply.detail));
    } else {
      last_error_ = "rejected controller '" + claimed_id + "': " + reply.reason;
      log(last_error_);
    }
    send_ack(seq, claimed_id, claimed_hash, reply);
  };
}

OnboardNode::Applied OnboardNode::intake_update(const ama_wire_UpdatePackage& m) {
  const std::string claimed_id = answerable(m.update_id);
  const std::string claimed_hash = answerable(m.update_controller.hash);
  const std::uint64_t seq = m.sequence_number;
  if (auto admitted = admit(m, seq); !admitted)
    return refusal("update", seq, claimed_id, claimed_hash, admitted.reason());
  auto received = std::make_shared<Result<wire::ReceivedUpdatePackage>>(wire::from_wire(m));
  return [this, seq, claimed_id, claimed_hash, received] {
    Reply reply;
    if (!*received)
      reply = Reply::refused(received->reason());
    else
      reply = core_->update(std::move(*received).value().update);
    if (reply.accepted) {
      last_error_.clear();
      log("accepted update " + claimed_id + ": " + reply.detail);
    } else {
      last_error_ = "rejected update '" + claimed_id + "': " + reply.reason;
      log(last_error_);
    }
    send_ack(seq, claimed_id, claimed_hash, reply);
  };
}

OnboardNode::Applied OnboardNode::intake_module(const ama_wire_ModulePackage& m) {
  const std::string claimed_id = answerable(m.module_id);
  const std::uint64_t seq = m.sequence_number;
  if (auto admitted = admit(m, seq); !admitted)
    return [this, seq, claimed_id, reason = admitted.reason()] {
      log("refused module '" + claimed_id + "': " + reason);
      send_ack(seq, claimed_id, "", Reply::refused(reason));
    };
  auto received = std::make_shared<Result<wire::ReceivedModulePackage>>(wire::from_wire(m));
  return [this, seq, claimed_id, received] {
    Reply reply;
    std::string hash;
    if (!*received) {
      reply = Reply::refused(received->reason());
    } else {
      hash = ama::module_content_hash(received->value().module);
      reply = core_->store_module(received->value().module);
    }
    if (reply.accepted)
      log("stored module " + claimed_id + " (" + received->value().module.kind + ")");
    else
      log("rejected module '" + claimed_id + "': " + reply.reason);
    send_ack(seq, claimed_id, hash, reply);
  };
}

void OnboardNode::handle_command(const ama_wire_Command& m) {
  if (wire::from_wire_str(m.vehicle_id) != options_.vehicle_id) return;
  if (m.command_id == last_command_id_ && last_command_ack_ && authentic(m)) {
    // The sender repeats until acknowledged: the same command again, answered as before.
    send_command_ack(m.command_id, *last_command_ack_);
    return;
  }
  Reply reply;
  if (auto admitted = admit(m, m.command_id); !admitted) {
    reply = Reply::refused(admitted.reason());
    log(std::string("command ") + std::to_string(static_cast<int>(m.kind)) + ": refused, " + reply.reason);
    send_command_ack(m.command_id, reply);
    return;
  }
  if (auto command = wire::from_wire(m); !command) {
    reply = Reply::refused(command.reason());
  } else {
    reply = core_->command(command.value().kind, command.value().argument);
  }
  last_command_id_ = m.command_id;
  last_command_ack_ = reply;
  log(std::string("command ") + std::to_string(static_cast<int>(m.kind)) + ": " +
      (reply.accepted ? "accepted, " + reply.detail : "rejected, " + reply.reason));
  send_command_ack(m.command_id, reply);
}

void OnboardNode::send_command_ack(std::uint64_t id, const Reply& reply) {
  const wire::OutgoingCommandAck out(CommandAnswer{options_.vehicle_id, id,
                                                   reply.accepted ? AckResult::accepted : AckResult::rejected,
                                                   reply.accepted ? reply.detail : reply.reason});
  dds_->command_ack_writer.write(out.message());
}

void OnboardNode::refuse(const ama_wire_ControllerPackage& m, const std::string& reason) {
  send_ack(m.sequence_number, answerable(m.controller.controller_id), answerable(m.controller.hash),
           Reply::refused(reason));
}
void OnboardNode::refuse(const ama_wire_UpdatePackage& m, const std::string& reason) {
  send_ack(m.sequence_number, answerable(m.update_id), answerable(m.update_controller.hash), Reply::refused(reason));
}
void OnboardNode::refuse(const ama_wire_ModulePackage& m, const std::string& reason) {
  send_ack(m.sequence_number, answerable(m.module_id), "", Reply::refused(reason));
}
void OnboardNode::refuse(const ama_wire_Command& m, const std::string& reason) {
  send_command_ack(m.command_id, Reply::refused(reason));
}

bool OnboardNode::admitted_rate(const dds::Publisher& from) {
  const std::lock_guard lock(guard_mutex_);
  if (guard_.within_rate(from.participant, now_s())) return true;
  if (dropped_[from.participant]++ % 100 == 0)
    log("rate limit: refusing messages from participant " + from.participant + " (" +
        std::to_string(dropped_[from.participant]) + " so far)");
  return false;
}

// Each message is handled on its own: a bad one is answered and the others go on. Every
// participant has its own budget; over it, its messages are refused unread (the ack says so).
template <class M, class Fn>
auto OnboardNode::guarded(Fn fn) {
  return [this, fn](const M& m, const dds::Publisher& from) {
    try {
      if (wire::from_wire_str(m.vehicle_id) != options_.vehicle_id) return;  // another vehicle's
      if (!admitted_rate(from)) {
        refuse(m, "rate limit: too many messages from this participant");
        return;
      }
      fn(m);
    } catch (const std::exception& e) {
      // Still answered: the sender learns that its package (or command) was refused and why.
      const std::string what = e.what();
      log("message refused: " + what);
      try {
        refuse(m, "malformed: " + what);
      } catch (const std::exception& again) {
        log(std::string("cannot answer a malformed message: ") + again.what());
      }
    }
  };
}

void OnboardNode::intake_loop() {
  auto queue = [this](Applied a) {
    {
      const std::lock_guard lock(queue_mutex_);
      decoded_.push_back(std::move(a));
    }
    queue_cv_.notify_one();
  };
  while (!intake_stop_.load()) {
    try {
      (void)dds_->controller_reader.wait(std::chrono::milliseconds(10));
      dds_->module_reader.take_from(
          guarded<ama_wire_ModulePackage>([&](const ama_wire_ModulePackage& m) { queue(intake_module(m)); }));
      dds_->controller_reader.take_from(guarded<ama_wire_ControllerPackage>(
          [&](const ama_wire_ControllerPackage& m) { queue(intake_controller(m)); }));
      dds_->update_reader.take_from(
          guarded<ama_wire_UpdatePackage>([&](const ama_wire_UpdatePackage& m) { queue(intake_update(m)); }));
    } catch (const std::exception& e) {
      log(std::string("package intake: ") + e.what());
    }
  }
}

bool OnboardNode::wait_for_packages(std::chrono::milliseconds timeout) {
  std::unique_lock lock(queue_mutex_);
  return queue_cv_.wait_for(lock, timeout, [this] { return !decoded_.empty(); });
}

void OnboardNode::handle_inputs() {
  std::deque<Applied> ready;
  {
    const std::lock_guard lock(queue_mutex_);
    ready.swap(decoded_);
  }
  for (auto& apply : ready) {
    try {
      apply();
    } catch (const std::exception& e) {
      last_error_ = std::string("package dropped: ") + e.what();
      log(last_error_);
    }
  }
  dds_->command_reader.take_from(guarded<ama_wire_Command>([this](const ama_wire_Command& m) { handle_command(m); }));
}

void OnboardNode::publish_events() {
  const auto& log_entries = core_->runtime().log();
  for (; log_cursor_ < log_entries.size(); ++log_cursor_) {
    const LogEntry& e = log_entries[log_cursor_];
    log(format_log_entry(e));
    bool controllable = false;
    if (e.kind == LogKind::action)
      controllable = true;
    else if (e.kind != LogKind::event && e.kind != LogKind::hot_swap)
      continue;
    VehicleEvent ev;
    ev.vehicle_id = options_.vehicle_id;
    ev.number = event_number_++;
    ev.time = e.time;
    ev.controller_id = e.controller_id;
    ev.state_before = e.state_before;
    ev.state_after = e.state_after;
    ev.action = e.label;
    ev.controllable = controllable;
    for (std::size_t i = 0; i < 3; ++i) ev.position[i] = e.position[i];
    const wire::OutgoingEvent out(std::move(ev));
    dds_->event_writer.write(out.message());
  }
}

void OnboardNode::publish_telemetry() {
  const auto s = core_->vehicle_state();
  if (s.time + 1e-9 < next_telemetry_) return;
  next_telemetry_ = s.time + 0.1;
  VehicleTelemetry t;
  t.vehicle_id = options_.vehicle_id;
  t.time = s.time;
  t.position = s.position;
  t.velocity = s.velocity;
  t.attitude = s.attitude;
  t.battery_pct = s.battery_pct;
  t.battery_voltage = s.battery_voltage;
  t.flight_mode = vehicle::to_string(s.mode);
  t.armed = s.armed;
  t.landed = s.landed;
  const wire::OutgoingTelemetry out(std::move(t));
  dds_->telemetry_writer.write(out.message());
}

void OnboardNode::track_ground_link() {
  const bool present = dds_->status_writer.matched_readers() > 0;
  if (present == ground_present_) return;
  ground_present_ = present;
  const double t = current_status().time;
  char buf[120];
  if (present)
    std::snprintf(buf, sizeof buf, "ground link back at t=%.2f s (a station listens)", t);
  else
    std::snprintf(buf, sizeof buf, "ground link lost at t=%.2f s (no station listens); flying on", t);
  log(buf);
}

void OnboardNode::write_flight_record() const {
  if (!record_) return;
  if (auto w = record_->finish(core_->runtime()); !w)
    log("cannot write the flight record: " + w.reason());
  else
    log("flight record " + record_->path().string() + " (as it went: " + record_->lines_path().string() + ")");
}

int OnboardNode::run(const std::atomic<bool>& stop) {
  log("vehicle " + options_.vehicle_id + " on DDS domain " + std::to_string(options_.domain) + ", state in " +
      options_.state_dir.string() +
      (options_.link == VehicleLinkKind::sim   ? ", in-process simulator"
       : options_.link == VehicleLinkKind::dds ? ", vehicle over DDS"
                                               : ", no vehicle"));
  publish_status();
  intake_stop_ = false;
  std::thread intake([this] { intake_loop(); });
  struct Join {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Join() {
      stop = true;
      t.join();
    }
  } join{intake_stop_, intake};
  double last_status = now_s();
  const double wall0 = now_s();
  const double sim0 = core_->status().time;
  while (!stop.load()) {
    try {
      if (!core_->attached()) {
        // No vehicle: packages only. Wake up for a package or every 100 ms.
        (void)wait_for_packages(std::chrono::milliseconds(100));
        handle_inputs();
      } else {
        handle_inputs();
        core_->step();
        publish_events();
        publish_telemetry();
        if (record_) record_->append(core_->runtime());
        if (options_.link == VehicleLinkKind::sim && options_.rate > 0) {
          const double due = wall0 + (core_->status().time - sim0) / options_.rate;
          const double wait = due - now_s();
          if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
        }
      }
      track_ground_link();
      const bool changed = !last_published_ || [&] {
        CoreStatus a = current_status(), b = *last_published_;
        a.time = b.time = 0;
        return !(a == b);
      }();
      if (changed || now_s() - last_status >= 0.5) {
        publish_status();
        last_status = now_s();
      }
    } catch (const std::exception& e) {
      // A DDS error on one message must not take the vehicle down; report and go on.
      last_error_ = e.what();
      log("error: " + last_error_);
    }
  }
  write_flight_record();
  log("shutting down");
  return 0;
}

}  // namespace ama::onboard
