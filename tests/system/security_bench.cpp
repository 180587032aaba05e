// ama_security_bench: what DDS Security and signed packages cost, security off against on, over
// loopback with real processes (ama-onboard) and the fleet PKI of deploy/security/make-pki.sh:
//   deploy-to-ack      a signed controller published by a station until the vehicle's ack
//                      (cold: a new station each time, so discovery and, with security, the
//                      authentication handshake included; warm: one station, packages in a row)
//   update-to-hot-swap the paper's Example 3 in flight (ama-onboard --sim): the signed update
//                      published until the ack of its hot-swap
//   telemetry          Telemetry samples per second a vehicle identity publishes as fast as it can
//                      and a ground station receives (best effort, as the telemetry topic is)
// Prints the median (min, max) of --runs runs, CPU time beside wall time and peak memory.
// usage: ama_security_bench [--runs N] [--telemetry-seconds S]
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ama/common/cli.hpp"
#include "ama/common/signing.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/station/station.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "ama/wire/topics.hpp"
#include "process.hpp"
#include "test_controllers.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using ama::test::ChildProcess;

const std::string kBin = AMA_BINARY_DIR "/bin/";
const std::string kSource = AMA_SOURCE_DIR;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct Stats {
  std::vector<double> v;
  [[nodiscard]] std::string text(int precision = 1) const {
    if (v.empty()) return "n/a";
    auto s = v;
    std::sort(s.begin(), s.end());
    const double median = s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.*f (%.*f .. %.*f)", precision, median, precision, s.front(), precision, s.back());
    return buf;
  }
};

double cpu_seconds(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
long peak_kib(int who) {
  rusage u{};
  getrusage(who, &u);
  return u.ru_maxrss;
}

// --- The telemetry source (a child of the bench, with the vehicle's identity).
int telemetry_source(std::uint32_t domain, const std::string& vehicle, double seconds) {
  ama::wire::FleetTopics topics(domain);
  ama::dds::Writer<ama_wire_Telemetry> w(topics.telemetry, {ama::wire::vehicle_partition(vehicle), 0});
  if (!w.wait_for_readers(1, 30s)) {
    std::cerr << "no reader\n";
    return 1;
  }
  std::string vid = vehicle, mode = "guided";
  ama_wire_Telemetry t{};
  t.vehicle_id = ama::wire::wire_str(vid);
  t.schema_version = ama::wire::kSchemaVersion;
  t.flight_mode = ama::wire::wire_str(mode);
  t.armed = true;
  std::uint64_t sent = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    t.time = static_cast<double>(sent);
    w.write(t);
    ++sent;
  }
  std::this_thread::sleep_for(500ms);
  std::cout << "sent " << sent << std::endl;
  return 0;
}

struct Mode {
  std::string name;
  std::string ground_uri, vehicle_uri;
  std::uint32_t domain;
};

struct Mission {
  ama::station::ModulesFile modules;
  ama::Controller old_controller;
  ama::ControllerUpdate update;
};

Mission example3() {
  Mission out;
  out.modules = ama::station::read_modules_file(kSource + "/tests/system/data/example3_modules.json").value();
  auto model = ama::lts::compile_model_file(kSource + "/tests/dcu/models/example3_surveillance.lts");
  if (!model.ok()) throw std::runtime_error("example3 does not compile");
  auto old = ama::synthesis::synthesise_in_model(model, "OldController");
  if (!old || !old.value().controller) throw std::runtime_error("OldController not synthesised");
  out.old_controller = ama::station::with_bindings(*old.value().controller, out.modules);
  ama::dcu::ModelUpdateOptions options;
  options.deployed = &out.old_controller;
  auto upd = ama::dcu::synthesise_update_in_model(model, "UpdBottom", options);
  if (!upd || !upd.value().outcome.update) throw std::runtime_error("UpdBottom not synthesised");
  out.update = *upd.value().outcome.update;
  out.update.update_controller = ama::station::with_update_bindings(out.update.update_controller, out.modules);
  out.update.modules_bind = out.modules.update_bind;
  out.update.modules_unbind = out.modules.update_unbind;
  return out;
}

class Bench {
 public:
  Bench(fs::path dir, int runs, double telemetry_seconds)
      : dir_(std::move(dir)), runs_(runs), telemetry_seconds_(telemetry_seconds) {
    const std::string pki = (dir_ / "pki").string();
    const std::string cmd = kSource + "/deploy/security/make-pki.sh " + pki + " --ground ground1 --vehicle uav1 >" +
                            (dir_ / "pki.log").string() + " 2>&1";
    if (std::system(cmd.c_str()) != 0)
      throw std::runtime_error("make-pki.sh failed (see " + (dir_ / "pki.log").string() + ")");
    key_ = std::make_shared<const ama::signing::PrivateKey>(
        ama::signing::PrivateKey::load(dir_ / "pki/ground1/package_key.pem").value());
    mission_ = example3();
  }

