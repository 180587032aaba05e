#include "ama/common/controller_binary.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <utility>
#include <vector>

#include "ama/common/controller_file.hpp"
#include "ama/common/huge_pages.hpp"
#include "ama/common/sha256.hpp"

namespace ama {
namespace {

// Layout (all integers little-endian; docs/controller-format.md, "Binary form"):
//   magic[8] u32 version u32 reserved(0) u64 file_size
//   update only: str update_id, str old_controller_id, str old_controller_hash,
//                u32 n + str[n] modules_bind, u32 n + str[n] modules_unbind, u32 n + u32[n] state_map
//   str id, str name, str hash
//   u32 actions, u32 states, u32 initial, u32 transitions, u32 modules, u32 bindings
//   u8[actions] controllable (0/1), u32[actions] name ends, u8[ends.back()] names
//   u32[states + 1] offsets, (u32 label, u32 target)[transitions]
//   str[modules] module ids, (u32 action, u32 module)[bindings]
//   u8[32] SHA-256 of every byte before it but the flags, names and CSR arrays (which the
//          controller hash covers: the two together cover every byte)
// str = u32 length + bytes.
constexpr std::size_t kHeaderBytes = 24;
constexpr std::size_t kDigestBytes = 32;
constexpr std::uint32_t kMaxStringBytes = 1u << 20;  // ids, names, module ids, each

struct Invalid {
  std::string reason;
};

void to_little_endian(std::uint32_t* v, std::size_t n) {
  if constexpr (std::endian::native != std::endian::little)
    for (std::size_t i = 0; i < n; ++i) v[i] = __builtin_bswap32(v[i]);
}

// ---- writing ----

class Writer {
 public:
  explicit Writer(std::size_t reserve) { out_.reserve(reserve); }
  void bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  void u32(std::uint32_t v) {
    const char b[4] = {static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 24)};
    out_.append(b, 4);
  }
  void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v));
    u32(static_cast<std::uint32_t>(v >> 32));
  }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_.append(s);
  }
  /// An array of uint32 (or of structs of uint32 fields), as little-endian words.
  void words(const void* p, std::size_t count) {
    if constexpr (std::endian::native == std::endian::little) {
      bytes(p, count * 4);
    } else {
      const auto* w = static_cast<const std::uint32_t*>(p);
      for (std::size_t i = 0; i < count; ++i) u32(w[i]);
    }
  }
  std::string& out() { return out_; }
  /// The bytes written between skip_begin() and skip_end() are left out of the closing digest.
  void skip_begin() { skipped_.emplace_back(out_.size(), out_.size()); }
  void skip_end() { skipped_.back().second = out_.size(); }
  [[nodiscard]] const std::vector<std::pair<std::size_t, std::size_t>>& skipped() const { return skipped_; }

 private:
  std::string out_;
  std::vector<std::pair<std::size_t, std::size_t>> skipped_;
};

static_assert(sizeof(Edge) == 8 && sizeof(BindingIndex) == 8);

void write_header(Writer& w, std::string_view magic) {
  w.bytes(magic.data(), magic.size());
  w.u32(kBinaryFormatVersion);
  w.u32(0);
  w.u64(0);  // file size, patched at the end
}

void write_controller(Writer& w, const Controller& c) {
  w.str(c.id().value);
  w.str(c.name());
  w.str(c.hash());
  const auto& names = c.alphabet().names();
  const auto& lts = c.lts();
  w.u32(static_cast<std::uint32_t>(names.size()));
  w.u32(static_cast<std::uint32_t>(lts.num_states()));
  w.u32(lts.initial());
  w.u32(static_cast<std::uint32_t>(lts.num_transitions()));
  w.u32(static_cast<std::uint32_t>(c.binding_modules().size()));
  w.u32(static_cast<std::uint32_t>(c.binding_index().size()));
  // Flags, label table, names, offsets and transitions: what the controller hash covers.
  w.skip_begin();
  std::string flags(names.size(), '\0');
  for (std::size_t l = 0; l < names.size(); ++l) flags[l] = c.controllable(static_cast<LabelId>(l)) ? 1 : 0;
  w.bytes(flags.data(), flags.size());
  std::vector<std::uint32_t> ends(names.size());
  std::uint32_t end = 0;
  for (std::size_t l = 0; l < names.size(); ++l) ends[l] = end += static_cast<std::uint32_t>(names[l].size());
  w.words(ends.data(), ends.size());
  for (const auto& n : names) w.bytes(n.data(), n.size());
  w.words(lts.offsets().data(), lts.offsets().size());
  w.words(lts.edges().data(), 2 * lts.edges().size());
  w.skip_end();
  for (const auto& m : c.binding_modules()) w.str(m);
  w.words(c.binding_index().data(), 2 * c.binding_index().size());
}

