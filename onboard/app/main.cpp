#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <thread>

#include "ama/common/cli.hpp"
#include "onboard_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
constexpr int kShutdownBoundSeconds = 10;
void on_signal(int) { g_stop.store(true); }

// --supervise: the supervisor's child and whether a stop was asked for.
volatile sig_atomic_t g_child = 0;
volatile sig_atomic_t g_supervisor_stop = 0;
void forward_signal(int sig) {
  g_supervisor_stop = 1;
  if (g_child > 0) ::kill(static_cast<pid_t>(g_child), sig);
}

constexpr const char* kUsage =
    "usage: ama-onboard --vehicle ID --state-dir DIR [--domain N] [--trust-key KEY.pub ...] [--resume] [--supervise]\n"
    "                   [--sim [--world W.json] [--seed S] [--rate X] [--home X,Y] [--no-camera] | --vehicle-link dds "
    "[--vehicle-domain N]]\n\n"
    "The AMA onboard process. Over DDS it receives, for vehicle ID, controller, update and module\n"
    "packages and operator commands, and acknowledges each one (accepted, or rejected with the reason).\n"
    "With a vehicle (--sim or --vehicle-link dds) it flies: a deployed controller is enacted by the\n"
    "runtime (launching first when the controller does not take off by itself), updates are\n"
    "hot-swapped between two events, modules reconfigured, and the fallback controller takes over\n"
    "on unexpected events; status, discrete events and telemetry are published. Without a vehicle\n"
    "it only validates and stores controllers. Runs until SIGINT or SIGTERM; then writes the flight record\n"
    "(event log and trajectory) to a new DIR/flight-N.json (N one more than the last; a record is never\n"
    "overwritten) and points DIR/flight.json at it.\n\n"
    "Only signed packages and commands are obeyed: each must be signed (Ed25519) by a ground key in\n"
    "DIR/trusted_keys and carry a sequence number above every one accepted before (DIR/sequence);\n"
    "others are refused with the reason in the ack. DDS Security comes from CYCLONEDDS_URI\n"
    "(deploy/security/, docs/security.md).\n\n"
    "  --vehicle ID          vehicle id (packages for other ids are ignored)\n"
    "  --resume              fly the stored mission at start (the stored controller and its updates, as\n"
    "                        START); in the air the vehicle first returns to launch and lands\n"
    "  --supervise           run the onboard as a supervised child: when it dies (a crash, kill -9) it\n"
    "                        is started again with --resume (back-off 1 s doubling to 10 s); SIGINT or\n"
    "                        SIGTERM stop both\n"
    "  --state-dir DIR       accepted controller and module packages are kept here (created if missing)\n"
    "  --domain N            DDS domain id of the fleet (default 0; env AMA_DDS_DOMAIN)\n"
    "  --trust-key KEY.pub   trust this ground public key (PEM; copied into DIR/trusted_keys; repeatable)\n"
    "  --sim                 fly the in-process simulator (large_quad)\n"
    "  --world W.json        simulator world file (default: the empty default world)\n"
    "  --seed S              simulator seed (default 1)\n"
    "  --rate X              simulated time at X times real time (default 1; 0: as fast as possible)\n"
    "  --home X,Y            launch point of the simulated vehicle, ENU [m] (default: the world's, else 0,0)\n"
    "  --no-camera           do not render the simulated gimbal camera (faster; a red_detector then\n"
    "                        reports a fault when asked to process an image)\n"
    "  --vehicle-link dds    fly a vehicle behind the DDS vehicle link (ama-sim serve --vehicle ID)\n"
    "  --vehicle-domain N    DDS domain of the vehicle link (default: --domain)\n";

int run_onboard(const std::vector<std::string>& args);

