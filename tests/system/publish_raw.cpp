// Test tool: publishes packages and commands straight onto the wire, bypassing every check of the
// ground station, to exercise the onboard's defences.
// usage: ama_test_publish_raw KIND --vehicle ID --domain N [--signing-key KEY.pem] [--timeout S] [--count N]
//   malformed controller packages (signed with KEY when given, so that they reach the content checks):
//     version | huge-states | dangling | bad-initial | garbage | empty | hash | huge-actions
//   deep-module: a module package whose parameters_json nests arrays 100,000 deep (signed with KEY)
//   attack: a controller, an update, a module and a LAND command for ID, each signed with KEY;
//           prints per message "blocked: <why>" (the local DDS refused the writer), "no answer"
//           or "answered: <ack>"; exit 0 whatever happened (the test reads the vehicle's log)
//   tampered: a signed controller whose signature is then altered; prints the vehicle's answer
//   replay-controller: a signed controller, then the very same sample again; prints both answers
//   replay-update: waits (up to S s) for an update another station publishes to ID, waits for its
//           ack, then publishes that very sample again; prints both answers
//   flood: N unsigned controller packages as fast as possible (for the rate limit); prints how many
//   lying: a signed ~100-byte controller claiming 2^26 states; prints its answer, "refused in N ms"
//           and "vehicle time before T0 after T1" (the vehicle's status time when it was sent, and
//           2 s of wall time after the answer)
//   burst: N signed controller packages from one writer back to back, every second one with a
//           wrong hash; prints "burst: N sent, A answered, D answered twice, K accepted"
//   module-ids: signed module packages whose ids are not valid UTF-8 and 300 characters long,
//           then a controller binding the long one; prints the three answers
//   spoof-status: a status of vehicle ID running controller "Evil@000000000000", for S s; prints
//           "blocked: <why>" or "published"
// Answers print as "answer <what> seq <n>: accepted|rejected: <reason>".
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "ama/common/cli.hpp"
#include "ama/wire/adapter.hpp"
#include "ama/wire/signing.hpp"
#include "ama/wire/topics.hpp"
#include "test_controllers.hpp"

namespace {

using namespace std::chrono_literals;

std::uint64_t clock_sequence() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

struct Wire {
  Wire(std::uint32_t domain, const std::string& vehicle)
      : topics(domain), options{ama::wire::vehicle_partition(vehicle), 0} {}
  ama::wire::FleetTopics topics;
  ama::dds::EndpointOptions options;
  std::optional<ama::dds::Reader<ama_wire_PackageAck>> acks;
  std::optional<ama::dds::Reader<ama_wire_CommandAck>> command_acks;
  void listen() {
    acks.emplace(topics.package_ack, options);
    command_acks.emplace(topics.command_ack, options);
  }
  // The vehicle's answer to sequence number `seq` within `timeout`, as text; nullopt: none.
  std::optional<std::string> answer(std::uint64_t seq, std::chrono::milliseconds timeout, bool command = false) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::optional<std::string> out;
    while (!out && std::chrono::steady_clock::now() < deadline) {
      if (command) {
        (void)command_acks->wait(100ms);
        command_acks->take([&](const ama_wire_CommandAck& a) {
          if (a.command_id == seq)
            out = std::string(a.result == ama_wire_ACK_ACCEPTED ? "accepted: " : "rejected: ") +
                  ama::wire::from_wire_str(a.reason);
        });
      } else {
        (void)acks->wait(100ms);
        acks->take([&](const ama_wire_PackageAck& a) {
          if (a.sequence_number == seq)
            out = std::string(a.result == ama_wire_ACK_ACCEPTED ? "accepted: " : "rejected: ") +
                  ama::wire::from_wire_str(a.reason);
        });
      }
    }
    return out;
  }
};

void print_answer(const std::string& what, std::uint64_t seq, const std::optional<std::string>& a) {
  std::cout << "answer " << what << " seq " << seq << ": " << (a ? *a : "no answer") << std::endl;
}

template <class M>
void sign_if(M& m, const std::shared_ptr<ama::signing::PrivateKey>& key, ama::wire::SignatureStorage& s) {
  if (key) ama::wire::sign_message(m, *key, s);
}

int deep_module(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key) {
  ama::dds::Writer<ama_wire_ModulePackage> writer(w.topics.module, w.options);
  const std::string deep = "{\"cells\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  ama::wire::OutgoingModulePackage mp({"deep", "grid_motion", deep, {}}, vehicle, clock_sequence());
  auto m = mp.message();
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  writer.write(m);
  std::this_thread::sleep_for(1500ms);
  std::cout << "published deep-module\n";
  return 0;
}