std::string finish(Writer& w) {
  std::string& out = w.out();
  const std::uint64_t size = out.size() + kDigestBytes;
  for (int i = 0; i < 8; ++i) out[16 + static_cast<std::size_t>(i)] = static_cast<char>(size >> (8 * i));
  Sha256 h;
  std::size_t from = 0;
  for (const auto& [begin, end] : w.skipped()) {
    h.update(out.data() + from, begin - from);
    from = end;
  }
  h.update(out.data() + from, out.size() - from);
  const auto d = h.digest();
  out.append(reinterpret_cast<const char*>(d.data()), d.size());
  return std::move(out);
}

std::size_t controller_bytes(const Controller& c) {
  std::size_t names = 0;
  for (const auto& n : c.alphabet().names()) names += n.size() + 5;
  return 256 + names + 4 * c.lts().offsets().size() + 8 * c.lts().num_transitions() + 8 * c.binding_index().size();
}

// ---- reading ----

/// Bytes from memory or from a file descriptor, each one counted against the size the file has
/// and fed to the digest; every claim of a count is checked against what is left before anything
/// is allocated for it.
class Reader {
 public:
  Reader(std::string_view bytes) : mem_(bytes.data()), size_(bytes.size()) {}  // NOLINT
  Reader(int fd, std::uint64_t size) : fd_(fd), size_(size) {}

  [[nodiscard]] std::uint64_t remaining() const { return size_ - pos_; }
  [[nodiscard]] std::uint64_t position() const { return pos_; }

  void read(void* dst, std::size_t n, const char* what, bool digest = true) {
    if (n > remaining())
      throw Invalid{std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes at offset " +
                    std::to_string(pos_) + ", " + std::to_string(remaining()) + " are left"};
    if (mem_ != nullptr) {
      if (n > 0) std::memcpy(dst, mem_ + pos_, n);
    } else {
      std::size_t done = 0;
      auto* p = static_cast<char*>(dst);
      while (done < n) {
        const auto r = ::read(fd_, p + done, n - done);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) throw Invalid{std::string("cannot read: ") + std::strerror(errno)};
        if (r == 0)
          throw Invalid{std::string("truncated: the file ended while reading ") + what + " at offset " +
                        std::to_string(pos_ + done)};
        done += static_cast<std::size_t>(r);
      }
    }
    if (digest && n > 0) digest_.update(dst, n);
    pos_ += n;
  }
  std::uint32_t u32(const char* what) {
    std::uint8_t b[4];
    read(b, 4, what);
    return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 | std::uint32_t{b[3]} << 24;
  }
  std::uint64_t u64(const char* what) {
    const std::uint64_t lo = u32(what);
    return lo | std::uint64_t{u32(what)} << 32;
  }
  /// Fails unless `count` items of `each` bytes fit in what is left.
  void need(std::uint64_t count, std::uint64_t each, const char* what) const {
    if (count > remaining() / each)
      throw Invalid{std::string("truncated: ") + what + " claims " + std::to_string(count) + " entries of " +
                    std::to_string(each) + " bytes at offset " + std::to_string(pos_) + ", " +
                    std::to_string(remaining()) + " bytes are left"};
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    if (n > kMaxStringBytes)
      throw Invalid{std::string(what) + " of " + std::to_string(n) + " bytes, more than the limit " +
                    std::to_string(kMaxStringBytes)};
    need(n, 1, what);
    std::string s(n, '\0');
    read(s.data(), n, what);
    return s;
  }
  std::vector<std::string> strings(const char* what) {
    const std::uint32_t n = u32(what);
    need(n, 4, what);
    std::vector<std::string> out;
    out.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) out.push_back(str(what));
    return out;
  }
  /// `count` little-endian uint32 words into `dst`.
  void words(std::uint32_t* dst, std::size_t count, const char* what, bool digest = true) {
    need(count, 4, what);
    read(dst, count * 4, what, digest);
    to_little_endian(dst, count);
  }
  std::array<std::uint8_t, 32> digest() { return digest_.digest(); }

 private:
  const char* mem_ = nullptr;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t pos_ = 0;
  Sha256 digest_;
};

