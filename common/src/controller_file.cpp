#include "ama/common/controller_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ama/common/json_input.hpp"

namespace ama {
namespace {

using nlohmann::json;

void append_json_string(std::string& out, std::string_view s) {
  out.push_back('"');
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
}

void append_controller_body(std::string& out, const Controller& c, const std::string& indent) {
  out += indent + "\"id\": ";
  append_json_string(out, c.id().value);
  out += ",\n" + indent + "\"name\": ";
  append_json_string(out, c.name());
  out += ",\n" + indent + "\"hash\": ";
  append_json_string(out, c.hash());
  out += ",\n" + indent + "\"actions\": [";
  for (LabelId l = 0; l < c.alphabet().size(); ++l) {
    out += l ? ",\n" + indent + "  {\"name\": " : "\n" + indent + "  {\"name\": ";
    append_json_string(out, c.alphabet().name(l));
    out += c.controllable(l) ? ", \"controllable\": true}" : ", \"controllable\": false}";
  }
  out += "\n" + indent + "],\n" + indent + "\"states\": " + std::to_string(c.lts().num_states());
  out += ",\n" + indent + "\"initial\": " + std::to_string(c.lts().initial());
  out += ",\n" + indent + "\"transitions\": [";
  bool first = true;
  const auto& lts = c.lts();
  for (StateId s = 0; s < lts.num_states(); ++s) {
    for (const auto& e : lts.out(s)) {
      out += first ? "\n" + indent + "  [" : ",\n" + indent + "  [";
      first = false;
      out += std::to_string(s);
      out += ", ";
      out += std::to_string(e.label);
      out += ", ";
      out += std::to_string(e.target);
      out += "]";
    }
  }
  out += "\n" + indent + "],\n" + indent + "\"bindings\": [";
  for (std::size_t i = 0; i < c.bindings().size(); ++i) {
    out += i ? ", {\"action\": " : "{\"action\": ";
    append_json_string(out, c.bindings()[i].action);
    out += ", \"module\": ";
    append_json_string(out, c.bindings()[i].module);
    out += "}";
  }
  out += "]";
}

struct Invalid {
  std::string reason;
};

const json& field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw Invalid{std::string("missing field '") + key + "'"};
  return *it;
}
std::uint32_t index_field(const json& v, const char* what, std::uint64_t limit) {
  if (!v.is_number_unsigned()) throw Invalid{std::string(what) + " must be a non-negative integer"};
  const auto x = v.get<std::uint64_t>();
  if (x >= limit)
    throw Invalid{std::string(what) + " " + std::to_string(x) + " out of range (< " + std::to_string(limit) + ")"};
  return static_cast<std::uint32_t>(x);
}
const std::string& string_field(const json& j, const char* key) {
  const auto& v = field(j, key);
  if (!v.is_string()) throw Invalid{std::string("field '") + key + "' must be a string"};
  return v.get_ref<const std::string&>();
}

Controller controller_from_object(const json& j) {
  if (!j.is_object()) throw Invalid{"controller must be a JSON object"};
  const auto& name = string_field(j, "name");
  const auto& id = string_field(j, "id");
  const auto& hash = string_field(j, "hash");
  const auto& actions = field(j, "actions");
  if (!actions.is_array()) throw Invalid{"'actions' must be an array"};
  Alphabet alphabet;
  std::vector<bool> controllable;
  for (const auto& a : actions) {
    if (!a.is_object()) throw Invalid{"each action must be an object"};
    const auto& an = string_field(a, "name");
    if (an.empty()) throw Invalid{"action with an empty name"};
    const auto& cf = field(a, "controllable");
    if (!cf.is_boolean()) throw Invalid{"'controllable' of action '" + an + "' must be true or false"};
    if (alphabet.find(an)) throw Invalid{"action '" + an + "' listed twice"};
    alphabet.intern(an);
    controllable.push_back(cf.get<bool>());
  }
  const auto num_states = index_field(field(j, "states"), "'states'", kMaxControllerStates + 1);
  const auto& transitions = field(j, "transitions");
  if (!transitions.is_array()) throw Invalid{"'transitions' must be an array"};
  if (auto size = check_controller_size(num_states, alphabet.size(), transitions.size()); !size)
    throw Invalid{size.reason()};
  const auto initial = index_field(field(j, "initial"), "initial state", num_states);
  LtsBuilder b(num_states);
  b.set_initial(initial);
  for (std::size_t i = 0; i < alphabet.size(); ++i) b.add_label(static_cast<LabelId>(i));
  for (const auto& t : transitions) {
    if (!t.is_array() || t.size() != 3) throw Invalid{"each transition must be [source, action, target]"};
    const auto s = index_field(t[0], "transition source", num_states);
    const auto l = index_field(t[1], "transition action", alphabet.size());
    const auto d = index_field(t[2], "transition target (dangling)", num_states);
    b.add_transition(s, l, d);
  }
  std::vector<ActionBinding> bindings;
  if (auto it = j.find("bindings"); it != j.end()) {
    if (!it->is_array()) throw Invalid{"'bindings' must be an array"};
    for (const auto& bd : *it) {
      if (!bd.is_object()) throw Invalid{"each binding must be an object"};
      bindings.push_back({string_field(bd, "action"), string_field(bd, "module")});
    }
  }
  auto made = Controller::make(name, std::move(alphabet), std::move(controllable), std::move(b).build(),
                               std::move(bindings), id);
  if (!made) throw Invalid{made.reason()};
  if (made.value().hash() != hash)
    throw Invalid{"hash mismatch: file says " + hash + ", content is " + made.value().hash()};
  return std::move(made).value();
}

void check_header(const json& j, const char* format) {
  if (!j.is_object()) throw Invalid{"document must be a JSON object"};
  if (string_field(j, "format") != format)
    throw Invalid{std::string("not an ") + format + " document (format '" + string_field(j, "format") + "')"};
  const auto& v = field(j, "schema_version");
  if (!v.is_number_integer() || v.get<std::int64_t>() != kControllerFileVersion)
    throw Invalid{"unknown schema_version " + v.dump() + " (this build reads " +
                  std::to_string(kControllerFileVersion) + ")"};
}

}  // namespace

