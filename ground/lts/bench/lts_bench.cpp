// Composition benchmark on the directed-synthesis families (dcs/): writes larger instances by
// changing the `const N` / `const K` lines at the top of the corpus files, composes `Plant`,
// and prints states/s, bytes per transition and peak memory (median of several runs).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "ama/lts/model.hpp"

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string with_sizes(std::string text, int n, int k) {
  text = std::regex_replace(text, std::regex(R"(const\s+N\s*=\s*\d+)"), "const N = " + std::to_string(n),
                            std::regex_constants::format_first_only);
  text = std::regex_replace(text, std::regex(R"(const\s+K\s*=\s*\d+)"), "const K = " + std::to_string(k),
                            std::regex_constants::format_first_only);
  return text;
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path corpus = AMA_SHARED_DIR "/corpus/mtsa/dcs";
  std::size_t max_states = 10'000'000;
  int runs = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--corpus" && i + 1 < argc)
      corpus = argv[++i];
    else if (a == "--max-states" && i + 1 < argc)
      max_states = std::stoull(argv[++i]);
    else if (a == "--runs" && i + 1 < argc)
      runs = std::max(1, std::stoi(argv[++i]));
    else {
      std::cerr << "usage: ama_lts_bench [--corpus DIR] [--max-states N] [--runs R]\n";
      return 2;
    }
  }
  const fs::path out_dir = fs::temp_directory_path() / "ama_lts_bench";
  fs::create_directories(out_dir);
  struct Instance {
    const char* family;
    int n, k;
  };
  const std::vector<Instance> instances = {
      {"AT", 2, 2}, {"AT", 3, 3}, {"AT", 4, 3}, {"BW", 3, 3}, {"BW", 4, 4}, {"BW", 5, 4},
      {"CM", 2, 2}, {"CM", 3, 3}, {"CM", 3, 4}, {"DP", 4, 4}, {"DP", 5, 3}, {"DP", 6, 3},
      {"TA", 3, 3}, {"TA", 4, 3}, {"TA", 5, 3}, {"TL", 3, 3}, {"TL", 4, 3}, {"TL", 4, 4},
  };
  std::printf("%-8s %12s %14s %10s %10s %14s %10s %12s\n", "instance", "states", "transitions", "wall[s]", "cpu[s]",
              "states/cpu-s", "B/trans", "peakRSS[MiB]");
  for (const auto& inst : instances) {
    const fs::path src = corpus / (std::string(inst.family) + "-1-1.fsp");
    if (!fs::exists(src)) {
      std::cerr << "missing " << src << "\n";
      continue;
    }
    const fs::path file =
        out_dir / (std::string(inst.family) + "-" + std::to_string(inst.n) + "-" + std::to_string(inst.k) + ".fsp");
    {
      std::ofstream o(file);
      o << with_sizes(read(src), inst.n, inst.k);
    }
    std::vector<double> times, cpu_times;
    std::size_t states = 0, transitions = 0, bytes = 0;
    bool failed = false;
    for (int r = 0; r < runs && !failed; ++r) {
      auto model = ama::lts::compile_model_file(file);
      model.set_state_limit(max_states);
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      auto plant = model.lts("Plant");
      const std::clock_t c1 = std::clock();
      const auto t1 = std::chrono::steady_clock::now();
      if (!plant) {
        std::printf("%-8s skipped: %s\n", file.stem().c_str(), plant.reason().c_str());
        failed = true;
        break;
      }
      times.push_back(std::chrono::duration<double>(t1 - t0).count());
      cpu_times.push_back(static_cast<double>(c1 - c0) / CLOCKS_PER_SEC);
      states = plant.value()->num_states();
      transitions = plant.value()->num_transitions();
      bytes = plant.value()->memory_bytes();
    }
    if (failed) continue;
    std::sort(times.begin(), times.end());
    std::sort(cpu_times.begin(), cpu_times.end());
    const double median = times[times.size() / 2], cpu = cpu_times[cpu_times.size() / 2];
    std::printf("%-8s %12zu %14zu %10.3f %10.3f %14.0f %10.2f %12.1f\n", file.stem().c_str(), states, transitions,
                median, cpu, cpu > 0 ? static_cast<double>(states) / cpu : 0.0,
                transitions ? static_cast<double>(bytes) / static_cast<double>(transitions) : 0.0,
                static_cast<double>(peak_rss_kib()) / 1024.0);
    std::fflush(stdout);
  }
  return 0;
}
