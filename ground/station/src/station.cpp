#include "ama/station/station.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include "ama/wire/adapter.hpp"
#include "ama/wire/signing.hpp"
#include "ama/wire/topics.hpp"

namespace ama::station {

namespace {

// Microseconds of the wall clock: a sequence number that grows across station runs and stations.
std::uint64_t clock_sequence() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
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
  std::string unreadable;  // why the vehicle's latest unreadable sample could not be read

  // Takes the status samples that came in: the latest readable one of this vehicle is kept.
  bool take_status(const std::string& vehicle_id) {
    bool fresh = false;
    status_reader.take([&](const ama_wire_OnboardStatus& m) {
      if (wire::from_wire_str(m.vehicle_id) != vehicle_id) return;
      auto s = wire::from_wire(m);
      if (!s) {
        unreadable = s.reason();
        return;
      }
      latest_status = std::move(s).value();
      fresh = true;
    });
    return fresh;
  }
  // " (the vehicle's status is unreadable: ...)" when it was, else empty.
  std::string unreadable_note() const {
    return unreadable.empty() ? std::string() : " (its status is unreadable: " + unreadable + ")";
  }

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
  (void)e.take_status(vehicle_id);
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
  return wait_for_ack(e, message.sequence_number, vehicle_id, timeout,
                      [&writer] { return writer.matched_readers() > 0; });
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

UploadOutcome Station::upload_module(const ModuleContent& mod, const std::string& vehicle_id,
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
    e.ack_reader.take([&](const ama_wire_PackageAck& m) {
      if (wire::from_wire_str(m.vehicle_id) != vehicle_id || m.sequence_number != seq) return;
      auto a = wire::from_wire(m);
      UploadOutcome o;
      if (!a) {
        o.result = UploadResult::rejected;
        o.reason = "the vehicle's answer cannot be read: " + a.reason();
      } else {
        o.result = a.value().result == AckResult::accepted ? UploadResult::accepted : UploadResult::rejected;
        o.reason = a.value().reason;
        o.detail = a.value().detail;
        o.swap_old_state = a.value().swap_old_state;
        o.swap_new_state = a.value().swap_new_state;
      }
      outcome = std::move(o);
    });
  }
  if (outcome) return *outcome;
  (void)e.take_status(vehicle_id);
  return UploadOutcome{UploadResult::timeout,
                       "no acknowledgement from vehicle '" + vehicle_id + "' within " + seconds_text(timeout) +
                           (matched() ? "" : " (no vehicle listening)") + e.unreadable_note(),
                       {},
                       0,
                       0};
}

UploadOutcome Station::command(OperatorCommand kind, const std::string& vehicle_id, std::chrono::milliseconds timeout,
                               const std::string& argument) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  Endpoints& e = endpoints(vehicle_id);
  // Commands are volatile: wait until a vehicle listens, then send, repeating (same id) until acked.
  if (!e.command_writer.wait_for_readers(1, timeout))
    return UploadOutcome{
        UploadResult::timeout, "no vehicle listening for commands within " + seconds_text(timeout), {}, 0, 0};
  const std::uint64_t id = next_sequence(vehicle_id, timeout);
  wire::OutgoingCommand outgoing(CommandMessage{vehicle_id, id, kind, argument});
  ama_wire_Command& c = outgoing.message();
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
    e.command_ack_reader.take([&](const ama_wire_CommandAck& m) {
      if (wire::from_wire_str(m.vehicle_id) != vehicle_id || m.command_id != id) return;
      auto a = wire::from_wire(m);
      UploadOutcome o;
      o.result = a && a.value().result == AckResult::accepted ? UploadResult::accepted : UploadResult::rejected;
      o.reason = a ? a.value().reason : "the vehicle's answer cannot be read: " + a.reason();
      outcome = std::move(o);
    });
  }
  if (outcome) return *outcome;
  (void)e.take_status(vehicle_id);
  return UploadOutcome{UploadResult::timeout,
                       "no command acknowledgement from vehicle '" + vehicle_id + "' within " + seconds_text(timeout) +
                           e.unreadable_note(),
                       {},
                       0,
                       0};
}

