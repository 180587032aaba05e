// Synthesis benchmark: patrol grids (a), patrol grids with a moving obstacle (b), and the DCS
// families of MTSA (c) at growing N = K. Each instance runs in its own process (so peak RSS is its
// own), with a CPU-time limit (default 60 s) and an 8 GB address-space limit.
// Prints, per instance: game size, build/solve/extract times (median of runs), states per second,
// controller size, peak RSS.
// (u) is the user's path: the grids of (b) written as FSP models (test::obstacle_grid_fsp) and
// `ama-ground synth` timed as a whole process (start-up, reading, composing, synthesis,
// verification), as an operator runs it; (c) also times each instance that way.
// Usage: ama_synthesis_bench --help
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "ama/synthesis/synthesise.hpp"
#include "spec_helpers.hpp"
#ifdef AMA_BENCH_WITH_MODELS
#include "ama/lts/model.hpp"
#include "ama/synthesis/model_spec.hpp"
#endif

namespace {

using namespace ama::synthesis;
using Clock = std::chrono::steady_clock;

/// CPU time of this process [s]: less sensitive than wall time to other load on the machine.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

/// Current and peak resident set size [MB] from /proc/self/status.
double rss_mb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::strlen(key)) / 1024.0;
  return 0;
}

struct Figures {
  std::size_t game_states = 0, game_transitions = 0, controller_states = 0, rounds = 0, iterations = 0;
  bool realizable = false, verified = false;
  double plant_mb = 0;
  double plant_s = 0, build_s = 0, solve_s = 0, extract_s = 0, game_mb = 0, peak_mb = 0, cpu_s = 0;
};

void run_instance(const char* family, int cells, int runs, bool check) {
  std::vector<double> plant, build, solve, extract, cpu;
  Figures f;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    const test::GridLayout grid(cells);
    GameSpec spec = family[0] == 'a' ? test::patrol_grid(grid) : test::obstacle_grid(grid);
    const auto t1 = Clock::now();
    f.plant_mb = static_cast<double>(spec.plant.memory_bytes()) / (1024.0 * 1024.0);
    SynthesisOptions options;
    options.verify = false;
    const double c0 = cpu_seconds();
    auto out = synthesise(spec, options);
    cpu.push_back(cpu_seconds() - c0);
    if (check && r == 0 && out.ok() && out.value().controller) {
      f.verified = verify(spec, *out.value().controller).ok();
    }
    if (!out.ok()) {
      std::printf("%s %d: error: %s\n", family, cells, out.reason().c_str());
      return;
    }
    const auto& o = out.value();
    plant.push_back(std::chrono::duration<double>(t1 - t0).count());
    build.push_back(o.build_seconds);
    solve.push_back(o.solve_seconds);
    extract.push_back(o.extract_seconds);
    f.game_states = o.game_states;
    f.game_transitions = o.game_transitions;
    f.controller_states = o.controller_states;
    f.rounds = o.solver_rounds;
    f.iterations = o.solver_iterations;
    f.realizable = o.realizable;
    f.game_mb = static_cast<double>(o.game_bytes) / (1024.0 * 1024.0);
  }
  f.plant_s = median(plant);
  f.build_s = median(build);
  f.solve_s = median(solve);
  f.extract_s = median(extract);
  f.cpu_s = median(cpu);
  const double synth = f.build_s + f.solve_s + f.extract_s;
  std::printf(
      "%-2s %6d cells | game %9zu states %10zu moves (%7.1f MB) | %-10s ctrl %8zu states | "
      "plant %8.4f s  build %8.4f s  solve %8.4f s  extract %8.4f s  synth %8.4f s (cpu %8.4f s) | "
      "%6.2f Mstates/cpu-s | peak RSS %7.1f MB (plant %6.1f MB) | rounds %zu, inner iterations %zu%s\n",
      family, cells, f.game_states, f.game_transitions, f.game_mb, f.realizable ? "realizable" : "UNREAL",
      f.controller_states, f.plant_s, f.build_s, f.solve_s, f.extract_s, synth, f.cpu_s,
      f.cpu_s > 0 ? static_cast<double>(f.game_states) / f.cpu_s / 1e6 : 0.0, rss_mb("VmHWM:"), f.plant_mb, f.rounds,
      f.iterations, check ? (f.verified ? "  verified" : "  NOT VERIFIED") : "");
  std::fflush(stdout);
}

