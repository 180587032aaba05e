#pragma once
// Progress and resource budgets for long work (composing, building processes, games).
//
// Long loops name what they build with an `Activity` and call `update(count)` as they go. After
// `Settings::first_report` seconds a line per `Settings::every` seconds goes to `Settings::out`
// ("building process 'P' (m.lts:3:1): 1,200,000 states, 410,000/s, 850 MB"), and when the
// process's resident memory passes `Settings::max_memory_bytes` the loop stops with
// `BudgetExceeded`, naming the work and the option that raises the budget. When memory runs out
// (`std::bad_alloc`), `failed_activity()` names what was being built.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>

namespace ama::progress {

struct Settings {
  std::ostream* out = nullptr;  ///< progress lines; nullptr: none
  std::chrono::milliseconds first_report{1000};
  std::chrono::milliseconds every{2000};
  std::size_t max_memory_bytes = 0;            ///< resident memory budget; 0: none
  std::string memory_option = "--max-memory";  ///< named in the budget message
};

/// Process-wide settings (read by every thread's activities).
void configure(const Settings& settings);
[[nodiscard]] const Settings& settings();

/// Resident memory of this process in bytes (0 when unknown).
[[nodiscard]] std::size_t resident_bytes();
/// Physical memory of the machine, or the cgroup's memory limit when lower (0 when unknown).
[[nodiscard]] std::size_t available_memory_bytes();
/// The default memory budget: 3/4 of available_memory_bytes() (0, i.e. none, when unknown).
[[nodiscard]] std::size_t default_memory_budget();

/// "1,234,567".
[[nodiscard]] std::string grouped(std::uint64_t n);

class BudgetExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One piece of long work on this thread; activities nest (the innermost is reported).
class Activity {
 public:
  explicit Activity(std::string what, const char* unit = "states");
  ~Activity();
  Activity(const Activity&) = delete;
  Activity& operator=(const Activity&) = delete;

  /// The amount built so far; cheap (the clock is read once every 4096 calls).
  void update(std::uint64_t count) {
    count_ = count;
    if ((++calls_ & 4095u) == 0) poll();
  }
  [[nodiscard]] std::string describe() const;

 private:
  void poll();
  std::string what_;
  const char* unit_;
  std::uint64_t count_ = 0;
  std::uint64_t calls_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point next_report_;
  Activity* outer_;
  int uncaught_;
};

/// The innermost activity that an exception left most recently on this thread (with its count
/// then), or the innermost running one; empty when none.
[[nodiscard]] std::string failed_activity();

}  // namespace ama::progress
