#pragma once
/// The flight record as the flight goes: DIR/flight-N.jsonl gets one JSON line per log entry and
/// trajectory sample the moment the runtime records it (a killed run keeps everything up to its
/// last line); at a clean exit the whole record is also written as DIR/flight-N.json and the link
/// DIR/flight.json points at it.
///
/// Lines: {"vehicle": ID, "record": 1} first, then {"log": ENTRY} or {"trajectory": SAMPLE}
/// (the forms of to_json(LogEntry) and to_json(TrajectorySample)).

#include <cstddef>
#include <filesystem>
#include <string>

#include "ama/common/result.hpp"
#include "ama/onboard/onboard_runtime.hpp"

namespace ama::onboard {

class FlightRecord {
 public:
  /// Opens DIR/flight-N.jsonl for the run, N one above every record already in `dir` (a
  /// flight.json that is a file, from an older onboard, becomes a numbered record first).
  FlightRecord(const std::filesystem::path& dir, std::string vehicle_id);
  ~FlightRecord();
  FlightRecord(const FlightRecord&) = delete;
  FlightRecord& operator=(const FlightRecord&) = delete;

  /// Appends what the runtime recorded since the last call; flushed to the file at once, synced to
  /// the disk at most once per `sync_period_s` of wall time.
  void append(const OnboardRuntime& runtime, double sync_period_s = 1.0);
  /// Writes the whole record as DIR/flight-N.json and points DIR/flight.json at it.
  [[nodiscard]] Result<bool> finish(const OnboardRuntime& runtime);

  [[nodiscard]] const std::filesystem::path& lines_path() const { return lines_path_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Why the line file could not be opened or written, if so (the flight goes on).
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  void write_line(const std::string& line);

  std::filesystem::path dir_;
  std::string vehicle_id_;
  std::filesystem::path path_;        ///< flight-N.json
  std::filesystem::path lines_path_;  ///< flight-N.jsonl
  int fd_ = -1;
  std::size_t log_cursor_ = 0;
  std::size_t trajectory_cursor_ = 0;
  double last_sync_ = 0.0;
  std::string error_;
};

}  // namespace ama::onboard