std::optional<VehicleStatus> Station::status(const std::string& vehicle_id, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  Endpoints& e = endpoints(vehicle_id);
  while (true) {
    const bool fresh = e.take_status(vehicle_id);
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
  std::string log_writer;        // participant whose log is being followed
  std::uint64_t next_event = 0;  // the number expected next from it
  std::set<std::string> told;    // reasons of unreadable samples already handed on
};

VehicleMonitor::VehicleMonitor(std::uint32_t domain, std::string vehicle_id)
    : vehicle_id_(std::move(vehicle_id)), dds_(std::make_unique<Dds>(domain, vehicle_id_)) {}
VehicleMonitor::~VehicleMonitor() = default;

void VehicleMonitor::poll(std::chrono::milliseconds timeout, const Handlers& h) {
  (void)dds_->event_reader.wait(timeout);
  // Unreadable samples of this vehicle are told once per distinct reason, never dropped silently.
  auto unreadable = [&](const std::string& why) {
    if (dds_->told.insert(why).second && h.on_unreadable) h.on_unreadable(why);
  };
  dds_->status_reader.take(
      [&](const ama_wire_OnboardStatus& m) {
        if (wire::from_wire_str(m.vehicle_id) != vehicle_id_) return;
        auto s = wire::from_wire(m);
        if (!s) return unreadable(s.reason());
        if (h.on_status) h.on_status(s.value());
      },
      64);
  dds_->event_reader.take_from(
      [&](const ama_wire_DiscreteEvent& m, const dds::Publisher& from) {
        if (wire::from_wire_str(m.vehicle_id) != vehicle_id_) return;
        auto e = wire::from_wire(m);
        if (!e) return unreadable(e.reason());
        if (!from.participant.empty() && from.participant != dds_->log_writer) {
          // Another onboard process (the first one, or one restarted): its own numbering.
          if (!dds_->log_writer.empty() && h.on_new_log) h.on_new_log();
          dds_->log_writer = from.participant;
          dds_->next_event = 0;
        }
        if (e.value().number < dds_->next_event) return;  // replayed after a cut, already handed on
        if (e.value().number > dds_->next_event && h.on_gap) h.on_gap(dds_->next_event, e.value().number - 1);
        dds_->next_event = e.value().number + 1;
        if (h.on_event) h.on_event(e.value());
      },
      4096);
  dds_->telemetry_reader.take(
      [&](const ama_wire_Telemetry& m) {
        if (wire::from_wire_str(m.vehicle_id) != vehicle_id_) return;
        auto t = wire::from_wire(m);
        if (!t) return unreadable(t.reason());
        if (h.on_telemetry) h.on_telemetry(t.value());
      },
      64);
}

struct VehicleDiscovery::Dds {
  explicit Dds(std::uint32_t domain)
      : topics(domain), options{wire::vehicle_partition("*"), 0}, status_reader(topics.status, options) {}
  wire::FleetTopics topics;
  dds::EndpointOptions options;
  dds::Reader<ama_wire_OnboardStatus> status_reader;
};

VehicleDiscovery::VehicleDiscovery(std::uint32_t domain) : dds_(std::make_unique<Dds>(domain)) {}
VehicleDiscovery::~VehicleDiscovery() = default;

std::vector<std::string> VehicleDiscovery::poll(std::chrono::milliseconds timeout) {
  (void)dds_->status_reader.wait(timeout);
  std::set<std::string> heard;
  dds_->status_reader.take(
      [&](const ama_wire_OnboardStatus& m) {
        const std::string id = wire::from_wire_str(m.vehicle_id);
        if (wire::valid_vehicle_id(id)) heard.insert(id);
      },
      256);
  return {heard.begin(), heard.end()};
}

}  // namespace ama::station