int malformed(const std::string& kind, Wire& w, const std::string& vehicle,
              const std::shared_ptr<ama::signing::PrivateKey>& key) {
  ama::dds::Writer<ama_wire_ControllerPackage> writer(w.topics.controller, w.options);
  const auto c = ama::test::patrol_controller(3);
  ama::wire::OutgoingControllerPackage pkg(c, vehicle, clock_sequence());
  auto m = pkg.message();
  std::string garbage_hash;
  std::vector<ama_wire_Transition> garbage_transitions;
  std::vector<ama_wire_Action> garbage_actions;
  std::vector<std::string> action_names;
  std::mt19937 rng(7);
  if (kind == "version") {
    m.schema_version = 77;
  } else if (kind == "huge-states") {
    m.controller.num_states = 0xfffffff0u;
  } else if (kind == "dangling") {
    garbage_transitions = {{0, 0, 1}, {1, 1, 2}, {2, 0, 999999}};
    m.controller.transitions = {3, 3, garbage_transitions.data(), false};
  } else if (kind == "bad-initial") {
    m.controller.initial_state = m.controller.num_states;
  } else if (kind == "garbage") {
    for (int i = 0; i < 5000; ++i)
      garbage_transitions.push_back(
          {static_cast<std::uint32_t>(rng()), static_cast<std::uint32_t>(rng()), static_cast<std::uint32_t>(rng())});
    m.controller.transitions = {5000, 5000, garbage_transitions.data(), false};
    for (int i = 0; i < 64; ++i) garbage_hash.push_back(static_cast<char>(1 + rng() % 255));
    m.controller.hash = ama::wire::wire_str(garbage_hash);
    m.controller.num_states = static_cast<std::uint32_t>(rng());
  } else if (kind == "empty") {
    m.controller.num_states = 0;
    m.controller.actions = {0, 0, nullptr, false};
    m.controller.transitions = {0, 0, nullptr, false};
  } else if (kind == "hash") {
    garbage_hash = "sha256:" + std::string(64, '0');
    m.controller.hash = ama::wire::wire_str(garbage_hash);
  } else if (kind == "huge-actions") {
    for (int i = 0; i < 200000; ++i) action_names.push_back("a" + std::to_string(i % 10));  // duplicates
    for (auto& n : action_names) garbage_actions.push_back({ama::wire::wire_str(n), true});
    m.controller.actions = {static_cast<std::uint32_t>(garbage_actions.size()),
                            static_cast<std::uint32_t>(garbage_actions.size()), garbage_actions.data(), false};
  } else {
    throw ama::cli::UsageError("unknown KIND " + kind);
  }
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  writer.write(m);
  // Keep the writer alive long enough for the transient-local sample to reach the onboard.
  std::this_thread::sleep_for(1500ms);
  std::cout << "published " << kind << "\n";
  return 0;
}

// Creates a writer and publishes one message, or says why the local DDS refused.
template <class T, class M>
std::optional<std::string> try_publish(ama::dds::Topic<T>& topic, const ama::dds::EndpointOptions& o, const M& m,
                                       std::vector<std::unique_ptr<ama::dds::Writer<T>>>& keep) {
  try {
    keep.push_back(std::make_unique<ama::dds::Writer<T>>(topic, o));
    keep.back()->write(m);
    return std::nullopt;
  } catch (const ama::dds::DdsError& e) {
    return std::string(e.what());
  }
}