/// Runs `body` in a child process with a CPU-time limit [s] and an 8 GB address-space limit.
/// Returns false when the child did not finish normally (timeout, out of memory, crash).
template <class F>
bool isolated(int timeout_s, const std::string& label, F body) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    rlimit as{8ULL << 30, 8ULL << 30};
    setrlimit(RLIMIT_AS, &as);
    // The limit is CPU time (the machine may be shared); wall time gets a generous backstop.
    rlimit cpu{static_cast<rlim_t>(timeout_s), static_cast<rlim_t>(timeout_s) + 5};
    setrlimit(RLIMIT_CPU, &cpu);
    alarm(static_cast<unsigned>(timeout_s) * 20);
    body();
    std::fflush(stdout);
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
  if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGXCPU || WTERMSIG(status) == SIGALRM))
    std::printf("%s: not solved within %d s of CPU time\n", label.c_str(), timeout_s);
  else
    std::printf("%s: failed (status %d; out of memory or error)\n", label.c_str(), status);
  return false;
}

/// A whole `ama-ground` process: wall and CPU time (user + system), peak RSS and what it printed.
struct ProcessRun {
  double wall = 0, cpu = 0, peak_mb = 0;
  int status = -1;
  std::string output;
};

double tv_seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

/// Runs argv with the limits of isolated() (8 GB of address space, `timeout_s` of CPU time).
ProcessRun run_process(const std::vector<std::string>& argv, int timeout_s) {
  const std::string out_path =
      (std::filesystem::temp_directory_path() / ("ama_synthesis_bench_" + std::to_string(::getpid()))).string();
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(stdout);
  const auto start = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    rlimit as{8ULL << 30, 8ULL << 30};
    setrlimit(RLIMIT_AS, &as);
    rlimit cpu{static_cast<rlim_t>(timeout_s), static_cast<rlim_t>(timeout_s) + 5};
    setrlimit(RLIMIT_CPU, &cpu);
    const int null = ::open("/dev/null", O_RDWR);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(null, 0);
    ::dup2(out, 1);
    ::dup2(null, 2);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ProcessRun r;
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  r.wall = std::chrono::duration<double>(Clock::now() - start).count();
  r.cpu = tv_seconds(usage.ru_utime) + tv_seconds(usage.ru_stime);
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  std::filesystem::remove(out_path);
  return r;
}

