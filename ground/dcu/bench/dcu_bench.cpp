// Update synthesis figures: the TSE case studies and the paper's patrol -> patrol update (S1) at
// growing sizes; a fleet update (tests/dcu/models/fleet_update.lts, N drones) on the fly and
// monolithic. Prints the median of several runs and the peak memory; not a test.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/discretizer/mission.hpp"

namespace {

namespace fs = std::filesystem;

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

struct Figures {
  double median_s = 0;
  std::size_t game_states = 0, cu_states = 0, f_size = 0;
  bool realizable = false;
};

Figures measure(const std::string& model_text, const std::string& file_name, const std::string& update, int runs) {
  std::vector<double> times;
  Figures f;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto model = ama::lts::compile_model_text(model_text, file_name);
    ama::dcu::ModelUpdateOptions opt;
    opt.update.verify = false;
    auto r = ama::dcu::synthesise_update_in_model(model, update, opt);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (!r) {
      std::cerr << file_name << " " << update << ": " << r.reason() << "\n";
      return f;
    }
    f.realizable = r.value().outcome.realizable;
    f.game_states = r.value().outcome.game_states;
    f.cu_states = r.value().outcome.controller_states;
    f.f_size = r.value().outcome.update ? r.value().outcome.update->state_map.size() : 0;
  }
  std::sort(times.begin(), times.end());
  f.median_s = times[times.size() / 2];
  return f;
}

void row(const std::string& name, const Figures& f) {
  std::printf("%-44s %-12s %10zu %9zu %8zu %10.4f %9.1f\n", name.c_str(), f.realizable ? "realizable" : "unrealizable",
              f.game_states, f.cu_states, f.f_size, f.median_s, peak_rss_mb());
}

ama::discretizer::Mission scaled_s1(const ama::discretizer::Mission& s1, std::uint32_t k) {
  ama::discretizer::Mission m = s1;
  m.columns = m.rows = k;
  m.free.assign(m.cells(), true);
  auto cell = [&](std::uint32_t r, std::uint32_t c) { return r * k + c; };
  auto scale = [&](std::uint32_t v) { return static_cast<std::uint32_t>(v * (k - 1) / 12.0 + 0.5); };
  auto rect = [&](std::uint32_t r0, std::uint32_t r1, std::uint32_t c0, std::uint32_t c1) {
    std::vector<std::uint32_t> out;
    for (auto r = scale(r0); r <= scale(r1); ++r)
      for (auto c = scale(c0); c <= scale(c1); ++c) out.push_back(cell(r, c));
    return out;
  };
  m.start = cell(1, 1);
  m.regions = {{"A1", {cell(1, 1)}},       {"B1", {cell(k - 2, k - 2)}}, {"C1", {cell(1, k - 2)}},
               {"D1", {cell(k - 2, 1)}},   {"NoF1", rect(4, 5, 4, 8)},   {"NoF2", rect(7, 8, 0, 3)},
               {"NoF3", rect(6, 7, 5, 9)}, {"NoF4", rect(9, 10, 5, 7)}};
  return m;
}

const char* kUsage =
    "usage: ama_dcu_bench [--runs N] [--only corpus|s1|fleet] [--corpus DIR] [--mission FILE] [--sizes 33,50,100]\n"
    "                     [--fleet 4,5,6,8]\n"
    "       ama_dcu_bench --write-fleet N FILE\n"
    "Update synthesis figures, median of --runs runs (default 5): the TSE case studies, the paper's models, S1\n"
    "at growing sizes (in this process: peak memory is the process's so far), and the fleet update of N drones\n"
    "(tests/dcu/models/fleet_update.lts grown to N; each run in a child process of its own: wall and CPU time,\n"
    "peak memory of that run) on the fly and, up to 6 drones, monolithic, with verification (default --fleet\n"
    "4,5,6,8). --write-fleet writes that model.\n";

