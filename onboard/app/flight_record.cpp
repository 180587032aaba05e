#include "flight_record.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "ama/common/controller_file.hpp"

namespace ama::onboard {
namespace {

double wall_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

/// The number N of DIR/flight-N.json or DIR/flight-N.jsonl, if `name` is one.
std::optional<unsigned long> record_number(const std::string& name) {
  if (name.rfind("flight-", 0) != 0) return std::nullopt;
  std::string rest = name.substr(7);
  for (const char* ext : {".jsonl", ".json"}) {
    const std::string e = ext;
    if (rest.size() > e.size() && rest.compare(rest.size() - e.size(), e.size(), e) == 0) {
      const std::string digits = rest.substr(0, rest.size() - e.size());
      if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
        return std::nullopt;
      return std::stoul(digits);
    }
  }
  return std::nullopt;
}

}  // namespace

FlightRecord::FlightRecord(const std::filesystem::path& dir, std::string vehicle_id)
    : dir_(dir), vehicle_id_(std::move(vehicle_id)) {
  std::error_code ec;
  unsigned long last = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (const auto n = record_number(e.path().filename().string())) last = std::max(last, *n);
  const auto latest = dir / "flight.json";
  if (std::filesystem::is_regular_file(std::filesystem::symlink_status(latest, ec))) {
    ++last;
    std::filesystem::rename(latest, dir / ("flight-" + std::to_string(last) + ".json"), ec);
  }
  const std::string n = std::to_string(last + 1);
  path_ = dir / ("flight-" + n + ".json");
  lines_path_ = dir / ("flight-" + n + ".jsonl");
  fd_ = ::open(lines_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    error_ = "cannot create " + lines_path_.string() + ": " + std::strerror(errno);
    return;
  }
  write_line(nlohmann::json{{"vehicle", vehicle_id_}, {"record", 1}}.dump());
  last_sync_ = wall_s();
}

FlightRecord::~FlightRecord() {
  if (fd_ >= 0) {
    (void)::fsync(fd_);
    ::close(fd_);
  }
}

void FlightRecord::write_line(const std::string& line) {
  if (fd_ < 0) return;
  const std::string l = line + "\n";
  std::size_t done = 0;
  while (done < l.size()) {
    const auto n = ::write(fd_, l.data() + done, l.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      error_ = "cannot append to " + lines_path_.string() + ": " + std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

void FlightRecord::append(const OnboardRuntime& runtime, double sync_period_s) {
  const auto& log = runtime.log();
  for (; log_cursor_ < log.size(); ++log_cursor_) write_line(nlohmann::json{{"log", to_json(log[log_cursor_])}}.dump());
  const auto& trajectory = runtime.trajectory();
  for (; trajectory_cursor_ < trajectory.size(); ++trajectory_cursor_)
    write_line(nlohmann::json{{"trajectory", to_json(trajectory[trajectory_cursor_])}}.dump());
  if (fd_ >= 0 && wall_s() - last_sync_ >= sync_period_s) {
    (void)::fdatasync(fd_);
    last_sync_ = wall_s();
  }
}

Result<bool> FlightRecord::finish(const OnboardRuntime& runtime) {
  append(runtime, 0.0);
  nlohmann::json j;
  j["vehicle"] = vehicle_id_;
  j["log"] = nlohmann::json::array();
  for (const auto& e : runtime.log()) j["log"].push_back(to_json(e));
  j["trajectory"] = nlohmann::json::array();
  for (const auto& s : runtime.trajectory()) j["trajectory"].push_back(to_json(s));
  if (auto w = write_file_atomic(path_, j.dump(1)); !w) return w;
  // flight.json: a link to the latest record, replaced atomically.
  const auto link = dir_ / "flight.json";
  const auto tmp = dir_ / "flight.json.link-tmp";
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  std::filesystem::create_symlink(path_.filename(), tmp, ec);
  if (!ec) std::filesystem::rename(tmp, link, ec);
  if (ec) return Failure{"flight.json not updated: " + ec.message()};
  return true;
}

}  // namespace ama::onboard