/// `ama-ground synth FILE --quiet [--no-verify] [--controller NAME]`, median of `runs` runs;
/// prints one line with the answer, the game size and the figures.
void time_synth_process(const std::string& ground, const std::string& label, const std::string& file,
                        const std::string& controller, bool verify, int runs, int timeout_s,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{ground, "synth", file, "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (!controller.empty()) argv.insert(argv.end(), {"--controller", controller});
  if (!verify) argv.push_back("--no-verify");
  std::vector<double> wall, cpu;
  double peak = 0;
  ProcessRun last;
  for (int r = 0; r < runs; ++r) {
    last = run_process(argv, timeout_s);
    if (last.status != 0) break;
    wall.push_back(last.wall);
    cpu.push_back(last.cpu);
    peak = std::max(peak, last.peak_mb);
  }
  if (last.status != 0) {
    std::printf("%s | ama-ground synth%s: %s (exit %d, %.1f s of CPU)\n", label.c_str(), verify ? "" : " --no-verify",
                last.status < 0 ? "killed (CPU or memory limit)" : "failed", last.status, last.cpu);
    return;
  }
  std::smatch game;
  const std::string answer = last.output.find("unrealizable") != std::string::npos ? "unrealizable"
                             : last.output.find("realizable") != std::string::npos ? "realizable"
                                                                                   : "?";
  std::string game_states = "?";
  if (std::regex_search(last.output, game, std::regex("game: ([0-9]+) states"))) game_states = game[1];
  std::printf("%s | ama-ground synth%-12s | %-12s game %9s states | wall %8.3f s  cpu %8.3f s | peak RSS %7.1f MB\n",
              label.c_str(), verify ? " (verified)" : " --no-verify", answer.c_str(), game_states.c_str(), median(wall),
              median(cpu), peak);
  std::fflush(stdout);
}

#ifdef AMA_BENCH_WITH_MODELS
/// The text of DCS family `family` at parameters n, k, from the corpus's 2-2 instance.
std::string dcs_instance(const std::string& dir, const std::string& family, int n, int k) {
  std::ifstream in(dir + "/" + family + "-2-2.fsp");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text = std::regex_replace(text, std::regex("const N = [0-9]+"), "const N = " + std::to_string(n));
  text = std::regex_replace(text, std::regex("const K = [0-9]+"), "const K = " + std::to_string(k));
  if (family == "DP") {
    std::string take, release;
    for (int p = 0; p < n; ++p)
      for (int f : {p, (p + 1) % n}) {
        const std::string idx = "[" + std::to_string(p) + "][" + std::to_string(f) + "]";
        take += (take.empty() ? "take" : ", take") + idx;
        release += (release.empty() ? "release" : ", release") + idx;
      }
    text = std::regex_replace(text, std::regex("set Take = \\{[^}]*\\}"), "set Take = {" + take + "}");
    text = std::regex_replace(text, std::regex("set Release = \\{[^}]*\\}"), "set Release = {" + release + "}");
  }
  return text;
}

void run_dcs(const std::string& dir, const std::string& family, int n, int k, int runs) {
  std::vector<double> compose, build, solve, extract, cpu;
  std::size_t plant_states = 0;
  SynthesisOutcome last;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    auto model = ama::lts::compile_model_text(dcs_instance(dir, family, n, k), family);
    if (!model.ok()) {
      std::printf("c  %s-%d-%d: model error\n", family.c_str(), n, k);
      std::exit(3);
    }
    auto spec = game_spec_from_model(model, "DirectedController");
    if (!spec.ok()) {
      std::printf("c  %s-%d-%d: %s\n", family.c_str(), n, k, spec.reason().c_str());
      std::exit(3);
    }
    compose.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    plant_states = spec.value().plant.num_states();
    SynthesisOptions options;
    options.verify = false;
    const double c0 = cpu_seconds();
    auto out = synthesise(spec.value(), options);
    cpu.push_back(cpu_seconds() - c0);
    if (!out.ok()) {
      std::printf("c  %s-%d-%d: %s\n", family.c_str(), n, k, out.reason().c_str());
      std::exit(3);
    }
    last = std::move(out.value());
    build.push_back(last.build_seconds);
    solve.push_back(last.solve_seconds);
    extract.push_back(last.extract_seconds);
  }
  const double c = median(cpu);
  std::printf(
      "c  %s-%d-%d | plant %9zu states (compose %8.4f s) | game %9zu states %10zu moves | %-12s ctrl %8zu states | "
      "build %8.4f s  solve %8.4f s  extract %8.4f s (cpu %8.4f s) | %6.2f Mstates/cpu-s | peak RSS "
      "%7.1f MB\n",
      family.c_str(), n, k, plant_states, median(compose), last.game_states, last.game_transitions,
      last.realizable ? "realizable" : "unrealizable", last.controller_states, median(build), median(solve),
      median(extract), c, c > 0 ? static_cast<double>(last.game_states) / c / 1e6 : 0.0, rss_mb("VmHWM:"));
}