int attack(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key,
           std::chrono::milliseconds timeout) {
  try {
    w.listen();
  } catch (const ama::dds::DdsError& e) {
    std::cout << "cannot listen for answers: " << e.what() << std::endl;
  }
  std::vector<std::unique_ptr<ama::dds::Writer<ama_wire_ControllerPackage>>> cw;
  std::vector<std::unique_ptr<ama::dds::Writer<ama_wire_UpdatePackage>>> uw;
  std::vector<std::unique_ptr<ama::dds::Writer<ama_wire_ModulePackage>>> mw;
  std::vector<std::unique_ptr<ama::dds::Writer<ama_wire_Command>>> kw;
  const auto evil = ama::test::patrol_controller(2, "Evil");
  ama::wire::SignatureStorage s1, s2, s3, s4;
  ama::wire::OutgoingControllerPackage cp(evil, vehicle, clock_sequence());
  auto c = cp.message();
  sign_if(c, key, s1);
  ama::ControllerUpdate u{"evil-update", {"x"}, "sha256:x", evil, ama::StateMap({0, 0, 0, 0, 0, 0, 0, 0}), {}, {}};
  ama::wire::OutgoingUpdatePackage up(u, vehicle, clock_sequence());
  auto um = up.message();
  sign_if(um, key, s2);
  ama::wire::OutgoingModulePackage mp({"evil", "grid_motion", "{}", {}}, vehicle, clock_sequence());
  auto mm = mp.message();
  sign_if(mm, key, s3);
  std::string vid = vehicle, arg;
  ama_wire_Command land{};
  land.vehicle_id = ama::wire::wire_str(vid);
  land.schema_version = ama::wire::kSchemaVersion;
  land.command_id = clock_sequence();
  land.kind = ama_wire_CMD_LAND;
  land.argument = ama::wire::wire_str(arg);
  sign_if(land, key, s4);
  struct Attempt {
    std::string what;
    std::uint64_t seq;
    std::optional<std::string> blocked;
    bool command;
  };
  std::vector<Attempt> attempts;
  attempts.push_back({"controller", c.sequence_number, try_publish(w.topics.controller, w.options, c, cw), false});
  attempts.push_back({"update", um.sequence_number, try_publish(w.topics.update, w.options, um, uw), false});
  attempts.push_back({"module", mm.sequence_number, try_publish(w.topics.module, w.options, mm, mw), false});
  attempts.push_back({"land", land.command_id, try_publish(w.topics.command, w.options, land, kw), true});
  // Commands are volatile: repeat LAND for a while in case a reader matches late.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (auto& a : attempts) {
    if (a.blocked) {
      std::cout << "blocked " << a.what << ": " << *a.blocked << std::endl;
      continue;
    }
    std::optional<std::string> ans;
    while (!ans && std::chrono::steady_clock::now() < deadline) {
      if (a.command && !kw.empty()) kw.back()->write(land);
      if (w.acks)
        ans = w.answer(a.seq, 500ms, a.command);
      else
        std::this_thread::sleep_for(500ms);
    }
    print_answer(a.what, a.seq, ans);
  }
  return 0;
}

int tampered(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key,
             std::chrono::milliseconds timeout) {
  if (!key) throw ama::cli::UsageError("tampered needs --signing-key");
  w.listen();
  ama::dds::Writer<ama_wire_ControllerPackage> writer(w.topics.controller, w.options);
  ama::wire::OutgoingControllerPackage pkg(ama::test::patrol_controller(4, "Tampered"), vehicle, clock_sequence());
  auto m = pkg.message();
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  s.signature[5] ^= 0x20;
  writer.write(m);
  print_answer("tampered", m.sequence_number, w.answer(m.sequence_number, timeout));
  return 0;
}

int replay_controller(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key,
                      std::chrono::milliseconds timeout) {
  if (!key) throw ama::cli::UsageError("replay-controller needs --signing-key");
  w.listen();
  ama::wire::OutgoingControllerPackage pkg(ama::test::patrol_controller(3, "Replayed"), vehicle, clock_sequence());
  auto m = pkg.message();
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  {
    ama::dds::Writer<ama_wire_ControllerPackage> first(w.topics.controller, w.options);
    first.write(m);
    print_answer("original", m.sequence_number, w.answer(m.sequence_number, timeout));
  }
  ama::dds::Writer<ama_wire_ControllerPackage> again(w.topics.controller, w.options);
  again.write(m);
  print_answer("replay", m.sequence_number, w.answer(m.sequence_number, timeout));
  return 0;
}

int replay_update(Wire& w, std::chrono::milliseconds timeout) {
  w.listen();
  ama::dds::EndpointOptions inbox = w.options;
  inbox.inbox = 16;
  ama::dds::Reader<ama_wire_UpdatePackage> updates(w.topics.update, inbox);
  ama::dds::Writer<ama_wire_UpdatePackage> writer(w.topics.update, w.options);
  // The replay must reach the vehicle: its reader matched first (with DDS Security the handshake
  // can take seconds on a loaded machine, and a sample written before that is never delivered).
  if (!writer.wait_for_readers(1, timeout)) {
    std::cout << "no vehicle reader matched the replay writer" << std::endl;
    return 1;
  }
  std::cout << "listening for an update" << std::endl;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool done = false;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    (void)updates.wait(200ms);
    updates.take([&](const ama_wire_UpdatePackage& u) {
      if (done) return;
      done = true;
      const std::uint64_t seq = u.sequence_number;
      std::cout << "captured update " << ama::wire::from_wire_str(u.update_id) << " seq " << seq << std::endl;
      print_answer("original", seq, w.answer(seq, timeout));
      writer.write(u);  // the very sample, signature and all
      print_answer("replay", seq, w.answer(seq, timeout));
    });
  }
  if (!done) std::cout << "no update seen" << std::endl;
  return done ? 0 : 1;
}

int flood(Wire& w, const std::string& vehicle, int count) {
  ama::dds::Writer<ama_wire_ControllerPackage> writer(w.topics.controller, w.options);
  ama::wire::OutgoingControllerPackage pkg(ama::test::patrol_controller(2, "Flood"), vehicle, 1);
  auto m = pkg.message();
  (void)writer.wait_for_readers(1, 10s);
  for (int i = 0; i < count; ++i) {
    m.sequence_number = clock_sequence();
    writer.write(m);
  }
  std::this_thread::sleep_for(1500ms);
  std::cout << "flooded " << count << std::endl;
  return 0;
}

// The vehicle's latest status time within `timeout`, or -1.
double status_time(ama::dds::Reader<ama_wire_OnboardStatus>& r, std::chrono::milliseconds timeout) {
  double t = -1;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    (void)r.wait(100ms);
    r.take([&](const ama_wire_OnboardStatus& st) { t = std::max(t, st.time); }, 64);
    if (t >= 0) break;
  }
  return t;
}

int lying(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key,
          std::chrono::milliseconds timeout) {
  w.listen();
  ama::dds::Reader<ama_wire_OnboardStatus> status(w.topics.status, w.options);
  ama::dds::Writer<ama_wire_ControllerPackage> writer(w.topics.controller, w.options);
  (void)writer.wait_for_readers(1, 10s);
  ama::wire::OutgoingControllerPackage pkg(ama::test::patrol_controller(2, "Liar"), vehicle, clock_sequence());
  auto m = pkg.message();
  m.controller.num_states = 1u << 26;
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  const double before = status_time(status, timeout);
  const auto t0 = std::chrono::steady_clock::now();
  writer.write(m);
  const auto ans = w.answer(m.sequence_number, timeout);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
  print_answer("lying", m.sequence_number, ans);
  std::cout << "refused in " << ms << " ms" << std::endl;
  std::this_thread::sleep_for(2s);
  status.take([](const ama_wire_OnboardStatus&) {}, 4096);  // older samples
  const double after = status_time(status, timeout);
  std::cout << "vehicle time before " << before << " after " << after << std::endl;
  return 0;
}

int burst(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key, int count,
          std::chrono::milliseconds timeout) {
  if (!key) throw ama::cli::UsageError("burst needs --signing-key");
  w.listen();
  ama::dds::Writer<ama_wire_ControllerPackage> writer(w.topics.controller, w.options);
  (void)writer.wait_for_readers(1, 10s);
  std::map<std::uint64_t, int> answers;
  std::set<std::uint64_t> sent;
  int accepted = 0;
  const std::string wrong = "sha256:" + std::string(64, '0');
  for (int i = 0; i < count; ++i) {
    ama::wire::OutgoingControllerPackage pkg(ama::test::patrol_controller(3 + i, "Burst"), vehicle, clock_sequence());
    auto m = pkg.message();
    if (i % 2 == 1) m.controller.hash = ama::wire::wire_str(wrong);
    ama::wire::SignatureStorage s;
    sign_if(m, key, s);
    writer.write(m);
    sent.insert(m.sequence_number);
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    (void)w.acks->wait(100ms);
    w.acks->take(
        [&](const ama_wire_PackageAck& a) {
          if (!sent.count(a.sequence_number)) return;
          if (answers[a.sequence_number]++ == 0 && a.result == ama_wire_ACK_ACCEPTED) ++accepted;
        },
        4096);
    if (answers.size() == sent.size()) {
      std::this_thread::sleep_for(1s);  // a second answer to any of them would come now
      w.acks->take(
          [&](const ama_wire_PackageAck& a) {
            if (sent.count(a.sequence_number)) ++answers[a.sequence_number];
          },
          4096);
      break;
    }
  }
  int twice = 0;
  for (const auto& [seq, n] : answers) twice += n > 1 ? 1 : 0;
  std::cout << "burst: " << count << " sent, " << answers.size() << " answered, " << twice << " answered twice, "
            << accepted << " accepted" << std::endl;
  return 0;
}

