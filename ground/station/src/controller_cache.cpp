#include "ama/station/controller_cache.hpp"

#include <cstdlib>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"

namespace ama::station {

std::filesystem::path ControllerCache::default_dir() {
  if (const char* c = std::getenv("AMA_CACHE"); c && *c) return c;
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "ama";
  return ".ama-cache";
}

namespace {
std::string file_name(const std::string& id) {
  std::string file;
  for (const char ch : id) file += (ch == '/' || ch == '\\') ? '_' : ch;
  return file + ".json";
}
}  // namespace

std::filesystem::path ControllerCache::path_of(const std::string& id) const {
  return dir_ / "controllers" / file_name(id);
}

Result<bool> ControllerCache::store_update(const ControllerUpdate& u) const {
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "updates", ec);
  if (ec) return Failure{"cannot create " + (dir_ / "updates").string() + ": " + ec.message()};
  return write_file_atomic(dir_ / "updates" / file_name(u.update_controller.id().value), update_to_json(u));
}

Result<std::pair<Controller, std::vector<ControllerUpdate>>> ControllerCache::chain_of(
    const Controller& running) const {
  std::vector<ControllerUpdate> updates;
  Controller at = running;
  for (std::size_t n = 0; n < 1000; ++n) {
    const auto p = dir_ / "updates" / file_name(at.id().value);
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) break;
    auto text = read_file(p);
    if (!text) return Failure{text.reason()};
    auto u = update_from_document(text.value());
    if (!u) return Failure{p.string() + ": " + u.reason()};
    if (u.value().update_controller.hash() != at.hash()) break;  // another controller under that id
    auto before = load(u.value().old_controller_id.value, u.value().old_controller_hash);
    if (!before) return Failure{"the controller update " + u.value().update_id + " replaced: " + before.reason()};
    updates.insert(updates.begin(), std::move(u).value());
    at = std::move(before).value();
  }
  return std::pair{std::move(at), std::move(updates)};
}

Result<bool> ControllerCache::store(const Controller& c) const {
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "controllers", ec);
  if (ec) return Failure{"cannot create " + (dir_ / "controllers").string() + ": " + ec.message()};
  return write_file_atomic(path_of(c.id().value), controller_to_json(c));
}

Result<Controller> ControllerCache::load(const std::string& id, const std::string& hash) const {
  const auto p = path_of(id);
  auto text = read_file(p);
  if (!text) return Failure{"controller " + id + " is not in the cache " + dir_.string() + " (" + text.reason() + ")"};
  auto c = controller_from_document(text.value());
  if (!c) return Failure{p.string() + ": " + c.reason()};
  if (!hash.empty() && c.value().hash() != hash)
    return Failure{"cached controller " + id + " has hash " + c.value().hash() + ", the vehicle runs " + hash};
  return c;
}

}  // namespace ama::station