/// (g) The grid N, K = 1..max of one family, synthesised on the fly as whole `ama-ground synth`
/// processes (the instance's own CPU and memory limits). A row stops at its first instance not
/// solved, and the next row only runs the K below it (an instance larger in N and K than one not
/// solved is counted as not solved, without running it).
int run_grid(const std::string& ground, const std::string& dir, const std::string& family, int max_n, int timeout_s) {
  const auto tmp = std::filesystem::temp_directory_path();
  int solved = 0, largest_diagonal = 0, k_limit = max_n, over_classes = 0;
  double cpu_total = 0, peak = 0;
  std::string matrix;
  for (int n = 1; n <= max_n; ++n) {
    std::string row;
    int k = 1;
    for (; k <= k_limit; ++k) {
      const std::string file =
          (tmp / ("ama_grid_" + family + "_" + std::to_string(n) + "_" + std::to_string(k) + ".lts")).string();
      std::ofstream(file) << dcs_instance(dir, family, n, k);
      const ProcessRun r =
          run_process({ground, "synth", file, "--quiet", "--no-verify", "--controller", "DirectedController",
                       "--strategy", "on-the-fly", "--max-controller", "1000000"},
                      timeout_s);
      std::filesystem::remove(file);
      std::smatch m;
      std::string states = "?", expanded = "?";
      if (std::regex_search(r.output, m, std::regex("([0-9]+) states reached, ([0-9]+) expanded"))) {
        states = m[1];
        expanded = m[2];
      }
      // The controller: built on the parts' own states, or over the classes of symmetric states only
      // (past --max-controller: a million states here, the controllers of docs/performance.md (f)).
      std::string controller = "-";
      if (std::regex_search(r.output, m, std::regex("\n  controller: ([0-9]+) states"))) {
        controller = m[1];
      } else if (std::regex_search(r.output, m, std::regex("the controller over them: ([0-9]+) states"))) {
        controller = std::string(m[1]) + " (classes)";
        ++over_classes;
      }
      const bool ok = r.status == 0 && r.output.find("realizable") != std::string::npos;
      std::printf(
          "g  %s-%d-%d | %-12s | game %9s states reached, %9s expanded | ctrl %18s | wall %8.3f s  cpu %8.3f s | "
          "peak RSS %7.1f MB\n",
          family.c_str(), n, k,
          !ok                                                  ? (r.status < 0 ? "limit" : "failed")
          : r.output.find("unrealizable") != std::string::npos ? "unrealizable"
                                                               : "realizable",
          states.c_str(), expanded.c_str(), controller.c_str(), r.wall, r.cpu, r.peak_mb);
      std::fflush(stdout);
      if (!ok) break;
      ++solved;
      cpu_total += r.cpu;
      peak = std::max(peak, r.peak_mb);
      if (n == k) largest_diagonal = n;
      row += '#';
    }
    k_limit = k - 1;
    matrix += "g  " + family + " N=" + (n < 10 ? " " : "") + std::to_string(n) + " " + row +
              std::string(static_cast<std::size_t>(max_n) - row.size(), '.') + "\n";
  }
  std::printf("%s", matrix.c_str());
  std::printf(
      "g  %s: %d of %d instances solved within %d s of CPU and 8 GB (%d with the controller over the classes of "
      "symmetric states only); largest N = K solved: %d; CPU of the solved %.1f s, largest peak RSS %.1f MB\n",
      family.c_str(), solved, max_n * max_n, timeout_s, over_classes, largest_diagonal, cpu_total, peak);
  std::fflush(stdout);
  return solved;
}
#endif

void usage(std::FILE* out, const char* self) {
  std::fprintf(out,
               "usage: %s [--runs N] [--max-cells N] [--only a|b|u|c|g] [--verify] [--dcs DIR] [--timeout S]\n"
               "          [--ground PATH] [--write-fsp CELLS] [--write-dcs FAMILY N K] [--grid-max N]\n"
               "          [--family F]\n"
               "  Synthesis benchmark (docs/performance.md). Sections: (a) patrol grids, (b) grids with a moving\n"
               "  obstacle (plant built directly), (u) the same games as FSP models through `ama-ground synth` as\n"
               "  whole processes, with and without verification, (c) the DCS families from DIR (the corpus's\n"
               "  -2-2 files), in process and as whole processes. Every figure is the median of --runs runs\n"
               "  (default 5; 3 for the large grids); each instance runs in its own process with --timeout\n"
               "  seconds of CPU (default 60) and 8 GB of address space. --ground: the ama-ground to time\n"
               "  (default the one beside this binary). --write-fsp CELLS prints the FSP model of (u) and exits;\n"
               "  --write-dcs FAMILY N K prints that DCS instance (needs --dcs) and exits. (g): the grid N, K =\n"
               "  1..--grid-max (default 15) of each family (or --family F), synthesised on the fly as whole\n"
               "  processes, once each (no median: the grid is about which instances are solved); a row stops\n"
               "  at its first instance not solved and the next row runs only the K below it. Each builds its\n"
               "  controller on the parts' own states up to a million states (--max-controller 1000000), past\n"
               "  that over the classes of symmetric states only (counted apart in the summary).\n",
               self);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5, max_cells = 10000, timeout_s = 60;
  bool check = false;
  std::string only, dcs_dir, family_only;
  int grid_max = 15;
  std::vector<std::string> write_dcs;
  std::string ground = (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "ama-ground").string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--max-cells" && i + 1 < argc)
      max_cells = std::atoi(argv[++i]);
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--dcs" && i + 1 < argc)
      dcs_dir = argv[++i];
    else if (a == "--timeout" && i + 1 < argc)
      timeout_s = std::atoi(argv[++i]);
    else if (a == "--ground" && i + 1 < argc)
      ground = argv[++i];
    else if (a == "--verify")
      check = true;
    else if (a == "--grid-max" && i + 1 < argc)
      grid_max = std::clamp(std::atoi(argv[++i]), 1, 60);
    else if (a == "--family" && i + 1 < argc)
      family_only = argv[++i];
    else if (a == "--write-dcs" && i + 3 < argc)
      write_dcs = {argv[i + 1], argv[i + 2], argv[i + 3]}, i += 3;
    else if (a == "--write-fsp" && i + 1 < argc) {
      std::fputs(test::obstacle_grid_fsp(test::GridLayout(std::atoi(argv[++i]))).c_str(), stdout);
      return 0;
    } else if (a == "--help" || a == "-h") {
      usage(stdout, argv[0]);
      return 0;
    } else {
      usage(stderr, argv[0]);
      return 2;
    }
  }
  if (!write_dcs.empty()) {
#ifdef AMA_BENCH_WITH_MODELS
    if (dcs_dir.empty()) {
      std::fprintf(stderr, "--write-dcs needs --dcs DIR\n");
      return 2;
    }
    std::fputs(
        dcs_instance(dcs_dir, write_dcs[0], std::atoi(write_dcs[1].c_str()), std::atoi(write_dcs[2].c_str())).c_str(),
        stdout);
    return 0;
#else
    std::fprintf(stderr, "built without the model library\n");
    return 2;
#endif
  }
  std::printf("median of %d runs; each instance in its own process (peak RSS is its own); load average %s\n", runs,
              load_average().c_str());
  const std::vector<int> sizes{48, 163, 1251, 1834, 10000};
  auto runs_for = [&](int cells) { return cells >= 1251 ? std::max(1, std::min(runs, 3)) : runs; };
  if (only.empty() || only == "a")
    for (int n : sizes)
      if (n <= max_cells)
        isolated(timeout_s * runs, "a " + std::to_string(n), [&] { run_instance("a", n, runs, check); });
  // (b) at 10,000 cells would need ~2e8 game states (about 10^9 moves); not attempted.
  if (only.empty() || only == "b")
    for (int n : sizes)
      if (n <= std::min(max_cells, 1834)) {
        const int r = runs_for(n);
        isolated(timeout_s * r, "b " + std::to_string(n), [&] { run_instance("b", n, r, check); });
      }
  if (only.empty() || only == "u") {
    if (::access(ground.c_str(), X_OK) != 0) {
      std::printf("u: %s is not an executable (build ama-ground, or give --ground PATH)\n", ground.c_str());
      return 2;
    }
    const auto dir = std::filesystem::temp_directory_path();
    for (int n : sizes)
      if (n <= std::min(max_cells, 1834)) {
        const std::string file = (dir / ("ama_obstacle_" + std::to_string(n) + ".lts")).string();
        std::ofstream(file) << test::obstacle_grid_fsp(test::GridLayout(n));
        char label[32];
        std::snprintf(label, sizeof label, "u  %6d cells", n);
        time_synth_process(ground, label, file, "", false, runs_for(n), timeout_s);
        time_synth_process(ground, label, file, "", true, runs_for(n), timeout_s * 2);
        std::filesystem::remove(file);
      }
  }
