// Update synthesis figures: the TSE case studies and the paper's patrol -> patrol update (S1) at
// growing sizes. Prints the median of several runs and the peak memory; not a test.
// usage: ama_dcu_bench [--runs N] [--corpus DIR] [--mission FILE] [--sizes 13,33,50]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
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

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string corpus = AMA_SHARED_DIR "/corpus/mtsa/dcu";
  std::string mission_file = AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json";
  std::vector<std::uint32_t> sizes = {33, 50, 100};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--runs")
      runs = std::max(1, std::atoi(v.c_str()));
    else if (a == "--corpus")
      corpus = v;
    else if (a == "--mission")
      mission_file = v;
    else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(static_cast<std::uint32_t>(std::stoul(s)));
    }
  }
  std::printf(
      "update synthesis (parse, compose, old controller, update game, solve, extract; no verification), median of %d "
      "runs\n",
      runs);
  std::printf("%-44s %-12s %10s %9s %8s %10s %9s\n", "problem", "result", "game", "C' states", "|f|", "seconds",
              "peak MB");
  if (fs::exists(corpus)) {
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
  for (const char* f :
       {"/tests/system/models/s4_search_and_rescue_48.lts", "/tests/system/models/s3_lookout_to_cover.lts",
        "/tests/dcu/models/example1_delivery.lts", "/tests/dcu/models/example2_reconfiguring_delivery.lts",
        "/tests/dcu/models/example3_surveillance.lts"}) {
    const std::string path = std::string(AMA_SOURCE_DIR) + f;
    auto t = ama::read_file(path);
    if (!t) continue;
    auto model = ama::lts::compile_model_text(t.value(), path);
    for (const auto& u : model.updating_controllers())
      row(fs::path(path).stem().string() + " " + u.name, measure(t.value(), path, u.name, runs));
  }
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
  return 0;
}