  void run(const Mode& m) {
    ::setenv("CYCLONEDDS_URI", m.ground_uri.c_str(), 1);
    std::cout << "== security " << m.name << std::endl;
    const double cpu0 = cpu_seconds(RUSAGE_SELF) + cpu_seconds(RUSAGE_CHILDREN);
    const auto wall0 = Clock::now();
    deploy_to_ack(m);
    update_to_hot_swap(m);
    telemetry(m);
    const double cpu = cpu_seconds(RUSAGE_SELF) + cpu_seconds(RUSAGE_CHILDREN) - cpu0;
    std::printf("  %-34s wall %.1f s, CPU %.1f s (bench and its processes)\n", "total", ms_since(wall0) / 1000, cpu);
  }

 private:
  std::unique_ptr<ChildProcess> onboard(const Mode& m, const std::string& tag, const std::vector<std::string>& extra) {
    std::vector<std::string> argv{kBin + "ama-onboard",
                                  "--vehicle",
                                  "uav1",
                                  "--state-dir",
                                  (dir_ / tag).string(),
                                  "--domain",
                                  std::to_string(m.domain),
                                  "--trust-key",
                                  (dir_ / "pki/uav1/trusted/ground1.pem").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    fs::remove_all(dir_ / tag);
    auto p = std::make_unique<ChildProcess>(argv, dir_ / (tag + ".log"),
                                            std::vector<std::string>{"CYCLONEDDS_URI=" + m.vehicle_uri});
    if (!p->wait_for_output("on DDS domain", 60s)) throw std::runtime_error("onboard did not start: " + p->output());
    return p;
  }

  void deploy_to_ack(const Mode& m) {
    auto vehicle = onboard(m, "store_" + m.name, {});
    Stats cold, warm;
    const double cpu0 = cpu_seconds(RUSAGE_SELF);
    for (int i = 0; i < runs_; ++i) {
      const auto c = ama::test::patrol_controller(6 + i);
      const auto t0 = Clock::now();
      ama::station::Station s(m.domain, key_);
      const auto out = s.upload(c, "uav1", 30s);
      if (out.result != ama::station::UploadResult::accepted) throw std::runtime_error("cold deploy: " + out.reason);
      cold.v.push_back(ms_since(t0));
    }
    ama::station::Station s(m.domain, key_);
    (void)s.upload(ama::test::patrol_controller(3), "uav1", 30s);  // discovery and handshake done
    for (int i = 0; i < runs_; ++i) {
      const auto c = ama::test::patrol_controller(20 + i);
      const auto t0 = Clock::now();
      const auto out = s.upload(c, "uav1", 30s);
      if (out.result != ama::station::UploadResult::accepted) throw std::runtime_error("warm deploy: " + out.reason);
      warm.v.push_back(ms_since(t0));
    }
    const double cpu = cpu_seconds(RUSAGE_SELF) - cpu0;
    std::printf("  %-34s %s ms\n", "deploy-to-ack, cold station", cold.text().c_str());
    std::printf("  %-34s %s ms\n", "deploy-to-ack, warm station", warm.text(2).c_str());
    std::printf("  %-34s %.2f s for %d packages\n", "  station CPU", cpu, 2 * runs_ + 1);
    vehicle->terminate();
  }

  void update_to_hot_swap(const Mode& m) {
    Stats swap;
    for (int i = 0; i < runs_; ++i) {
      auto vehicle = onboard(m, "fly_" + m.name, {"--sim", "--rate", "4", "--no-camera"});
      ama::station::Station s(m.domain, key_);
      for (const auto& mod : mission_.modules.modules) {
        const auto r = s.upload_module(ama::station::module_content(mod), "uav1", 30s);
        if (r.result != ama::station::UploadResult::accepted) throw std::runtime_error("module: " + r.reason);
      }
      const auto dep = s.upload(mission_.old_controller, "uav1", 30s,
                                ama::station::bound_module_ids(mission_.old_controller.bindings()));
      if (dep.result != ama::station::UploadResult::accepted) throw std::runtime_error("deploy: " + dep.reason);
      if (!vehicle->wait_for_output("arrived[", 120s)) throw std::runtime_error("not flying: " + vehicle->output());
      const auto t0 = Clock::now();
      const auto out = s.upload_update(mission_.update, "uav1", 60s);
      if (out.result != ama::station::UploadResult::accepted) throw std::runtime_error("update: " + out.reason);
      swap.v.push_back(ms_since(t0));
      vehicle->terminate();
    }
    std::printf("  %-34s %s ms\n", "update-to-hot-swap (in flight)", swap.text().c_str());
  }

  void telemetry(const Mode& m) {
    Stats rate;
    double sent_total = 0;
    for (int i = 0; i < runs_; ++i) {
      ama::wire::FleetTopics topics(m.domain);
      ama::dds::Reader<ama_wire_Telemetry> r(topics.telemetry, {ama::wire::vehicle_partition("uav1"), 0});
      char self[4096];
      const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
      if (n <= 0) throw std::runtime_error("cannot find the bench executable");
      self[n] = 0;
      ChildProcess source({self, "--telemetry-source", std::to_string(m.domain), std::to_string(telemetry_seconds_)},
                          dir_ / "source.log", {"CYCLONEDDS_URI=" + m.vehicle_uri});
      std::uint64_t received = 0;
      std::optional<Clock::time_point> first;
      Clock::time_point last;
      const auto deadline = Clock::now() + std::chrono::duration<double>(telemetry_seconds_ + 60);
      while (source.running() && Clock::now() < deadline) {
        if (!r.wait(100ms)) continue;
        received += r.take([&](const ama_wire_Telemetry&) {}, 1u << 20);
        if (!first) first = Clock::now();
        last = Clock::now();
      }
      received += r.take([&](const ama_wire_Telemetry&) {}, 1u << 20);
      if (source.wait(10s) != 0 || !first) throw std::runtime_error("telemetry source failed: " + source.output());
      const auto pos = source.output().find("sent ");
      if (pos != std::string::npos) sent_total += std::stod(source.output().substr(pos + 5));
      const double seconds = std::max(1e-3, std::chrono::duration<double>(last - *first).count());
      rate.v.push_back(static_cast<double>(received) / seconds / 1000.0);
    }
    std::printf("  %-34s %s k samples/s received (%.0f k/s offered)\n", "telemetry throughput", rate.text().c_str(),
                sent_total / runs_ / telemetry_seconds_ / 1000.0);
  }

  fs::path dir_;
  int runs_;
  double telemetry_seconds_;
  std::shared_ptr<const ama::signing::PrivateKey> key_;
  Mission mission_;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (!args.empty() && args[0] == "--telemetry-source" && args.size() == 3)
      return telemetry_source(static_cast<std::uint32_t>(std::stoul(args[1])), "uav1", std::stod(args[2]));
    for (const auto& a : args)
      if (a == "--help" || a == "-h") {
        std::cout << "usage: ama_security_bench [--runs N] [--telemetry-seconds S]\n"
                     "  Deploy-to-ack, update-to-hot-swap and telemetry throughput over loopback, DDS Security\n"
                     "  off and on (fleet PKI from deploy/security/make-pki.sh); median (min .. max) of N runs\n"
                     "  (default 5), CPU beside wall time, peak memory.\n";
        return 0;
      }
    ama::cli::Args parsed(args, {"--runs", "--telemetry-seconds"}, {});
    const int runs = static_cast<int>(parsed.number_or("--runs", 5));
    const double tel = parsed.number_or("--telemetry-seconds", 3);
    if (runs < 1 || tel <= 0) throw ama::cli::UsageError("--runs and --telemetry-seconds must be positive");
    const fs::path dir = fs::temp_directory_path() / ("ama_security_bench_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    Bench bench(dir, runs, tel);
    const std::uint32_t base = 150 + static_cast<std::uint32_t>(::getpid() % 40);
    bench.run({"off", "file://" + kSource + "/deploy/cyclonedds/local.xml",
               "file://" + kSource + "/deploy/cyclonedds/local.xml", base});
    bench.run({"on", "file://" + (dir / "pki/ground1/cyclonedds.xml").string(),
               "file://" + (dir / "pki/uav1/cyclonedds.xml").string(), base + 1});
    std::printf("peak memory: bench %ld MiB, largest child %ld MiB\n", peak_kib(RUSAGE_SELF) / 1024,
                peak_kib(RUSAGE_CHILDREN) / 1024);
    fs::remove_all(dir);
    return 0;
  } catch (const ama::cli::UsageError& e) {
    std::cerr << "ama_security_bench: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ama_security_bench: " << e.what() << "\n";
    return 1;
  }
}