/// The fleet model of tests/dcu/models/fleet_update.lts (3 drones) for n drones.
std::string fleet_model(int n) {
  auto text = ama::read_file(AMA_SOURCE_DIR "/tests/dcu/models/fleet_update.lts");
  if (!text) {
    std::cerr << text.reason() << "\n";
    std::exit(1);
  }
  std::string asserts, old_live, new_live;
  for (int i = 0; i < n; ++i) {
    const auto k = std::to_string(i);
    asserts += "assert Low" + k + " = In[" + k + "][1]\nassert Home" + k + " = In[" + k + "][0]\nassert High" + k +
               " = In[" + k + "][4]\nassert Mid" + k + " = In[" + k + "][3]\n";
    old_live += (i ? ", " : "") + ("Low" + k + ", Home" + k);
    new_live += (i ? ", " : "") + ("High" + k + ", Mid" + k);
  }
  std::string out = std::regex_replace(text.value(), std::regex("const N = [0-9]+"), "const N = " + std::to_string(n));
  out = std::regex_replace(out, std::regex("(assert (Low|Home|High|Mid)[0-9]+ = [^\n]*\n)+"), asserts);
  out = std::regex_replace(out, std::regex("liveness = \\{Low[^}]*\\}"), "liveness = {" + old_live + "}");
  out = std::regex_replace(out, std::regex("liveness = \\{High[^}]*\\}"), "liveness = {" + new_live + "}");
  return out;
}

/// One whole update synthesis (compile, old controller, update, verification) in a child process.
struct ChildRun {
  bool ok = false, realizable = false;
  double wall_s = 0, cpu_s = 0, peak_mb = 0;
  std::size_t game_states = 0, expanded = 0;
  std::string strategy;
};

ChildRun run_in_child(const std::string& text, ama::synthesis::Strategy strategy) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    auto model = ama::lts::compile_model_text(text, "fleet.lts");
    ama::dcu::ModelUpdateOptions opt;
    opt.update.strategy = strategy;
    auto r = ama::dcu::synthesise_update_in_model(model, "Upd", opt);
    std::string line = "0\n";
    if (r) {
      const auto& o = r.value().outcome;
      const bool verified = o.verification && o.verification->ok();
      line = std::string(o.realizable && verified ? "1" : "2") + " " + std::to_string(o.game_states) + " " +
             std::to_string(o.states_expanded) + " " + o.strategy + "\n";
    } else {
      std::cerr << r.reason() << "\n";
    }
    if (::write(fds[1], line.data(), line.size()) < 0) ::_exit(2);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[256];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  rusage u{};
  ::wait4(pid, &status, 0, &u);
  ChildRun c;
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
            static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
  c.peak_mb = static_cast<double>(u.ru_maxrss) / 1024.0;
  std::istringstream in(got);
  int code = 0;
  in >> code >> c.game_states >> c.expanded >> c.strategy;
  c.ok = code != 0;
  c.realizable = code == 1;
  return c;
}

