// The commands that talk to vehicles or sign (command, deploy, keygen, serve, update, upload, watch): their
// help is here, their work in the station plugin (station_plugin.hpp), which is loaded only when one
// of them runs. `--help` of each needs no plugin.
#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ama/common/cli.hpp"
#include "ama/plugin/plugin.hpp"
#include "model_cli.hpp"
#include "station_plugin.hpp"

namespace ama::cli {
namespace {

/// Usage lines shared by the publishing commands.
constexpr const char* kSigningUsage =
    "  Packages and commands are signed with --signing-key KEY.pem (Ed25519 private key; default\n"
    "  $AMA_SIGNING_KEY); vehicles trust the matching public key (ama-onboard --trust-key KEY.pem.pub).\n";

/// Runs the command `name` in the station plugin: a plugin that is missing or does not load is an
/// error naming its file; the command's usage errors and failures come back as if it ran here.
std::function<int(const std::vector<std::string>&)> in_plugin(const std::string& name) {
  return [name](const std::vector<std::string>& args) {
    static const plugin::Spec spec{"station",
                                   "ama_station_plugin",
                                   "ama_station_plugin_interface",
                                   station_plugin::kInterface,
                                   {"ama_station_plugin_run"}};
    const auto loaded = plugin::load(plugin::beside_executable(station_plugin::kFile), spec);
    if (!loaded) throw std::runtime_error(loaded.reason());
    using RunFn = int (*)(const char*, const char* const*, std::size_t, char*, std::size_t);
    const auto run = loaded.value().function<RunFn>("ama_station_plugin_run");
    std::vector<const char*> argv;
    argv.reserve(args.size());
    for (const auto& a : args) argv.push_back(a.c_str());
    std::array<char, 8192> error{};
    const int status = run(name.c_str(), argv.data(), argv.size(), error.data(), error.size());
    if (status == station_plugin::kUsageError) throw UsageError(error.data());
    if (status == station_plugin::kError) throw std::runtime_error(error.data());
    return status;
  };
}

std::vector<Command> station_commands() {
  return {
      Command{
          "command", "send an operator command (start, abort, hold, land, rtl, resume) to a vehicle",
          "command KIND --vehicle ID [--argument A] [--timeout S] [--domain N] [--signing-key KEY.pem | --unsigned]\n"
          "  Sends START, ABORT, HOLD, LAND, RTL or RESUME to vehicle ID and waits up to S seconds (default 10)\n"
          "  for its answer.\n" +
              std::string(kSigningUsage) +
              "  --unsigned sends it without a signature (to test that vehicles refuse it).\n"
              "  Exit 0 accepted, 3 rejected (reason printed), 4 no answer, 1 no signing key, 2 usage.",
          in_plugin("command")},
      Command{"deploy", "synthesise a controller, publish it with its modules to a vehicle and start it",
              "deploy MODEL --controller NAME --vehicle ID [--modules modules.json] [--replace] [--cache DIR]\n"
              "                         [--timeout S] [--domain N] [--signing-key KEY.pem] [--strict]\n"
              "                         [--max-states N] [--max-memory MB] [--quiet] [--undefined-as-stop]\n"
              "  Synthesises the controller NAME of MODEL (GR(1) with safety), verifies it independently, binds\n"
              "  its actions to the hybrid modules of modules.json (patterns, `*` matches one index), publishes\n"
              "  every module of the file, then the controller, and waits up to S seconds (default 20) for each\n"
              "  acknowledgement. The controller is kept in the cache (--cache, $AMA_CACHE, ~/.cache/ama) under\n"
              "  its id, for `ama-ground update`. Prints the controller id.\n"
              "  A vehicle that is flying (airborne or launching) refuses a deploy: change its mission with\n"
              "  `ama-ground update`, or give --replace: the vehicle then hands over to its fallback (hold,\n"
              "  return to launch, land) and starts the new controller from its initial state on the ground.\n"
              "  A vehicle whose launch point is not the start cell of the mission (grid_motion start_cell)\n"
              "  refuses it.\n" +
                  std::string(kSigningUsage) + kModelUsage +
                  "  Every controllable action the controller takes must be performed by a module of the file, or\n"
                  "  be listed in its \"logical\" patterns (bookkeeping actions; the DCU actions beginUpdate,\n"
                  "  stopOldSpec, reconfigure, startNewSpec always are): otherwise deploy refuses, listing them.\n"
                  "  Without --modules only logical actions may be controllable.\n"
                  "  A controller that can cycle forever through actions that take no time on board (bound to no\n"
                  "  module, or only to iterator / region_sensor modules) gets a warning; --strict refuses it.\n"
                  "  Exit 0 accepted, 1 model/synthesis error or an action no module performs, 3 rejected (reason\n"
                  "  printed), 4 no answer, 2 usage.",
              in_plugin("deploy")},
      Command{"keygen", "make an Ed25519 key pair for signing packages and commands",
              "keygen KEY.pem [--force]\n"
              "  Writes a fresh Ed25519 private key to KEY.pem (mode 0600) and its public key to KEY.pem.pub,\n"
              "  and prints the key id (ed25519:<16 hex>). deploy/security/make-pki.sh makes the same with openssl.",
              in_plugin("keygen")},
      Command{"update", "synthesise an update against the controller a vehicle runs, publish it, wait for the hot-swap",
              "update MODEL --controller UPD --vehicle ID [--modules modules.json] [--cache DIR]\n"
              "                         [--timeout S] [--domain N] [--signing-key KEY.pem] [--strict]\n"
              "                         [--max-states N] [--max-memory MB] [--quiet] [--undefined-as-stop]\n"
              "                         [--follow S]\n"
              "  Reads the running controller's id and hash from the vehicle's status, takes that controller\n"
              "  from the cache (written by `ama-ground deploy`; --cache, $AMA_CACHE, ~/.cache/ama), synthesises\n"
              "  the updatingController UPD of MODEL pinned to it (C' and f), verifies it, binds C' to the\n"
              "  modules of modules.json (else as the running controller binds the same actions), publishes\n"
              "  the modules and the update and waits for the vehicle's hot-swap. Prints the state mapping used:\n"
              "  old state -> f(old state) -> state after beginUpdate. --follow S: then prints each phase the\n"
              "  vehicle reports (old_stopped, reconfigured, new_started) and waits up to S s for the new\n"
              "  mission to start (exit 4 if it does not).\n"
              "  When the vehicle runs an update's C', UPD names that update as oldController (a chain, see\n"
              "  docs/dcu.md): the chain the vehicle flew is taken from the cache (every update published is\n"
              "  cached), checked against the model, and the vehicle accepts the update once the running one\n"
              "  completed (else it refuses: update_in_transition).\n" +
                  std::string(kSigningUsage) + kModelUsage +
                  "  Every controllable action of C' must be performed by a module (bound) or be logical (the modules\n"
                  "  file's \"logical\" patterns; without --modules, those the running controller takes unbound; the\n"
                  "  DCU actions beginUpdate, stopOldSpec, reconfigure, startNewSpec always are), else it is refused.\n"
                  "  A C' that can cycle forever through actions that take no time on board gets a warning;\n"
                  "  --strict refuses it (as for deploy).\n"
                  "  Exit 0 hot-swapped, 1 model/synthesis/cache error or an action no module performs, 3 rejected\n"
                  "  (reason printed), 4 no answer, 2 usage.",
              in_plugin("update")},
      Command{
          "serve", "serve the live view of the fleet in a browser (map, status, update phases, events, actions)",
          "serve [--port 8080] [--domain N] [--bind ADDR] [--key KEY.pem] [--mission M.json ...]\n"
          "                        [--cache DIR] [--timeout S]\n"
          "  Serves a page at http://ADDR:PORT/ (ADDR default 127.0.0.1; --port 0 takes any free port, printed)\n"
          "  that shows every vehicle heard on the DDS domain, live: its position and trail on the map of its\n"
          "  mission (the grid, blocked cells, the no-fly and goal cells of the mission and of each update),\n"
          "  the running controller and its state, the mode, the update phase and the DCU steps flown,\n"
          "  battery, and the event log (discrete events and actions, hot-swaps, phases, fallbacks, the\n"
          "  operator's actions and the vehicle's answers). The page, its script and style are in the\n"
          "  binary; nothing is fetched from elsewhere. Each --mission file (docs/discretizer.md) is\n"
          "  discretised at start (errors name the field) and offered for deploy and update.\n"
          "  From the page the operator deploys a mission (or MODEL --controller NAME [--modules]), publishes\n"
          "  its update and sends commands (hold, resume, rtl, land, abort, start): the same code as\n"
          "  `ama-ground deploy`, `update` and `command`, signed with --key (default $AMA_SIGNING_KEY), deploy\n"
          "  and update waiting up to S seconds (default 20) for each answer, commands half of it.\n"
          "  Endpoints: GET /api/state (JSON); POST /api/deploy {\"vehicle\", \"mission\" | \"model\",\n"
          "  \"controller\"[, \"modules\"][, \"replace\"]}, POST /api/update {\"vehicle\", \"mission\"[, \"update\"] "
          "|\n"
          "  \"model\", \"controller\"[, \"modules\"]}, POST /api/command {\"vehicle\", \"command\"[, \"argument\"]}.\n"
          "  A bad request is refused with HTTP 400 and {\"error\": reason}; a vehicle's refusal is 409, no\n"
          "  answer 504, a model or synthesis error 422. Runs until SIGINT / SIGTERM.\n"
          "  Exit 0 when stopped, 1 a port in use or a bad mission file, 2 usage.",
          in_plugin("serve")},
      Command{
          "upload", "publish a controller file to a vehicle and wait for its ack",
          "upload FILE --vehicle ID [--timeout S] [--domain N] [--unchecked] [--signing-key KEY.pem | --unsigned]\n\n"
          "Publishes the controller in FILE (the format of docs/controller-format.md) to\n"
          "vehicle ID and waits up to S seconds (default 10) for its acknowledgement.\n"
          "The file is validated first; --unchecked sends it as it stands (to test a vehicle's checks).\n" +
              std::string(kSigningUsage) +
              "  --unsigned sends it without a signature (to test that vehicles refuse it).\n"
              "Exit 0 accepted, 3 rejected (reason printed), 4 no answer, 1 bad file, 2 usage.",
          in_plugin("upload")},
      Command{"watch", "show a vehicle's status, discrete events and position live",
              "watch --vehicle ID [--duration S] [--domain N] [--position-period S] [--quiet-position]\n"
              "                        [--until-done] [--png FILE.png|FILE.svg (--mission MISSION.json |\n"
              "                        --modules modules.json) [--no-fly-old CELLS] [--no-fly-new CELLS]\n"
              "                        [--marks NAMES]]\n"
              "  Prints every status change, every discrete action and event the vehicle executes (each once,\n"
              "  in order, including those of a link cut, fetched when it heals; a \"gap\" line names any that\n"
              "  were older than the vehicle's last 4096), and its\n"
              "  position every S seconds of vehicle time (default 1), for --duration seconds (default: until\n"
              "  interrupted; --until-done stops when the mission is over). With --png, writes the picture\n"
              "  `ama-ground render` draws (see its help) of what was seen: the path in its segments over the\n"
              "  mission file's grid and zones (--mission) or the grid of modules.json's grid_motion module,\n"
              "  the update's markers, a square where each action named in --marks happened (comma-separated\n"
              "  base names, default grab,release,red_found; \"\" for none), height and battery over time.\n"
              "  Exit 0 when the vehicle was heard, 4 when not (\"no vehicle ID heard\" is printed).",
              in_plugin("watch")}};
}

[[maybe_unused]] const bool registered = [] {
  for (auto& c : station_commands()) registry().push_back(std::move(c));
  return true;
}();

}  // namespace
}  // namespace ama::cli
