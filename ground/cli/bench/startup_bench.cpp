// ama_startup_bench: how long ama-ground takes as a whole process for the commands that should
// answer at once (--help, check and synth of a small model): wall and CPU time (median of --runs
// runs, after one run not counted; the runs take the cases in turn), peak memory and the number of
// shared libraries it loads. With --ground PATH (repeatable) it times other ama-ground binaries
// side by side (e.g. an older build).
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Sample {
  double wall = 0.0;  ///< [s]
  double cpu = 0.0;   ///< [s] user + system
  long peak_kib = 0;  ///< maximum resident set
  int status = -1;
};

double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

/// Runs argv with stdin from /dev/null and its output to `out` (a file descriptor, or /dev/null
/// when negative); extra_env ("NAME=VALUE") is added to the environment.
Sample run(const std::vector<std::string>& argv, int out = -1, const std::string& extra_env = "") {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return {};
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(out >= 0 ? out : null, 1);
    ::dup2(null, 2);
    if (!extra_env.empty()) ::putenv(const_cast<char*>(extra_env.c_str()));
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  Sample s;
  s.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.cpu = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  s.peak_kib = usage.ru_maxrss;
  s.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return s;
}

/// The shared libraries the dynamic loader maps for `binary` (as ldd counts them).
int libraries(const std::string& binary) {
  const fs::path listing = fs::temp_directory_path() / ("ama_startup_bench_" + std::to_string(::getpid()));
  const int fd = ::open(listing.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return -1;
  run({binary, "--help"}, fd, "LD_TRACE_LOADED_OBJECTS=1");
  ::close(fd);
  std::ifstream in(listing);
  int n = 0;
  for (std::string line; std::getline(in, line);)
    n += line.find("=>") != std::string::npos || line.find("ld-linux") != std::string::npos;
  fs::remove(listing);
  return n;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

void usage(std::ostream& out) {
  out << "usage: ama_startup_bench [--runs N] [--ground PATH]... [--model FILE.lts]\n"
         "  Times ama-ground as whole processes: --help, `check MODEL` and `synth MODEL` (default model\n"
         "  ../shared/corpus/mtsa/gr1/realizable/GR1Test45.lts beside the checkout). Prints per command the\n"
         "  median wall and CPU (user + system) time of N runs (default 20; one more run first, not\n"
         "  counted; the runs take the cases in turn), the largest peak resident memory and the shared\n"
         "  libraries loaded.\n"
         "  --ground PATH: the ama-ground to time (repeatable, side by side; default the one beside this\n"
         "  program). The machine's load average is printed: wall time includes waiting for a CPU.\n";
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  std::vector<std::string> grounds;
  std::string model = fs::path(AMA_SHARED_DIR "/corpus/mtsa/gr1/realizable/GR1Test45.lts").lexically_normal().string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--runs" && has_value) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || n < 1 || n > 100000) {
        std::cerr << "ama_startup_bench: --runs takes a whole number from 1 to 100000\n";
        return 2;
      }
      runs = static_cast<int>(n);
    } else if (a == "--ground" && has_value) {
      grounds.emplace_back(argv[++i]);
    } else if (a == "--model" && has_value) {
      model = argv[++i];
    } else {
      std::cerr << "ama_startup_bench: unknown or incomplete argument '" << a << "'\n";
      usage(std::cerr);
      return 2;
    }
  }
  if (grounds.empty()) grounds.push_back((fs::read_symlink("/proc/self/exe").parent_path() / "ama-ground").string());
  for (const auto& g : grounds)
    if (::access(g.c_str(), X_OK) != 0) {
      std::cerr << "ama_startup_bench: " << g << " is not an executable (build ama-ground, or give --ground PATH)\n";
      return 1;
    }
  if (!fs::exists(model)) {
    std::cerr << "ama_startup_bench: model " << model << " not found (--model FILE.lts)\n";
    return 1;
  }
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands{
      {"--help", {"--help"}}, {"check", {"check", model}}, {"synth", {"synth", model}}};
  std::printf("load average before: %s; %d runs each (median); model %s\n", load_average().c_str(), runs,
              model.c_str());
  std::printf("%-44s %-8s %6s %12s %12s %14s\n", "ama-ground", "command", "libs", "wall [ms]", "cpu [ms]",
              "peak RSS [MiB]");
  // One case: a binary and a command. The runs go round the cases in turn, so that a change of the
  // machine's load during the benchmark falls on every case alike.
  struct Case {
    std::string ground, name;
    std::vector<std::string> command;
    std::vector<double> wall, cpu;
    long peak = 0;
    int status = 0;
  };
  std::vector<Case> cases;
  for (const auto& g : grounds)
    for (const auto& [name, args] : commands) {
      Case c{g, name, {g}, {}, {}, 0, 0};
      c.command.insert(c.command.end(), args.begin(), args.end());
      c.status = run(c.command).status;  // warm-up: the page cache holds the binary and the libraries
      cases.push_back(std::move(c));
    }
  for (int r = 0; r < runs; ++r)
    for (auto& c : cases) {
      if (c.status != 0) continue;
      const Sample s = run(c.command);
      c.status = s.status;
      c.wall.push_back(s.wall);
      c.cpu.push_back(s.cpu);
      c.peak = std::max(c.peak, s.peak_kib);
    }
  int failed = 0;
  for (const auto& c : cases) {
    if (c.status != 0) {
      std::fprintf(stderr, "ama_startup_bench: %s %s exited with %d\n", c.ground.c_str(), c.name.c_str(), c.status);
      ++failed;
      continue;
    }
    std::printf("%-44s %-8s %6d %12.1f %12.1f %14.1f\n", c.ground.c_str(), c.name.c_str(), libraries(c.ground),
                1e3 * median(c.wall), 1e3 * median(c.cpu), static_cast<double>(c.peak) / 1024.0);
  }
  std::printf("load average after: %s\n", load_average().c_str());
  return failed == 0 ? 0 : 1;
}