void fleet_rows(const std::vector<int>& fleets, int runs) {
  std::printf("\nfleet update, whole synthesis with verification in a child process, median of %d runs\n", runs);
  std::printf("%-8s %-11s %-12s %10s %10s %9s %9s %9s\n", "drones", "strategy", "result", "game", "expanded", "wall s",
              "CPU s", "peak MB");
  for (int n : fleets) {
    const std::string text = fleet_model(n);
    for (auto strategy : {ama::synthesis::Strategy::on_the_fly, ama::synthesis::Strategy::monolithic}) {
      // Past 6 drones the mapping environment has more than 24^7 = 4.6e9 states: not composed.
      if (strategy == ama::synthesis::Strategy::monolithic && n > 6) {
        std::printf("%-8d %-11s (the mapping environment has 24^%d states: not composed)\n", n, "monolithic", n);
        continue;
      }
      std::vector<ChildRun> r;
      for (int i = 0; i < runs; ++i) r.push_back(run_in_child(text, strategy));
      auto median = [&](auto field) {
        std::vector<double> v;
        for (const auto& c : r) v.push_back(field(c));
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      const ChildRun& first = r.front();
      std::printf("%-8d %-11s %-12s %10zu %10zu %9.2f %9.2f %9.1f\n", n,
                  strategy == ama::synthesis::Strategy::on_the_fly ? "on-the-fly" : "monolithic",
                  !first.ok          ? "failed"
                  : first.realizable ? "verified"
                                     : "not verified",
                  first.game_states, first.expanded, median([](const ChildRun& c) { return c.wall_s; }),
                  median([](const ChildRun& c) { return c.cpu_s; }),
                  median([](const ChildRun& c) { return c.peak_mb; }));
      std::fflush(stdout);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string corpus = AMA_SHARED_DIR "/corpus/mtsa/dcu";
  std::string mission_file = AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json";
  std::vector<std::uint32_t> sizes = {33, 50, 100};
  std::vector<int> fleets = {4, 5, 6, 8};
  std::string only;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << kUsage;
      return 0;
    }
  if (argc == 4 && std::string(argv[1]) == "--write-fleet") {
    std::ofstream(argv[3]) << fleet_model(std::max(1, std::atoi(argv[2])));
    return 0;
  }
  if (argc % 2 == 0) {
    std::cerr << kUsage;
    return 2;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--only")
      only = v;
    else if (a == "--fleet") {
      fleets.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) fleets.push_back(std::stoi(s));
    } else if (a == "--runs")
      runs = std::max(1, std::atoi(v.c_str()));
    else if (a == "--corpus")
      corpus = v;
    else if (a == "--mission")
      mission_file = v;
    else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(static_cast<std::uint32_t>(std::stoul(s)));
    } else {
      std::cerr << "unknown option " << a << "\n" << kUsage;
      return 2;
    }
  }
  if (only == "fleet") {
    fleet_rows(fleets, runs);
    return 0;
  }
  std::printf(
      "update synthesis (parse, compose, old controller, update game, solve, extract; no verification), median of %d "
      "runs\n",
      runs);
  std::printf("%-44s %-12s %10s %9s %8s %10s %9s\n", "problem", "result", "game", "C' states", "|f|", "seconds",
              "peak MB");
  if (only != "s1" && fs::exists(corpus)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(corpus))
      if (e.path().extension() == ".lts") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& p : files) {
      auto text = ama::read_file(p);
      auto model = ama::lts::compile_model_text(text.value(), p.string());
      for (const auto& u : model.updating_controllers())
        row(p.stem().string() + " " + u.name, measure(text.value(), p.string(), u.name, runs));
    }
  }
  // The paper's models flown by the system tests (S4 at the paper's 48 cells, S3 small; Examples 1-3).
  for (const char* f : only == "s1" ? std::vector<const char*>{}
                                    : std::vector<const char*>{"/tests/system/models/s4_search_and_rescue_48.lts",
                                                               "/tests/system/models/s3_lookout_to_cover.lts",
                                                               "/tests/dcu/models/example1_delivery.lts",
                                                               "/tests/dcu/models/example2_reconfiguring_delivery.lts",
                                                               "/tests/dcu/models/example3_surveillance.lts"}) {
    const std::string path = std::string(AMA_SOURCE_DIR) + f;
    auto t = ama::read_file(path);
    if (!t) continue;
    auto model = ama::lts::compile_model_text(t.value(), path);
    for (const auto& u : model.updating_controllers())
      row(fs::path(path).stem().string() + " " + u.name, measure(t.value(), path, u.name, runs));
  }
  if (only == "corpus") return 0;
  auto text = ama::read_file(mission_file);
  if (!text) {
    std::cerr << text.reason() << "\n";
    return 1;
  }
  auto s1 = ama::discretizer::mission_from_json(text.value());
  if (!s1) {
    std::cerr << s1.reason() << "\n";
    return 1;
  }
  row("S1 patrol->patrol, " + std::to_string(s1.value().free_cells()) + " cells (paper: 7.4 s)",
      measure(ama::discretizer::mission_model(s1.value()), "s1.lts", "Update", runs));
  for (auto k : sizes) {
    const auto m = scaled_s1(s1.value(), k);
    row("S1 layout on " + std::to_string(k) + "x" + std::to_string(k) + ", " + std::to_string(m.free_cells()) +
            " cells",
        measure(ama::discretizer::mission_model(m), "s1_scaled.lts", "Update", runs));
  }
  if (only.empty()) fleet_rows(fleets, runs);
  return 0;
}
