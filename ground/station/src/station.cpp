#include "ama/station/station.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <thread>

#include "ama/wire/adapter.hpp"
#include "ama/wire/signing.hpp"
#include "ama/wire/topics.hpp"

namespace ama::station {

const char* to_string(OnboardMode m) {
  switch (m) {
    case OnboardMode::idle:
      return "idle";
    case OnboardMode::running:
      return "running";
    case OnboardMode::updating:
      return "updating";
    case OnboardMode::fallback:
      return "fallback";
    case OnboardMode::done:
      return "done";
    case OnboardMode::launching:
      return "launching";
  }
  return "?";
}

const char* to_string(UpdatePhase p) {
  switch (p) {
    case UpdatePhase::none:
      return "none";
    case UpdatePhase::hot_swapped:
      return "hot_swapped";
    case UpdatePhase::old_stopped:
      return "old_stopped";
    case UpdatePhase::reconfigured:
      return "reconfigured";
    case UpdatePhase::new_started:
      return "new_started";
  }
  return "?";
}

std::optional<CommandKind> command_kind_from_string(const std::string& s) {
  if (s == "start") return CommandKind::start;
  if (s == "abort") return CommandKind::abort;
  if (s == "hold") return CommandKind::hold;
  if (s == "land") return CommandKind::land;
  if (s == "rtl") return CommandKind::rtl;
  if (s == "resume") return CommandKind::resume;
  return std::nullopt;
}

namespace {

// Microseconds of the wall clock: a sequence number that grows across station runs and stations.
std::uint64_t clock_sequence() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

OnboardMode mode_from_wire(ama_wire_OnboardMode m) {
  switch (m) {
    case ama_wire_MODE_RUNNING:
      return OnboardMode::running;
    case ama_wire_MODE_UPDATING:
      return OnboardMode::updating;
    case ama_wire_MODE_FALLBACK:
      return OnboardMode::fallback;
    case ama_wire_MODE_DONE:
      return OnboardMode::done;
    case ama_wire_MODE_LAUNCHING:
      return OnboardMode::launching;
    default:
      return OnboardMode::idle;
  }
}

UpdatePhase phase_from_wire(ama_wire_UpdatePhase p) {
  switch (p) {
    case ama_wire_PHASE_HOT_SWAPPED:
      return UpdatePhase::hot_swapped;
    case ama_wire_PHASE_OLD_STOPPED:
      return UpdatePhase::old_stopped;
    case ama_wire_PHASE_RECONFIGURED:
      return UpdatePhase::reconfigured;
    case ama_wire_PHASE_NEW_STARTED:
      return UpdatePhase::new_started;
    default:
      return UpdatePhase::none;
  }
}

ama_wire_CommandKind command_to_wire(CommandKind k) {
  switch (k) {
    case CommandKind::start:
      return ama_wire_CMD_START;
    case CommandKind::abort:
      return ama_wire_CMD_ABORT;
    case CommandKind::hold:
      return ama_wire_CMD_HOLD;
    case CommandKind::land:
      return ama_wire_CMD_LAND;
    case CommandKind::rtl:
      return ama_wire_CMD_RTL;
    case CommandKind::resume:
      return ama_wire_CMD_RESUME;
  }
  return ama_wire_CMD_HOLD;
}

VehicleStatus status_from_wire(const ama_wire_OnboardStatus& s) {
  VehicleStatus v;
  v.vehicle_id = wire::from_wire_str(s.vehicle_id);
  v.time = s.time;
  v.mode = mode_from_wire(s.mode);
  v.controller_id = wire::from_wire_str(s.controller_id);
  v.controller_hash = wire::from_wire_str(s.controller_hash);
  v.controller_state = s.controller_state;
  v.update_id = wire::from_wire_str(s.update_id);
  v.update_phase = phase_from_wire(s.update_phase);
  if (s.bound_modules._buffer)
    for (std::uint32_t i = 0; i < s.bound_modules._length; ++i)
      v.bound_modules.push_back(wire::from_wire_str(s.bound_modules._buffer[i]));
  v.last_error = wire::from_wire_str(s.last_error);
  v.last_sequence = s.last_sequence;
  return v;
}

std::string seconds_text(std::chrono::milliseconds t) {
  return std::to_string(static_cast<double>(t.count()) / 1000.0).substr(0, 5) + " s";
}

}  // namespace

struct Station::Endpoints {
  Endpoints(wire::FleetTopics& t, const std::string& vehicle_id)
      : options{wire::vehicle_partition(vehicle_id), 0},
        ack_options{wire::vehicle_partition(vehicle_id), dds::kPackageDepth},
        controller_writer(t.controller, options),
        update_writer(t.update, options),
        module_writer(t.module, options),
        command_writer(t.command, options),
        command_ack_reader(t.command_ack, options),
        ack_reader(t.package_ack, ack_options),
        status_reader(t.status, options) {}
  dds::EndpointOptions options;
  // Every ack is kept until taken (a burst of other stations' acks never replaces ours); matched by
  // sequence number.
  dds::EndpointOptions ack_options;
  dds::Writer<ama_wire_ControllerPackage> controller_writer;
  dds::Writer<ama_wire_UpdatePackage> update_writer;
  dds::Writer<ama_wire_ModulePackage> module_writer;
  dds::Writer<ama_wire_Command> command_writer;
  dds::Reader<ama_wire_CommandAck> command_ack_reader;
  dds::Reader<ama_wire_PackageAck> ack_reader;
  dds::Reader<ama_wire_OnboardStatus> status_reader;
  std::optional<VehicleStatus> latest_status;

