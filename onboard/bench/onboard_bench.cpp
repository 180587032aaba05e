// ama_onboard_bench: enactor decision latency per event, update acceptance (validation) and
// hot-swap latency (the swap of an accepted update), controller and update load times (JSON,
// binary file, wire sample), for controllers of 10^3 .. 10^6 states. Prints medians of several
// runs, CPU beside wall, the peak memory of this process and of a process that only loads the
// binary controller file.
//
// Usage: ama_onboard_bench [--max-states N] [--runs R] [--no-json] [--files DIR]

#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/onboard/enactor.hpp"
#include "ama/onboard/update_manager.hpp"
#include "ama/wire/adapter.hpp"
#include "onboard_test_controllers.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace ama;
using namespace ama::onboard;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU time of this thread [s]: what the work costs, whatever else runs on the machine.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall = 0.0;  // [s]
  double cpu = 0.0;   // [s]
};

class Stopwatch {
 public:
  Stopwatch() : wall_(Clock::now()), cpu_(thread_cpu_s()) {}
  [[nodiscard]] Timing elapsed() const { return {seconds_since(wall_), thread_cpu_s() - cpu_}; }

 private:
  Clock::time_point wall_;
  double cpu_;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

int cells_for(std::size_t states) { return static_cast<int>((states - 2) / 2); }

// Events handled per second: post the event the module would report, let the enactor take it and
// choose the next action.
Timing enactor_ns_per_event(const ControllerPtr& c, int cells, int rounds) {
  std::vector<std::string> arrived;
  for (int i = 0; i < cells; ++i) arrived.push_back("arrived[" + std::to_string(i) + "]");
  Enactor e(c);
  (void)e.step();  // takeoff
  e.post_event("takeoff_done");
  (void)e.step();
  (void)e.step();  // go[1]
  int next = 1;
  const Stopwatch sw;
  for (int r = 0; r < rounds; ++r) {
    e.post_event(arrived[static_cast<std::size_t>(next)]);
    const auto taken = e.step();
    const auto issued = e.step();
    if (taken.kind != StepKind::event_taken || issued.kind != StepKind::action_issued) {
      std::fprintf(stderr, "enactor bench: unexpected step\n");
      std::exit(1);
    }
    next = (next + 1) % cells;
  }
  const Timing t = sw.elapsed();
  return {t.wall * 1e9 / rounds, t.cpu * 1e9 / rounds};
}

// The child process of load_in_child: loads one binary file, prints "wall cpu peak_mb".
int load_child(const char* path, const char* kind) {
  const Stopwatch sw;
  bool ok = false;
  std::string why;
  if (std::strcmp(kind, "controller") == 0) {
    auto c = load_controller_file(path);
    ok = c.ok();
    if (!ok) why = c.reason();
  } else if (std::strcmp(kind, "update") == 0) {
    auto u = load_update_file(path);
    ok = u.ok();
    if (!ok) why = u.reason();
  } else {
    ok = true;  // "none": the peak of the process itself
  }
  const Timing t = sw.elapsed();
  // VmHWM: the peak of this process image (ru_maxrss would include the forked parent's pages).
  double hwm_mb = peak_rss_mb();
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::strncmp(line, "VmHWM:", 6) == 0) hwm_mb = std::strtod(line + 6, nullptr) / 1024.0;
    std::fclose(f);
  }
  if (!ok) {
    std::fprintf(stderr, "load failed: %s\n", why.c_str());
    return 1;
  }
  std::printf("%.6f %.6f %.3f\n", t.wall, t.cpu, hwm_mb);
  return 0;
}

struct ChildLoad {
  double wall = 0.0;     // [s]
  double cpu = 0.0;      // [s]
  double peak_mb = 0.0;  // [MB] peak resident memory of the loading process
};

// Runs this program again as a fresh process that only loads `path` (so that its peak memory is
// the load's, not this benchmark's).
ChildLoad load_in_child(const std::string& path, const char* kind) {
  int fds[2];
  if (::pipe(fds) != 0) std::exit(1);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execl("/proc/self/exe", "ama_onboard_bench", "--load-child", path.c_str(), kind, static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  ::close(fds[1]);
  std::string out;
  char buf[256];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ChildLoad r;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
      std::sscanf(out.c_str(), "%lf %lf %lf", &r.wall, &r.cpu, &r.peak_mb) != 3) {
    std::fprintf(stderr, "bench: the loading process failed\n");
    std::exit(1);
  }
  return r;
}