/// The header: magic (which kind), version, size.
void read_header(Reader& r, std::string_view magic, const char* kind) {
  char m[8];
  if (r.remaining() < kHeaderBytes + kDigestBytes)
    throw Invalid{"truncated: " + std::to_string(r.remaining()) + " bytes, too short for a binary " + kind};
  r.read(m, 8, "magic");
  const std::string_view got(m, 8);
  if (got != magic) {
    if (got == kBinaryControllerMagic || got == kBinaryUpdateMagic)
      throw Invalid{std::string("a binary ") + (got == kBinaryControllerMagic ? "controller" : "update") + ", not an " +
                    kind};
    throw Invalid{std::string("not a binary ") + kind + " (unknown magic)"};
  }
  const std::uint32_t version = r.u32("version");
  if (version != kBinaryFormatVersion)
    throw Invalid{"unknown binary format version " + std::to_string(version) + " (this build reads " +
                  std::to_string(kBinaryFormatVersion) + ")"};
  if (const std::uint32_t reserved = r.u32("reserved"); reserved != 0)
    throw Invalid{"reserved header field is " + std::to_string(reserved) + ", not 0"};
  const std::uint64_t size = r.u64("file size");
  const std::uint64_t have = r.position() + r.remaining();
  if (size > have)
    throw Invalid{"truncated: " + std::to_string(have) + " bytes, the header says " + std::to_string(size)};
  if (size < have)
    throw Invalid{std::to_string(have - size) + " bytes after the end the header states (" + std::to_string(size) +
                  " bytes)"};
}

Controller read_controller(Reader& r) {
  std::string id = r.str("controller id");
  std::string name = r.str("controller name");
  const std::string hash = r.str("controller hash");
  const std::uint32_t n_actions = r.u32("action count");
  const std::uint32_t n_states = r.u32("state count");
  const std::uint32_t initial = r.u32("initial state");
  const std::uint32_t n_transitions = r.u32("transition count");
  const std::uint32_t n_modules = r.u32("module count");
  const std::uint32_t n_bindings = r.u32("binding count");
  if (auto size = check_controller_size(n_states, n_actions, n_transitions); !size) throw Invalid{size.reason()};
  if (id.empty()) throw Invalid{"controller has no id"};
  // The fixed-size sections, checked together before any of them is allocated.
  r.need(std::uint64_t{n_actions} * 5 + std::uint64_t{n_states + std::uint64_t{1}} * 4 +
             std::uint64_t{n_transitions} * 8 + std::uint64_t{n_modules} * 4 + std::uint64_t{n_bindings} * 8,
         1, "controller sections");

  std::vector<bool> controllable(n_actions);
  {
    std::vector<std::uint8_t> flags(n_actions);
    r.read(flags.data(), flags.size(), "controllable flags", false);
    for (std::uint32_t l = 0; l < n_actions; ++l) {
      if (flags[l] > 1)
        throw Invalid{"controllable flag of action " + std::to_string(l) + " is " + std::to_string(flags[l]) +
                      ", not 0 or 1"};
      controllable[l] = flags[l] == 1;
    }
  }
  Alphabet alphabet;
  {
    std::vector<std::uint32_t> ends(n_actions);
    r.words(ends.data(), ends.size(), "action name ends", false);
    std::uint32_t previous = 0;
    for (std::uint32_t l = 0; l < n_actions; ++l) {
      if (ends[l] <= previous)
        throw Invalid{"action " + std::to_string(l) + " has an empty name (or the name ends decrease)"};
      if (ends[l] - previous > kMaxStringBytes) throw Invalid{"action " + std::to_string(l) + " has too long a name"};
      previous = ends[l];
    }
    r.need(previous, 1, "action names");
    std::vector<std::string> names;
    {
      std::string blob(previous, '\0');
      r.read(blob.data(), blob.size(), "action names", false);
      reserve_huge(names, n_actions);
      std::uint32_t begin = 0;
      for (std::uint32_t l = 0; l < n_actions; ++l) {
        names.emplace_back(blob.data() + begin, ends[l] - begin);
        begin = ends[l];
      }
    }
    std::size_t twice = 0;
    auto made = Alphabet::from_names(std::move(names), twice);
    if (!made) throw Invalid{"action " + std::to_string(twice) + " is listed twice"};
    alphabet = std::move(*made);
  }
  std::vector<std::uint32_t> offsets;
  reserve_huge(offsets, std::size_t{n_states} + 1);
  offsets.resize(std::size_t{n_states} + 1);
  r.words(offsets.data(), offsets.size(), "row offsets", false);
  std::vector<Edge> edges;
  reserve_huge(edges, n_transitions);
  edges.resize(n_transitions);
  r.words(reinterpret_cast<std::uint32_t*>(edges.data()), 2 * edges.size(), "transitions", false);
  std::string why;
  auto lts = Lts::from_csr(initial, n_actions, std::move(offsets), std::move(edges), why);
  if (!lts) throw Invalid{why};
  std::vector<std::string> modules;
  modules.reserve(n_modules);
  for (std::uint32_t i = 0; i < n_modules; ++i) modules.push_back(r.str("module id"));
  std::vector<BindingIndex> bindings(n_bindings);
  r.words(reinterpret_cast<std::uint32_t*>(bindings.data()), 2 * bindings.size(), "bindings");
  auto made = Controller::make_indexed(std::move(name), std::move(alphabet), std::move(controllable), std::move(*lts),
                                       std::move(bindings), std::move(modules), std::move(id));
  if (!made) throw Invalid{made.reason()};
  if (made.value().hash() != hash)
    throw Invalid{"hash mismatch: file says " + hash + ", content is " + made.value().hash()};
  return std::move(made).value();
}

void read_trailer(Reader& r) {
  const auto computed = r.digest();
  std::array<std::uint8_t, 32> stated{};
  r.read(stated.data(), stated.size(), "digest", false);
  if (r.remaining() != 0) throw Invalid{std::to_string(r.remaining()) + " bytes after the digest"};
  if (stated != computed) throw Invalid{"digest mismatch: the file is corrupted"};
}

Controller controller_from(Reader& r) {
  read_header(r, kBinaryControllerMagic, "controller");
  Controller c = read_controller(r);
  read_trailer(r);
  return c;
}

ControllerUpdate update_from(Reader& r) {
  read_header(r, kBinaryUpdateMagic, "update");
  ControllerUpdate u;
  u.update_id = r.str("update id");
  u.old_controller_id.value = r.str("old controller id");
  u.old_controller_hash = r.str("old controller hash");
  u.modules_bind = r.strings("modules_bind");
  u.modules_unbind = r.strings("modules_unbind");
  const std::uint32_t n_map = r.u32("state map size");
  if (n_map > kMaxControllerStates)
    throw Invalid{"state map of " + std::to_string(n_map) + " entries, more than the limit " +
                  std::to_string(kMaxControllerStates)};
  std::vector<StateId> targets(0);
  r.need(n_map, 4, "state map");
  targets.resize(n_map);
  r.words(targets.data(), targets.size(), "state map");
  u.update_controller = read_controller(r);
  read_trailer(r);
  const auto n = u.update_controller.lts().num_states();
  for (std::size_t i = 0; i < targets.size(); ++i)
    if (targets[i] >= n)
      throw Invalid{"state_map target " + std::to_string(targets[i]) + " of old state " + std::to_string(i) +
                    " out of range (< " + std::to_string(n) + ")"};
  u.state_map = StateMap(std::move(targets));
  return u;
}