  dds::Writer<ama_wire_ControllerPackage>& writer_for(const ama_wire_ControllerPackage&) { return controller_writer; }
  dds::Writer<ama_wire_UpdatePackage>& writer_for(const ama_wire_UpdatePackage&) { return update_writer; }
  dds::Writer<ama_wire_ModulePackage>& writer_for(const ama_wire_ModulePackage&) { return module_writer; }
};

struct Station::Dds {
  explicit Dds(std::uint32_t domain) : topics(domain) {}
  wire::FleetTopics topics;
  std::map<std::string, std::unique_ptr<Endpoints>> vehicles;
};

Station::Station(std::uint32_t domain, std::shared_ptr<const signing::PrivateKey> key)
    : dds_(std::make_unique<Dds>(domain)), key_(std::move(key)) {}
Station::~Station() = default;

Station::Endpoints& Station::endpoints(const std::string& vehicle_id) {
  if (!wire::valid_vehicle_id(vehicle_id))
    throw std::invalid_argument("vehicle id '" + vehicle_id + "': use 1 to 64 of A-Z a-z 0-9 _ -");
  auto& e = dds_->vehicles[vehicle_id];
  if (!e) e = std::make_unique<Endpoints>(dds_->topics, vehicle_id);
  return *e;
}

std::uint64_t Station::next_sequence(const std::string& vehicle_id, std::chrono::milliseconds timeout) {
  // The vehicle's status says the last number it accepted: take what has come in; wait (briefly)
  // only for the first one (a vehicle that is not there times out on the package anyway).
  Endpoints& e = endpoints(vehicle_id);
  e.status_reader.take([&](const ama_wire_OnboardStatus& s) {
    if (s.schema_version == wire::kSchemaVersion && wire::from_wire_str(s.vehicle_id) == vehicle_id)
      e.latest_status = status_from_wire(s);
  });
  if (!e.latest_status) (void)status(vehicle_id, std::min(timeout, std::chrono::milliseconds(3000)));
  std::uint64_t seq = std::max(clock_sequence(), last_used_ + 1);
  if (e.latest_status) seq = std::max(seq, e.latest_status->last_sequence + 1);
  last_used_ = seq;
  return seq;
}

template <class M>
UploadOutcome Station::publish(M& message, const std::string& vehicle_id, std::chrono::milliseconds timeout) {
  Endpoints& e = endpoints(vehicle_id);
  message.sequence_number = next_sequence(vehicle_id, timeout);
  wire::SignatureStorage signature;
  if (key_) wire::sign_message(message, *key_, signature);
  auto& writer = e.writer_for(message);
  writer.write(message);
  return wait_for_ack(e, message.sequence_number, vehicle_id, timeout, [&writer] { return writer.matched_readers() > 0; });
}

UploadOutcome Station::upload(const Controller& c, const std::string& vehicle_id, std::chrono::milliseconds timeout,
                              std::vector<std::string> modules, bool replace) {
  wire::OutgoingControllerPackage pkg(c, vehicle_id, 0, std::move(modules), replace);
  ama_wire_ControllerPackage m = pkg.message();
  return publish(m, vehicle_id, timeout);
}

UploadOutcome Station::upload_unchecked(wire::RawBody body, const std::string& vehicle_id,
                                        std::chrono::milliseconds timeout) {
  wire::OutgoingControllerPackage pkg(std::move(body), vehicle_id, 0);
  ama_wire_ControllerPackage m = pkg.message();
  return publish(m, vehicle_id, timeout);
}

UploadOutcome Station::upload_module(const wire::ModuleContent& mod, const std::string& vehicle_id,
                                     std::chrono::milliseconds timeout) {
  wire::OutgoingModulePackage pkg(mod, vehicle_id, 0);
  ama_wire_ModulePackage m = pkg.message();
  return publish(m, vehicle_id, timeout);
}

UploadOutcome Station::upload_update(const ControllerUpdate& u, const std::string& vehicle_id,
                                     std::chrono::milliseconds timeout) {
  wire::OutgoingUpdatePackage pkg(u, vehicle_id, 0);
  ama_wire_UpdatePackage m = pkg.message();
  return publish(m, vehicle_id, timeout);
}

UploadOutcome Station::wait_for_ack(Endpoints& e, std::uint64_t seq, const std::string& vehicle_id,
                                    std::chrono::milliseconds timeout, const std::function<bool()>& matched) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::optional<UploadOutcome> outcome;
  while (!outcome) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (!e.ack_reader.wait(std::min(left, std::chrono::milliseconds(200)))) continue;
    e.ack_reader.take([&](const ama_wire_PackageAck& a) {
      if (wire::from_wire_str(a.vehicle_id) != vehicle_id || a.sequence_number != seq) return;
      UploadOutcome o;
      o.result = a.result == ama_wire_ACK_ACCEPTED ? UploadResult::accepted : UploadResult::rejected;
      o.reason = wire::from_wire_str(a.reason);
      o.detail = wire::from_wire_str(a.detail);
      o.swap_old_state = a.swap_old_state;
      o.swap_new_state = a.swap_new_state;
      outcome = std::move(o);
    });
  }
  if (outcome) return *outcome;
  return UploadOutcome{UploadResult::timeout,
                       "no acknowledgement from vehicle '" + vehicle_id + "' within " + seconds_text(timeout) +
                           (matched() ? "" : " (no vehicle listening)"),
                       {},
                       0,
                       0};
}

