#pragma once
/// The server side of the DDS vehicle link: simulated vehicles of one world behind the topics of
/// idl/vehicle.idl (keyed by vehicle id), paced in real time, faster, or as fast as possible.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ama/sim/simulation.hpp"

namespace ama::sim {

struct ServeOptions {
  std::uint32_t domain = 0;
  double rate = 1.0;         ///< simulated seconds per wall second; <= 0: as fast as possible
  double state_rate = 50.0;  ///< state samples per simulated second [Hz]
  double duration = 0.0;     ///< stop after this much simulated time [s]; 0: until stopped
  /// Battery consumption factor changes at simulated times: (time [s], factor), in time order
  /// (the unexpected-consumption scenario without a command for it on the wire).
  std::vector<std::pair<double, double>> consumption_schedule;
};

struct ServeStats {
  double sim_time = 0.0;   ///< [s]
  double wall_time = 0.0;  ///< [s]
  std::uint64_t commands = 0, heartbeats = 0, states = 0, notifications = 0, frames = 0, rejected = 0;
};

class VehicleServer {
 public:
  /// Serves vehicle `v` of `sim` (which the server steps). Throws ama::dds::DdsError.
  VehicleServer(Simulation& sim, std::size_t v, ServeOptions options);
  /// Serves vehicles `vs` of `sim`, all in the one world the server steps.
  VehicleServer(Simulation& sim, std::vector<std::size_t> vs, ServeOptions options);
  ~VehicleServer();
  VehicleServer(const VehicleServer&) = delete;
  VehicleServer& operator=(const VehicleServer&) = delete;

  /// Runs until `stop` becomes true or the duration passes.
  ServeStats run(const std::atomic<bool>& stop);
  /// One physics step with its inputs and outputs (for callers that drive the loop themselves).
  void step();
  [[nodiscard]] const ServeStats& stats() const { return stats_; }

 private:
  struct Dds;
  Simulation& sim_;
  std::vector<std::size_t> vehicles_;
  std::vector<std::string> vehicle_ids_;
  ServeOptions options_;
  std::unique_ptr<Dds> dds_;
  ServeStats stats_;
  double next_state_ = 0.0;
  std::vector<std::uint64_t> notifications_;  ///< per vehicle: its notifications so far (their numbers)
  std::size_t next_consumption_ = 0;
};

}  // namespace ama::sim
