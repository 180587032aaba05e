#pragma once
/// The ground's copy of every controller it deployed, keyed by controller id, so that an update can
/// be synthesised against exactly the controller a vehicle runs (its status gives id and hash).
/// Layout: DIR/controllers/<id>.json in the controller file format; DIR/updates/<id>.json the update
/// (update file format) whose update controller is controller <id>, so that an update of a running
/// update is given the chain the vehicle flew.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"

namespace ama::station {

class ControllerCache {
 public:
  explicit ControllerCache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// --cache DIR, else $AMA_CACHE, else ~/.cache/ama (./.ama-cache without a home).
  [[nodiscard]] static std::filesystem::path default_dir();

  /// Writes `c` atomically as DIR/controllers/<id>.json.
  [[nodiscard]] Result<bool> store(const Controller& c) const;
  /// The cached controller `id`; fails when it is missing, unreadable, or its hash is not `hash`
  /// (when `hash` is given).
  [[nodiscard]] Result<Controller> load(const std::string& id, const std::string& hash = {}) const;
  [[nodiscard]] std::filesystem::path path_of(const std::string& id) const;

  /// Writes `u` atomically as DIR/updates/<id of its update controller>.json.
  [[nodiscard]] Result<bool> store_update(const ControllerUpdate& u) const;
  /// The chain that led to `running`: the controller first deployed and the updates hot-swapped
  /// since, first one first (none when `running` is not the controller of a cached update). Fails
  /// when a controller of the chain is missing from the cache.
  [[nodiscard]] Result<std::pair<Controller, std::vector<ControllerUpdate>>> chain_of(const Controller& running) const;

 private:
  std::filesystem::path dir_;
};

}  // namespace ama::station