UploadOutcome Station::command(CommandKind kind, const std::string& vehicle_id, std::chrono::milliseconds timeout,
                               const std::string& argument) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  Endpoints& e = endpoints(vehicle_id);
  // Commands are volatile: wait until a vehicle listens, then send, repeating (same id) until acked.
  if (!e.command_writer.wait_for_readers(1, timeout))
    return UploadOutcome{
        UploadResult::timeout, "no vehicle listening for commands within " + seconds_text(timeout), {}, 0, 0};
  const std::uint64_t id = next_sequence(vehicle_id, timeout);
  const std::string vid = vehicle_id;
  ama_wire_Command c{};
  c.vehicle_id = wire::wire_str(vid);
  c.schema_version = wire::kSchemaVersion;
  c.command_id = id;
  c.kind = command_to_wire(kind);
  c.argument = wire::wire_str(argument);
  wire::SignatureStorage signature;
  if (key_) wire::sign_message(c, *key_, signature);
  auto next_send = std::chrono::steady_clock::now();
  std::optional<UploadOutcome> outcome;
  while (!outcome && std::chrono::steady_clock::now() < deadline) {
    if (std::chrono::steady_clock::now() >= next_send) {
      e.command_writer.write(c);
      next_send = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    }
    if (!e.command_ack_reader.wait(std::chrono::milliseconds(100))) continue;
    e.command_ack_reader.take([&](const ama_wire_CommandAck& a) {
      if (wire::from_wire_str(a.vehicle_id) != vehicle_id || a.command_id != id) return;
      UploadOutcome o;
      o.result = a.result == ama_wire_ACK_ACCEPTED ? UploadResult::accepted : UploadResult::rejected;
      o.reason = wire::from_wire_str(a.reason);
      outcome = std::move(o);
    });
  }
  if (outcome) return *outcome;
  return UploadOutcome{UploadResult::timeout,
                       "no command acknowledgement from vehicle '" + vehicle_id + "' within " + seconds_text(timeout),
                       {},
                       0,
                       0};
}

std::optional<VehicleStatus> Station::status(const std::string& vehicle_id, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  Endpoints& e = endpoints(vehicle_id);
  bool fresh = false;
  while (true) {
    e.status_reader.take([&](const ama_wire_OnboardStatus& s) {
      if (s.schema_version != wire::kSchemaVersion || wire::from_wire_str(s.vehicle_id) != vehicle_id) return;
      e.latest_status = status_from_wire(s);
      fresh = true;
    });
    if (fresh || (e.latest_status && std::chrono::steady_clock::now() >= deadline)) return e.latest_status;
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    (void)e.status_reader.wait(std::chrono::milliseconds(100));
  }
}

struct VehicleMonitor::Dds {
  Dds(std::uint32_t domain, const std::string& vehicle_id)
      : topics(domain),
        options{wire::vehicle_partition(vehicle_id), 0},
        status_reader(topics.status, options),
        event_reader(topics.event, options),
        telemetry_reader(topics.telemetry, options) {}
  wire::FleetTopics topics;
  dds::EndpointOptions options;
  dds::Reader<ama_wire_OnboardStatus> status_reader;
  dds::Reader<ama_wire_DiscreteEvent> event_reader;
  dds::Reader<ama_wire_Telemetry> telemetry_reader;
  std::string log_writer;            // participant whose log is being followed
  std::uint64_t next_event = 0;      // the number expected next from it
};

VehicleMonitor::VehicleMonitor(std::uint32_t domain, std::string vehicle_id)
    : vehicle_id_(std::move(vehicle_id)), dds_(std::make_unique<Dds>(domain, vehicle_id_)) {}
VehicleMonitor::~VehicleMonitor() = default;

void VehicleMonitor::poll(std::chrono::milliseconds timeout, const Handlers& h) {
  (void)dds_->event_reader.wait(timeout);
  dds_->status_reader.take(
      [&](const ama_wire_OnboardStatus& s) {
        if (s.schema_version != wire::kSchemaVersion || wire::from_wire_str(s.vehicle_id) != vehicle_id_) return;
        if (h.on_status) h.on_status(status_from_wire(s));
      },
      64);
  dds_->event_reader.take_from(
      [&](const ama_wire_DiscreteEvent& e, const dds::Publisher& from) {
        if (e.schema_version != wire::kSchemaVersion || wire::from_wire_str(e.vehicle_id) != vehicle_id_) return;
        if (!from.participant.empty() && from.participant != dds_->log_writer) {
          // Another onboard process (the first one, or one restarted): its own numbering.
          if (!dds_->log_writer.empty() && h.on_new_log) h.on_new_log();
          dds_->log_writer = from.participant;
          dds_->next_event = 0;
        }
        if (e.event_number < dds_->next_event) return;  // replayed after a cut, already handed on
        if (e.event_number > dds_->next_event && h.on_gap) h.on_gap(dds_->next_event, e.event_number - 1);
        dds_->next_event = e.event_number + 1;
        VehicleEvent v;
        v.number = e.event_number;
        v.time = e.time;
        v.controller_id = wire::from_wire_str(e.controller_id);
        v.state_before = e.state_before;
        v.state_after = e.state_after;
        v.action = wire::from_wire_str(e.action);
        v.controllable = e.controllable;
        v.position = {e.position[0], e.position[1], e.position[2]};
        if (h.on_event) h.on_event(v);
      },
      4096);
  dds_->telemetry_reader.take(
      [&](const ama_wire_Telemetry& t) {
        if (t.schema_version != wire::kSchemaVersion || wire::from_wire_str(t.vehicle_id) != vehicle_id_) return;
        VehicleTelemetry v;
        v.time = t.time;
        v.position = {t.position[0], t.position[1], t.position[2]};
        v.velocity = {t.velocity[0], t.velocity[1], t.velocity[2]};
        v.battery_pct = t.battery_pct;
        v.flight_mode = wire::from_wire_str(t.flight_mode);
        v.armed = t.armed;
        v.landed = t.landed;
        if (h.on_telemetry) h.on_telemetry(v);
      },
      64);
}

}  // namespace ama::station
