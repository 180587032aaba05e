#include <csignal>
#include <cstdio>
#include <iostream>

#include "ama/common/cli.hpp"
#include "onboard_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

constexpr const char* kUsage =
    "usage: ama-onboard --vehicle ID --state-dir DIR [--domain N] [--trust-key KEY.pub ...]\n"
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
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
  try {
    ama::cli::Args parsed(args,
                          {"--vehicle", "--state-dir", "--domain", "--world", "--seed", "--rate", "--home",
                           "--vehicle-link", "--vehicle-domain", "--trust-key"},
                          {"--sim", "--no-camera"});
    if (!parsed.positionals().empty()) throw ama::cli::UsageError("unexpected argument " + parsed.positionals()[0]);
    ama::onboard::OnboardOptions opt;
    opt.vehicle_id = parsed.required("--vehicle");
    opt.state_dir = parsed.required("--state-dir");
    for (const auto& k : parsed.values("--trust-key")) opt.trust_keys.emplace_back(k);
    const char* env_domain = std::getenv("AMA_DDS_DOMAIN");
    const double domain = parsed.number_or("--domain", env_domain ? std::atof(env_domain) : 0);
    if (domain < 0 || domain > 232) throw ama::cli::UsageError("--domain must be between 0 and 232");
    opt.domain = static_cast<std::uint32_t>(domain);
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
    return node.run(g_stop);
  } catch (const ama::cli::UsageError& e) {
    std::cerr << "ama-onboard: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ama-onboard: error: " << e.what() << "\n";
    return 1;
  }
}