int module_ids(Wire& w, const std::string& vehicle, const std::shared_ptr<ama::signing::PrivateKey>& key,
               std::chrono::milliseconds timeout) {
  w.listen();
  ama::dds::Writer<ama_wire_ModulePackage> modules(w.topics.module, w.options);
  ama::dds::Writer<ama_wire_ControllerPackage> controllers(w.topics.controller, w.options);
  (void)modules.wait_for_readers(1, 10s);
  (void)controllers.wait_for_readers(1, 10s);
  const std::string long_id(300, 'm');
  const std::string params = R"({"takeoff_altitude": 5})";
  for (const std::string& id : {std::string("flight\xff\xfe"), long_id}) {
    ama::wire::OutgoingModulePackage pkg({id, "flight", params, {}}, vehicle, clock_sequence());
    auto m = pkg.message();
    ama::wire::SignatureStorage s;
    sign_if(m, key, s);
    modules.write(m);
    print_answer(id.size() > 64 ? "module-long-id" : "module-bad-utf8", m.sequence_number,
                 w.answer(m.sequence_number, timeout));
  }
  const auto p = ama::test::patrol_controller(2, "Bound");
  std::vector<bool> flags;
  for (ama::LabelId l = 0; l < p.alphabet().size(); ++l) flags.push_back(p.controllable(l));
  auto bound = ama::Controller::make(p.name(), p.alphabet(), flags, p.lts(), {{p.alphabet().name(0), long_id}});
  if (!bound) throw std::runtime_error(bound.reason());
  ama::wire::OutgoingControllerPackage pkg(bound.value(), vehicle, clock_sequence());
  auto m = pkg.message();
  ama::wire::SignatureStorage s;
  sign_if(m, key, s);
  controllers.write(m);
  print_answer("controller-binding-long-id", m.sequence_number, w.answer(m.sequence_number, timeout));
  return 0;
}

int spoof_status(Wire& w, const std::string& vehicle, std::chrono::milliseconds timeout) {
  std::unique_ptr<ama::dds::Writer<ama_wire_OnboardStatus>> writer;
  try {
    writer = std::make_unique<ama::dds::Writer<ama_wire_OnboardStatus>>(w.topics.status, w.options);
  } catch (const ama::dds::DdsError& e) {
    std::cout << "blocked: " << e.what() << std::endl;
    return 0;
  }
  std::string vid = vehicle, id = "Evil@000000000000", hash = "sha256:" + std::string(64, 'e'), none;
  ama_wire_OnboardStatus st{};
  st.vehicle_id = ama::wire::wire_str(vid);
  st.schema_version = ama::wire::kSchemaVersion;
  st.mode = ama_wire_MODE_RUNNING;
  st.controller_id = ama::wire::wire_str(id);
  st.controller_hash = ama::wire::wire_str(hash);
  st.update_id = ama::wire::wire_str(none);
  st.last_error = ama::wire::wire_str(none);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    st.time = 1e6;
    writer->write(st);
    std::this_thread::sleep_for(100ms);
  }
  std::cout << "published" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ama::cli::Args args(std::vector<std::string>(argv + 1, argv + argc),
                        {"--vehicle", "--domain", "--signing-key", "--timeout", "--count"}, {});
    if (args.positionals().size() != 1) throw ama::cli::UsageError("expected KIND");
    const std::string kind = args.positionals()[0];
    const std::string vehicle = args.required("--vehicle");
    std::shared_ptr<ama::signing::PrivateKey> key;
    if (auto k = args.value("--signing-key")) {
      auto loaded = ama::signing::PrivateKey::load(*k);
      if (!loaded) throw std::runtime_error(loaded.reason());
      key = std::make_shared<ama::signing::PrivateKey>(std::move(loaded).value());
    }
    const auto timeout = std::chrono::milliseconds(static_cast<long>(args.number_or("--timeout", 10) * 1000));
    Wire w(static_cast<std::uint32_t>(args.number_or("--domain", 0)), vehicle);
    if (kind == "attack") return attack(w, vehicle, key, timeout);
    if (kind == "tampered") return tampered(w, vehicle, key, timeout);
    if (kind == "replay-controller") return replay_controller(w, vehicle, key, timeout);
    if (kind == "replay-update") return replay_update(w, timeout);
    if (kind == "spoof-status") return spoof_status(w, vehicle, timeout);
    if (kind == "deep-module") return deep_module(w, vehicle, key);
    if (kind == "lying") return lying(w, vehicle, key, timeout);
    if (kind == "burst") return burst(w, vehicle, key, static_cast<int>(args.number_or("--count", 20)), timeout);
    if (kind == "module-ids") return module_ids(w, vehicle, key, timeout);
    if (kind == "flood") return flood(w, vehicle, static_cast<int>(args.number_or("--count", 1000)));
    return malformed(kind, w, vehicle, key);
  } catch (const ama::cli::UsageError& e) {
    std::cerr << "ama_test_publish_raw: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ama_test_publish_raw: " << e.what() << "\n";
    return 2;
  }
}