void usage(FILE* to) {
  std::fprintf(to,
               "usage: ama_onboard_bench [--max-states N] [--runs R] [--no-json] [--files DIR]\n"
               "  Times the onboard core for controllers of 10^3 .. N states (default 10^6): one event round,\n"
               "  the acceptance of an update (validation), its hot-swap, and the loads of a controller and of\n"
               "  an update (about 4.5 times larger) from JSON, from the binary file and from a wire sample.\n"
               "  Prints the median of R runs (default 5; 3 at most for the JSON loads of 10^6 states), CPU\n"
               "  time beside wall time, this process's peak memory and the peak memory of a process that\n"
               "  only loads the binary controller (or update) file.\n"
               "  --no-json    skip the JSON loads (the slowest part, seconds at 10^6 states)\n"
               "  --files DIR  write the binary files (controller-N.bin, update-N.bin) in DIR and keep them\n"
               "  --load-child FILE controller|update\n"
               "               load one binary file and print wall [s], CPU [s] and peak memory [MB] (what\n"
               "               the benchmark runs itself as for the peak of a process that only loads)\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && !std::strcmp(argv[1], "--load-child")) return load_child(argv[2], argv[3]);
  std::size_t max_states = 1000000;
  int runs = 5;
  bool json = true;
  std::filesystem::path keep;  // --files DIR: write the binary files there and keep them
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    }
    if (a == "--no-json") {
      json = false;
      continue;
    }
    if (a == "--files" && i + 1 < argc) {
      keep = argv[++i];
      continue;
    }
    if ((a == "--max-states" || a == "--runs") && i + 1 < argc) {
      const char* v = argv[++i];
      char* end = nullptr;
      const unsigned long long n = std::strtoull(v, &end, 10);
      if (end == v || *end != '\0' || n == 0) {
        std::fprintf(stderr, "ama_onboard_bench: %s needs a positive number, not '%s'\n", a.c_str(), v);
        return 2;
      }
      if (a == "--max-states")
        max_states = n;
      else
        runs = static_cast<int>(std::min<unsigned long long>(n, 1000));
      continue;
    }
    std::fprintf(stderr, "ama_onboard_bench: unknown argument '%s'\n", a.c_str());
    usage(stderr);
    return 2;
  }
  const auto tmp = keep.empty()
                       ? std::filesystem::temp_directory_path() / ("ama_onboard_bench_" + std::to_string(::getpid()))
                       : keep;
  std::filesystem::create_directories(tmp);
  const ChildLoad baseline = load_in_child("-", "none");
  std::printf("ama_onboard_bench: medians of %d runs; a process that loads nothing peaks at %.1f MB\n", runs,
              baseline.peak_mb);
  std::printf("%9s %7s %9s %9s %9s %9s | %9s %9s %9s %9s %9s %7s | %9s %9s %9s %7s | %9s %7s\n", "states", "event",
              "accept", "swap", "swap", "C_u", "C json", "C bin", "C bin", "C wire", "C file", "C bin", "upd json",
              "upd bin", "upd wire", "upd bin", "upd file", "peak");
  std::printf("%9s %7s %9s %9s %9s %9s | %9s %9s %9s %9s %9s %7s | %9s %9s %9s %7s | %9s %7s\n", "", "cpu[ns]",
              "cpu[ms]", "cpu[ms]", "wall[ms]", "states", "cpu[ms]", "cpu[ms]", "wall[ms]", "cpu[ms]", "[MB]",
              "peak MB", "cpu[ms]", "cpu[ms]", "cpu[ms]", "peak MB", "[MB]", "[MB]");
  for (std::size_t states = 1000; states <= max_states; states *= 10) {
    const int cells = cells_for(states);
    auto old = std::make_shared<const Controller>(test::flying_patrol(cells, "Bench"));
    const ControllerUpdate update = test::patrol_update(*old, cells);

    std::vector<double> ev_cpu;
    for (int r = 0; r < runs; ++r) ev_cpu.push_back(enactor_ns_per_event(old, cells, 200000).cpu);

    std::vector<double> acc;
    std::vector<double> swap;
    std::vector<double> swap_cpu;
    for (int r = 0; r < runs; ++r) {
      Enactor e(old);
      (void)e.step();
      ControllerUpdate copy = update;  // decoded update, as received (not timed)
      UpdateManager m;
      const Stopwatch as;
      Acceptance a = m.accept(e, std::move(copy));
      acc.push_back(as.elapsed().cpu * 1e3);
      if (!a.update) {
        std::fprintf(stderr, "bench update rejected: %s\n", a.decision.reason.c_str());
        return 1;
      }
      const Stopwatch ss;
      const auto s = m.hot_swap(e, std::move(*a.update));
      const Timing t = ss.elapsed();
      swap.push_back(t.wall * 1e3);
      swap_cpu.push_back(t.cpu * 1e3);
      if (!s.accepted() || e.controller().name() != update.update_controller.name()) {
        std::fprintf(stderr, "bench hot-swap failed\n");
        return 1;
      }
    }

    // JSON documents, binary files, wire samples.
    const int load_runs = states >= 1000000 ? std::min(runs, 3) : runs;
    std::vector<double> load_c;
    std::vector<double> load_u;
    if (json) {
      const std::string c_json = controller_to_json(*old);
      const std::string u_json = update_to_json(update);
      for (int r = 0; r < load_runs; ++r) {
        const Stopwatch lc;
        const auto c = controller_from_json(c_json);
        load_c.push_back(lc.elapsed().cpu * 1e3);
        const Stopwatch lu;
        const auto u = update_from_json(u_json);
        load_u.push_back(lu.elapsed().cpu * 1e3);
        if (!c || !u || !(c.value().hash() == old->hash())) {
          std::fprintf(stderr, "bench load failed: %s %s\n", c ? "" : c.reason().c_str(), u ? "" : u.reason().c_str());
          return 1;
        }
      }
    }
    const auto c_path = (tmp / ("controller-" + std::to_string(states) + ".bin")).string();
    const auto u_path = (tmp / ("update-" + std::to_string(states) + ".bin")).string();
    if (!write_controller_binary(c_path, *old) || !write_update_binary(u_path, update)) {
      std::fprintf(stderr, "bench: cannot write the binary files in %s\n", tmp.c_str());
      return 1;
    }
    std::vector<double> bin_c;
    std::vector<double> bin_c_wall;
    std::vector<double> bin_u;
    std::vector<double> wire_c;
    std::vector<double> wire_u;
    for (int r = 0; r < runs; ++r) {
      const Stopwatch lc;
      const auto c = load_controller_file(c_path);
      const Timing t = lc.elapsed();
      bin_c.push_back(t.cpu * 1e3);
      bin_c_wall.push_back(t.wall * 1e3);
      const Stopwatch lu;
      const auto u = load_update_file(u_path);
      bin_u.push_back(lu.elapsed().cpu * 1e3);
      if (!c || !u || c.value().hash() != old->hash() || !(u.value() == update)) {
        std::fprintf(stderr, "bench binary load failed: %s %s\n", c ? "" : c.reason().c_str(),
                     u ? "" : u.reason().c_str());
        return 1;
      }
    }
    {
      const wire::OutgoingControllerPackage pc(*old, "bench", 1);
      const wire::OutgoingUpdatePackage pu(update, "bench", 2);
      for (int r = 0; r < runs; ++r) {
        const Stopwatch wc;
        const auto c = wire::from_wire(pc.message());
        wire_c.push_back(wc.elapsed().cpu * 1e3);
        const Stopwatch wu;
        const auto u = wire::from_wire(pu.message());
        wire_u.push_back(wu.elapsed().cpu * 1e3);
        if (!c || !u || c.value().controller.hash() != old->hash()) {
          std::fprintf(stderr, "bench wire decode failed: %s %s\n", c ? "" : c.reason().c_str(),
                       u ? "" : u.reason().c_str());
          return 1;
        }
      }
    }
    const ChildLoad child_c = load_in_child(c_path, "controller");
    const ChildLoad child_u = load_in_child(u_path, "update");
    const double c_mb = static_cast<double>(std::filesystem::file_size(c_path)) / 1048576.0;
    const double u_mb = static_cast<double>(std::filesystem::file_size(u_path)) / 1048576.0;
    auto med_or_dash = [&](const std::vector<double>& v) { return v.empty() ? -1.0 : median(v); };
    std::printf(
        "%9zu %7.0f %9.3f %9.4f %9.4f %9zu | %9.1f %9.1f %9.1f %9.1f %9.1f %7.1f | %9.1f %9.1f %9.1f %7.1f | %9.1f "
        "%7.0f\n",
        old->lts().num_states(), median(ev_cpu), median(acc), median(swap_cpu), median(swap),
        update.update_controller.lts().num_states(), med_or_dash(load_c), median(bin_c), median(bin_c_wall),
        median(wire_c), c_mb, child_c.peak_mb, med_or_dash(load_u), median(bin_u), median(wire_u), child_u.peak_mb,
        u_mb, peak_rss_mb());
    std::fflush(stdout);
  }
  if (keep.empty()) std::filesystem::remove_all(tmp);
  std::printf("cpu: this thread's CPU time; wall: elapsed time (includes other load on the machine); -1: not run.\n");
  std::printf("event: post one event, take it, choose and issue the next action (one round).\n");
  std::printf("accept: UpdateManager::accept (ids, hash, f total and into C_u, beginUpdate at every f(s)).\n");
  std::printf("swap: UpdateManager::hot_swap of the accepted update (pointer exchange, f(s), beginUpdate).\n");
  std::printf("json: controller_from_json / update_from_json of the document in memory.\n");
  std::printf("bin: load_controller_file / load_update_file of the binary file (read, checks, digest, hash).\n");
  std::printf("wire: wire::from_wire of the DDS sample (the decoded package, checks, hash).\n");
  std::printf("bin peak MB: peak resident memory of a fresh process that only loads the binary file.\n");
  std::printf("peak: this process's peak resident memory so far.\n");
  return 0;
}