#ifdef AMA_BENCH_WITH_MODELS
  if ((only.empty() || only == "c") && !dcs_dir.empty()) {
    const auto dir = std::filesystem::temp_directory_path();
    for (const std::string family : {"AT", "BW", "CM", "DP", "TA", "TL"}) {
      int largest = 0;
      for (int n = 1; n <= 15; ++n) {
        const std::string label = "c  " + family + "-" + std::to_string(n) + "-" + std::to_string(n);
        const bool ok = isolated(timeout_s * runs, label, [&] { run_dcs(dcs_dir, family, n, n, runs); });
        if (!ok) break;
        largest = n;
        if (::access(ground.c_str(), X_OK) == 0) {
          const std::string file = (dir / ("ama_" + family + "_" + std::to_string(n) + ".lts")).string();
          std::ofstream(file) << dcs_instance(dcs_dir, family, n, n);
          time_synth_process(ground, label, file, "DirectedController", false, runs, timeout_s,
                             {"--strategy", "monolithic"});
          std::filesystem::remove(file);
        }
      }
      std::printf("c  %s: largest N = K solved within %d s of CPU and 8 GB: %d\n", family.c_str(), timeout_s, largest);
    }
  }
  if (only == "g" && !dcs_dir.empty()) {
    int total = 0, count = 0;
    for (const std::string family : {"AT", "BW", "CM", "DP", "TA", "TL"}) {
      if (!family_only.empty() && family != family_only) continue;
      total += run_grid(ground, dcs_dir, family, grid_max, timeout_s);
      count += grid_max * grid_max;
    }
    std::printf("g  all: %d of %d instances solved\n", total, count);
  }
#else
  if (only == "c" || only == "g")
    std::printf("%s: built without the model library; DCS families not available\n", only.c_str());
#endif
  return 0;
}
