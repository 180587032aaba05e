#include "ama/common/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <ostream>
#include <sstream>

namespace ama::progress {
namespace {

Settings g_settings;
std::mutex g_out_mutex;
thread_local Activity* t_innermost = nullptr;
thread_local std::string t_failed;

std::string megabytes(std::size_t bytes) { return grouped(bytes / (1024 * 1024)) + " MB"; }

std::size_t cgroup_limit() {
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(path);
    std::string text;
    if (in >> text && !text.empty() && text != "max") {
      try {
        return static_cast<std::size_t>(std::stoull(text));
      } catch (const std::exception&) {
      }
    }
  }
  return 0;
}

}  // namespace

void configure(const Settings& settings) { g_settings = settings; }
const Settings& settings() { return g_settings; }

std::size_t resident_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (n != 2) return 0;
  return static_cast<std::size_t>(resident) * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

std::size_t available_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  std::size_t physical = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
  const std::size_t cg = cgroup_limit();
  if (cg > 0 && (physical == 0 || cg < physical)) physical = cg;
  return physical;
}

std::size_t default_memory_budget() { return available_memory_bytes() / 4 * 3; }

std::string grouped(std::uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

Activity::Activity(std::string what, const char* unit)
    : what_(std::move(what)),
      unit_(unit),
      start_(std::chrono::steady_clock::now()),
      next_report_(start_ + g_settings.first_report),
      outer_(t_innermost),
      uncaught_(std::uncaught_exceptions()) {
  t_innermost = this;
  t_failed.clear();  // new work: what failed before was handled
}

Activity::~Activity() {
  // Left by an exception: remember the innermost one (the first to unwind) for the report.
  if (std::uncaught_exceptions() > uncaught_ && t_failed.empty()) t_failed = describe();
  t_innermost = outer_;
}

std::string Activity::describe() const { return what_ + " (" + grouped(count_) + " " + unit_ + " so far)"; }

void Activity::poll() {
  const auto now = std::chrono::steady_clock::now();
  const std::size_t budget = g_settings.max_memory_bytes;
  std::size_t rss = 0;
  if (budget > 0) {
    rss = resident_bytes();
    if (rss > budget)
      throw BudgetExceeded("memory budget of " + megabytes(budget) + " exceeded while " + what_ + " (" +
                           grouped(count_) + " " + unit_ + ", " + megabytes(rss) + " resident); raise it with " +
                           g_settings.memory_option + " MB");
  }
  if (!g_settings.out || now < next_report_) return;
  next_report_ = now + g_settings.every;
  if (rss == 0) rss = resident_bytes();
  const double seconds = std::chrono::duration<double>(now - start_).count();
  std::ostringstream line;
  line << "  ... " << what_ << ": " << grouped(count_) << " " << unit_ << ", "
       << grouped(static_cast<std::uint64_t>(static_cast<double>(count_) / (seconds > 0 ? seconds : 1))) << "/s, "
       << megabytes(rss) << ", " << static_cast<int>(seconds) << " s\n";
  std::lock_guard<std::mutex> lock(g_out_mutex);
  *g_settings.out << line.str() << std::flush;
}

std::string failed_activity() {
  if (!t_failed.empty()) return t_failed;
  return t_innermost ? t_innermost->describe() : std::string();
}

}  // namespace ama::progress