std::string controller_to_json(const Controller& c) {
  std::string out;
  out.reserve(256 + c.lts().num_transitions() * 20);
  out +=
      "{\n  \"format\": \"ama-controller\",\n  \"schema_version\": " + std::to_string(kControllerFileVersion) + ",\n";
  append_controller_body(out, c, "  ");
  out += "\n}\n";
  return out;
}

Result<Controller> controller_from_json(std::string_view text) {
  try {
    const json j = json_input::parse(text);
    check_header(j, "ama-controller");
    return controller_from_object(j);
  } catch (const json_input::InputError& e) {
    return Failure{e.what()};
  } catch (const json::exception& e) {
    return Failure{std::string("malformed JSON: ") + e.what()};
  } catch (const Invalid& e) {
    return Failure{e.reason};
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
}

std::string update_to_json(const ControllerUpdate& u) {
  std::string out;
  out.reserve(512 + u.update_controller.lts().num_transitions() * 20 + u.state_map.size() * 8);
  out += "{\n  \"format\": \"ama-update\",\n  \"schema_version\": " + std::to_string(kControllerFileVersion) + ",\n";
  out += "  \"update_id\": ";
  append_json_string(out, u.update_id);
  out += ",\n  \"old_controller_id\": ";
  append_json_string(out, u.old_controller_id.value);
  out += ",\n  \"old_controller_hash\": ";
  append_json_string(out, u.old_controller_hash);
  out += ",\n  \"modules_bind\": [";
  for (std::size_t i = 0; i < u.modules_bind.size(); ++i) {
    if (i) out += ", ";
    append_json_string(out, u.modules_bind[i]);
  }
  out += "],\n  \"modules_unbind\": [";
  for (std::size_t i = 0; i < u.modules_unbind.size(); ++i) {
    if (i) out += ", ";
    append_json_string(out, u.modules_unbind[i]);
  }
  out += "],\n  \"state_map\": [";
  for (std::size_t i = 0; i < u.state_map.size(); ++i) {
    if (i) out += ", ";
    out += std::to_string(u.state_map.targets()[i]);
  }
  out += "],\n  \"controller\": {\n";
  append_controller_body(out, u.update_controller, "    ");
  out += "\n  }\n}\n";
  return out;
}

Result<ControllerUpdate> update_from_json(std::string_view text) {
  try {
    const json j = json_input::parse(text);
    check_header(j, "ama-update");
    ControllerUpdate u;
    u.update_id = string_field(j, "update_id");
    u.old_controller_id.value = string_field(j, "old_controller_id");
    u.old_controller_hash = string_field(j, "old_controller_hash");
    for (const char* key : {"modules_bind", "modules_unbind"}) {
      const auto& arr = field(j, key);
      if (!arr.is_array()) throw Invalid{std::string("'") + key + "' must be an array"};
      for (const auto& m : arr) {
        if (!m.is_string()) throw Invalid{std::string("'") + key + "' must hold module ids"};
        (std::strcmp(key, "modules_bind") == 0 ? u.modules_bind : u.modules_unbind).push_back(m.get<std::string>());
      }
    }
    u.update_controller = controller_from_object(field(j, "controller"));
    const auto& sm = field(j, "state_map");
    if (!sm.is_array()) throw Invalid{"'state_map' must be an array"};
    std::vector<StateId> targets;
    targets.reserve(sm.size());
    for (const auto& t : sm)
      targets.push_back(index_field(t, "state_map target", u.update_controller.lts().num_states()));
    u.state_map = StateMap(std::move(targets));
    return u;
  } catch (const json_input::InputError& e) {
    return Failure{e.what()};
  } catch (const json::exception& e) {
    return Failure{std::string("malformed JSON: ") + e.what()};
  } catch (const Invalid& e) {
    return Failure{e.reason};
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
}

Result<std::string> read_file(const std::filesystem::path& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; only regular files are read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Failure{"cannot open " + path.string() + ": " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return Failure{"cannot read " + path.string() + ": " + why};
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* what = S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    return Failure{path.string() + " is " + std::string(what) + ", not a regular file"};
  }
  if (static_cast<std::uint64_t>(st.st_size) > kMaxInputFileBytes) {
    ::close(fd);
    return Failure{path.string() + " has " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                   std::to_string(kMaxInputFileBytes) + " for an input file"};
  }
  std::string out;
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < out.size()) {
    const auto n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return Failure{"cannot read " + path.string() + ": " + why};
    }
    if (n == 0) break;  // shorter than it was a moment ago
    done += static_cast<std::size_t>(n);
  }
  out.resize(done);
  ::close(fd);
  return out;
}

Result<bool> write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  auto tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Failure{"cannot create " + tmp.string() + ": " + std::strerror(errno)};
  std::size_t done = 0;
  while (done < content.size()) {
    const auto n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return Failure{"cannot write " + tmp.string() + ": " + why};
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Failure{"cannot sync " + tmp.string() + ": " + why};
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Failure{"cannot rename to " + path.string() + ": " + why};
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

}  // namespace ama