/// Runs the onboard process as a child and starts it again (with --resume) whenever it dies
/// other than by a clean exit or a usage / configuration error; SIGINT / SIGTERM reach the child
/// and end the supervision.
int supervise(std::vector<std::string> args) {
  std::signal(SIGINT, forward_signal);
  std::signal(SIGTERM, forward_signal);
  int restarts = 0;
  double backoff_s = 1.0;
  for (;;) {
    std::vector<std::string> child_args = args;
    if (restarts > 0 && std::find(args.begin(), args.end(), "--resume") == args.end()) child_args.push_back("--resume");
    const auto started = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::cerr << "ama-onboard supervisor: cannot fork: " << std::strerror(errno) << "\n";
      return 1;
    }
    if (pid == 0) {
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      std::_Exit(run_onboard(child_args));
    }
    g_child = pid;
    std::cerr << "ama-onboard supervisor: onboard process " << pid << " started"
              << (restarts > 0 ? " (restart " + std::to_string(restarts) + ", --resume)" : std::string()) << std::endl;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    g_child = 0;
    if (g_supervisor_stop) {
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
      std::cerr << "ama-onboard supervisor: stopped; the onboard process exited with " << code << std::endl;
      return code;
    }
    if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 1 || WEXITSTATUS(status) == 2)) {
      std::cerr << "ama-onboard supervisor: the onboard process exited with " << WEXITSTATUS(status)
                << (WEXITSTATUS(status) == 0 ? "" : " (a configuration error: not restarted)") << std::endl;
      return WEXITSTATUS(status);
    }
    if (std::chrono::steady_clock::now() - started > std::chrono::seconds(60)) backoff_s = 1.0;
    ++restarts;
    std::cerr << "ama-onboard supervisor: the onboard process died ("
              << (WIFSIGNALED(status) ? std::string("signal ") + std::to_string(WTERMSIG(status))
                                      : "exit " + std::to_string(WEXITSTATUS(status)))
              << "); restarting in " << backoff_s << " s with --resume" << std::endl;
    for (double waited = 0; waited < backoff_s && !g_supervisor_stop; waited += 0.05)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (g_supervisor_stop) return 0;
    backoff_s = std::min(backoff_s * 2, 10.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
  if (std::find(args.begin(), args.end(), "--supervise") != args.end()) {
    args.erase(std::remove(args.begin(), args.end(), "--supervise"), args.end());
    return supervise(std::move(args));
  }
  return run_onboard(args);
}

namespace {

int run_onboard(const std::vector<std::string>& args) {
  try {
    ama::cli::Args parsed(args,
                          {"--vehicle", "--state-dir", "--domain", "--world", "--seed", "--rate", "--home",
                           "--vehicle-link", "--vehicle-domain", "--trust-key"},
                          {"--sim", "--no-camera", "--resume"});
    if (!parsed.positionals().empty()) throw ama::cli::UsageError("unexpected argument " + parsed.positionals()[0]);
    ama::onboard::OnboardOptions opt;
    opt.vehicle_id = parsed.required("--vehicle");
    opt.state_dir = parsed.required("--state-dir");
    for (const auto& k : parsed.values("--trust-key")) opt.trust_keys.emplace_back(k);
    const std::uint32_t domain = ama::cli::dds_domain(parsed);
    opt.domain = domain;
    opt.vehicle_domain = static_cast<std::uint32_t>(parsed.number_or("--vehicle-domain", domain));
    const auto link = parsed.value("--vehicle-link");
    if (parsed.flag("--sim") && link) throw ama::cli::UsageError("--sim and --vehicle-link exclude each other");
    if (link && *link != "dds") throw ama::cli::UsageError("--vehicle-link takes 'dds'");
    if (parsed.flag("--sim")) opt.link = ama::onboard::VehicleLinkKind::sim;
    if (link) opt.link = ama::onboard::VehicleLinkKind::dds;
    if ((parsed.value("--world") || parsed.value("--seed") || parsed.value("--rate") || parsed.value("--home") ||
         parsed.flag("--no-camera")) &&
        !parsed.flag("--sim"))
      throw ama::cli::UsageError("--world, --seed, --rate, --home and --no-camera need --sim");
    opt.camera = !parsed.flag("--no-camera");
    opt.resume = parsed.flag("--resume");
    if (const auto home = parsed.value("--home")) {
      double x = 0, y = 0;
      char tail = 0;
      if (std::sscanf(home->c_str(), "%lf,%lf%c", &x, &y, &tail) != 2)
        throw ama::cli::UsageError("--home takes X,Y [m], e.g. --home 15,15");
      opt.home = std::array<double, 2>{x, y};
    }
    opt.world_file = parsed.value_or("--world", "");
    const double seed = parsed.number_or("--seed", 1.0);
    if (seed < 0) throw ama::cli::UsageError("--seed must not be negative");
    opt.seed = static_cast<std::uint64_t>(seed);
    opt.rate = parsed.number_or("--rate", 1.0);
    if (opt.rate < 0) throw ama::cli::UsageError("--rate must not be negative");
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    ama::onboard::OnboardNode node(opt);
    const int rc = node.run(g_stop);
    // The flight record is written and the vehicle stopped; what is left is DDS's teardown, which
    // waits for its receive threads. When the network interface has gone away (a radio unplugged,
    // a namespace deleted) those never wake up: exit anyway after a bound instead of hanging.
    std::thread([rc] {
      std::this_thread::sleep_for(std::chrono::seconds(kShutdownBoundSeconds));
      std::fprintf(stderr, "ama-onboard: DDS shutdown did not finish within %d s (network interface gone?); exiting\n",
                   kShutdownBoundSeconds);
      std::fflush(stderr);
      std::_Exit(rc);
    }).detach();
    return rc;
  } catch (const ama::cli::UsageError& e) {
    std::cerr << "ama-onboard: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ama-onboard: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace
