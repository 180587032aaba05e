#include "ama/onboard/controller_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/onboard/module_loader.hpp"

namespace ama::onboard {
namespace {

bool is_interrupted_write(const std::string& name) {
  if (name == "flight.json.link-tmp") return true;
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return false;
  const std::string pid = name.substr(at + 5);
  return !pid.empty() && pid.size() <= 10 && pid.find_first_not_of("0123456789") == std::string::npos;
}

/// Makes the removal or renaming of entries of `dir` durable.
void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

std::vector<std::string> remove_interrupted_writes(const std::filesystem::path& dir) {
  std::vector<std::string> removed;
  for (const auto& d : {dir, dir / "modules"}) {
    std::error_code ec;
    if (!std::filesystem::is_directory(d, ec)) continue;
    std::vector<std::filesystem::path> found;
    for (const auto& e : std::filesystem::directory_iterator(d, ec))
      if (is_interrupted_write(e.path().filename().string())) found.push_back(e.path());
    std::sort(found.begin(), found.end());
    for (const auto& p : found) {
      std::error_code rm;
      if (std::filesystem::remove(p, rm)) removed.push_back(std::filesystem::relative(p, dir, rm).string());
    }
    if (!found.empty()) sync_directory(d);
  }
  return removed;
}

ControllerStore::ControllerStore(std::filesystem::path dir) : dir_(std::move(dir)) {}

Result<std::optional<Controller>> ControllerStore::load() const {
  std::error_code ec;
  for (const auto& path : {controller_path(), legacy_controller_path()}) {
    if (!std::filesystem::exists(path, ec)) continue;
    auto c = load_controller_file(path);
    if (!c) return Failure{c.reason()};
    return std::optional<Controller>(std::move(c).value());
  }
  return std::optional<Controller>{};
}

Result<bool> ControllerStore::store(const Controller& c) const {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return Failure{"cannot create " + dir_.string() + ": " + ec.message()};
  auto w = write_controller_binary(controller_path(), c);
  if (!w) return w;
  if (std::filesystem::remove(legacy_controller_path(), ec)) sync_directory(dir_);
  return true;
}

std::filesystem::path ControllerStore::update_path(std::size_t index) const {
  return dir_ / (index <= 1 ? std::string("update.bin") : "update-" + std::to_string(index) + ".bin");
}

std::filesystem::path ControllerStore::legacy_update_path(std::size_t index) const {
  auto p = update_path(index);
  p.replace_extension(".json");
  return p;
}

std::filesystem::path ControllerStore::update_file(std::size_t index) const {
  std::error_code ec;
  const auto bin = update_path(index);
  if (std::filesystem::exists(bin, ec)) return bin;
  const auto json = legacy_update_path(index);
  return std::filesystem::exists(json, ec) ? json : bin;
}

std::vector<std::size_t> ControllerStore::update_indices() const {
  std::vector<std::size_t> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir_, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    for (const std::string suffix : {".bin", ".json"}) {
      if (name == "update" + suffix) {
        out.push_back(1);
        continue;
      }
      const std::string prefix = "update-";
      if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      const char* first = name.data() + prefix.size();
      const char* last = name.data() + name.size() - suffix.size();
      std::size_t index = 0;
      const auto [end, err] = std::from_chars(first, last, index);
      if (err == std::errc{} && end == last && index >= 2 &&
          (suffix == ".bin" ? update_path(index) : legacy_update_path(index)).filename() == name)
        out.push_back(index);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

StoredUpdates ControllerStore::load_updates(const Controller& base) const {
  StoredUpdates out;
  ControllerId previous_id = base.id();
  std::string previous_hash = base.hash();
  std::string broken;  // why the chain stopped, once it has
  for (const std::size_t index : update_indices()) {
    const std::string name = update_file(index).filename().string();
    if (broken.empty() && index != out.chain.size() + 1)
      broken = update_path(out.chain.size() + 1).filename().string() + " is missing";
    if (!broken.empty()) {
      out.errors.push_back(name + " ignored: " + broken);
      continue;
    }
    auto u = load_update_file(update_file(index));
    if (!u) {
      // The reason without the folder: the file is named already.
      std::string why = u.reason();
      if (const std::string full = update_file(index).string() + ": "; why.rfind(full, 0) == 0)
        why = why.substr(full.size());
      out.errors.push_back(name + " ignored: " + why);
      broken = name + " was ignored";
      continue;
    }
    if (index == 1 && (u.value().old_controller_id != previous_id || u.value().old_controller_hash != previous_hash)) {
      // The previous controller's updates, left by a deploy interrupted after storing the new one.
      for (const std::size_t i : update_indices()) out.removed.push_back(update_file(i).filename().string());
      if (auto r = remove_updates_from(1); !r) out.errors.push_back(r.reason());
      out.removed.insert(out.removed.begin(), "update " + u.value().update_id + " of " +
                                                  u.value().old_controller_id.value + ", not of the stored " +
                                                  previous_id.value + ":");
      return out;
    }
    if (u.value().old_controller_id != previous_id || u.value().old_controller_hash != previous_hash) {
      out.errors.push_back(name + " ignored: update " + u.value().update_id + " replaces " +
                           u.value().old_controller_id.value + " (" + u.value().old_controller_hash +
                           "), not the controller before it, " + previous_id.value + " (" + previous_hash + ")");
      broken = name + " was ignored";
      continue;
    }
    previous_id = u.value().update_controller.id();
    previous_hash = u.value().update_controller.hash();
    out.chain.push_back(std::move(u).value());
  }
  return out;
}

Result<bool> ControllerStore::store_update(const ControllerUpdate& u, std::size_t index) const {
  if (index == 0) return Failure{"update index 0: indices start at 1"};
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return Failure{"cannot create " + dir_.string() + ": " + ec.message()};
  auto w = write_update_binary(update_path(index), u);
  if (!w) return w;
  if (std::filesystem::remove(legacy_update_path(index), ec)) sync_directory(dir_);
  return remove_updates_from(index + 1);
}

Result<bool> ControllerStore::remove_updates_from(std::size_t first) const {
  for (const std::size_t index : update_indices()) {
    if (index < first) continue;
    for (const auto& path : {update_path(index), legacy_update_path(index)}) {
      std::error_code ec;
      std::filesystem::remove(path, ec);
      if (ec) return Failure{"cannot remove " + path.string() + ": " + ec.message()};
    }
  }
  sync_directory(dir_);
  return true;
}

StoredModules ControllerStore::load_modules() const {
  StoredModules out;
  const auto dir = dir_ / "modules";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    auto text = read_file(f);
    auto p = text ? module_package_from_json(text.value()) : Result<ModulePackage>(Failure{text.reason()});
    if (!p)
      out.errors.push_back(f.filename().string() + " ignored: " + p.reason());
    else
      out.modules.push_back(std::move(p).value());
  }
  return out;
}

Result<bool> ControllerStore::store_module(const ModulePackage& p) const {
  if (!valid_module_id(p.id)) return Failure{"module id is not a plain name"};
  std::string text;
  try {
    text = module_package_to_json(p);
  } catch (const std::exception& e) {
    return Failure{std::string("module '") + p.id + "' cannot be written: " + e.what()};
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "modules", ec);
  if (ec) return Failure{"cannot create " + (dir_ / "modules").string() + ": " + ec.message()};
  return write_file_atomic(module_path(p.id), text);
}

}  // namespace ama::onboard