template <class T, class F>
Result<T> guarded(F&& f) {
  try {
    return f();
  } catch (const Invalid& e) {
    return Failure{e.reason};
  } catch (const std::bad_alloc&) {
    return Failure{"out of memory"};
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
}

/// Opens a regular file for reading; its size in `size`.
Result<int> open_regular(const std::filesystem::path& path, std::uint64_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Failure{"cannot open " + path.string() + ": " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Failure{path.string() + " is not a regular file"};
  }
  size = static_cast<std::uint64_t>(st.st_size);
  return fd;
}

/// Loads `path`: binary files through a Reader over the descriptor, JSON through `from_json`.
template <class T, class Binary, class Json>
Result<T> load_file(const std::filesystem::path& path, Binary&& binary, Json&& from_json) {
  std::uint64_t size = 0;
  auto fd = open_regular(path, size);
  if (!fd) return Failure{fd.reason()};
  char head[8] = {};
  const auto n = ::pread(fd.value(), head, sizeof head, 0);
  if (n == static_cast<ssize_t>(sizeof head) && is_binary_document(std::string_view(head, sizeof head))) {
    Reader r(fd.value(), size);
    auto out = guarded<T>([&] { return binary(r); });
    ::close(fd.value());
    if (!out) return Failure{path.string() + ": " + out.reason()};
    return out;
  }
  ::close(fd.value());
  auto text = read_file(path);
  if (!text) return Failure{text.reason()};
  auto out = from_json(text.value());
  if (!out) return Failure{path.string() + ": " + out.reason()};
  return out;
}

}  // namespace

std::string controller_to_binary(const Controller& c) {
  Writer w(controller_bytes(c));
  write_header(w, kBinaryControllerMagic);
  write_controller(w, c);
  return finish(w);
}

std::string update_to_binary(const ControllerUpdate& u) {
  Writer w(controller_bytes(u.update_controller) + 4 * u.state_map.size() + 256);
  write_header(w, kBinaryUpdateMagic);
  w.str(u.update_id);
  w.str(u.old_controller_id.value);
  w.str(u.old_controller_hash);
  for (const auto* list : {&u.modules_bind, &u.modules_unbind}) {
    w.u32(static_cast<std::uint32_t>(list->size()));
    for (const auto& m : *list) w.str(m);
  }
  w.u32(static_cast<std::uint32_t>(u.state_map.size()));
  w.words(u.state_map.targets().data(), u.state_map.size());
  write_controller(w, u.update_controller);
  return finish(w);
}

Result<Controller> controller_from_binary(std::string_view bytes) {
  return guarded<Controller>([&] {
    Reader r(bytes);
    return controller_from(r);
  });
}

Result<ControllerUpdate> update_from_binary(std::string_view bytes) {
  return guarded<ControllerUpdate>([&] {
    Reader r(bytes);
    return update_from(r);
  });
}

bool is_binary_document(std::string_view bytes) {
  return bytes.size() >= 4 && bytes.substr(0, 4) == kBinaryControllerMagic.substr(0, 4);
}

Result<Controller> controller_from_document(std::string_view bytes) {
  return is_binary_document(bytes) ? controller_from_binary(bytes) : controller_from_json(bytes);
}

Result<ControllerUpdate> update_from_document(std::string_view bytes) {
  return is_binary_document(bytes) ? update_from_binary(bytes) : update_from_json(bytes);
}

Result<Controller> load_controller_file(const std::filesystem::path& path) {
  return load_file<Controller>(
      path, [](Reader& r) { return controller_from(r); }, [](std::string_view t) { return controller_from_json(t); });
}

Result<ControllerUpdate> load_update_file(const std::filesystem::path& path) {
  return load_file<ControllerUpdate>(
      path, [](Reader& r) { return update_from(r); }, [](std::string_view t) { return update_from_json(t); });
}

Result<bool> write_controller_binary(const std::filesystem::path& path, const Controller& c) {
  return write_file_atomic(path, controller_to_binary(c));
}

Result<bool> write_update_binary(const std::filesystem::path& path, const ControllerUpdate& u) {
  return write_file_atomic(path, update_to_binary(u));
}

}  // namespace ama
