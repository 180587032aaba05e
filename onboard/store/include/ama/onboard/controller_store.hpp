#pragma once
/// Durable storage under the onboard's state directory: the accepted controller, the updates
/// hot-swapped on top of it, and the module packages.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"
#include "ama/onboard/module.hpp"

namespace ama::onboard {

/// The stored update chain as loaded against a controller: the updates to replay in order, and
/// why any stored update file was left out.
struct StoredUpdates {
  std::vector<ControllerUpdate> chain;
  std::vector<std::string> errors;
  /// update.bin names another controller than the stored one: a deploy stored its controller and
  /// was interrupted before it removed the previous controller's updates. They were removed.
  std::vector<std::string> removed;
};

/// The stored module packages as loaded: in file-name order, and why any file was left out.
struct StoredModules {
  std::vector<ModulePackage> modules;
  std::vector<std::string> errors;
};

/// Removes what an interrupted write leaves behind in `dir` and `dir`/modules: the temporary files
/// of write_file_atomic (NAME.tmp.PID) and of the flight record's link. Returns their names.
[[nodiscard]] std::vector<std::string> remove_interrupted_writes(const std::filesystem::path& dir);

/// Keeps the last accepted controller as DIR/controller.bin (the binary form of
/// ama/common/controller_binary.hpp, written atomically) so that a restarted onboard resumes with
/// what it had. The updates accepted in flight on top of it are kept in order as DIR/update.bin,
/// DIR/update-2.bin, ... (each a binary update, written atomically): the first replaces the stored
/// controller, each next one the previous update's controller. A state directory of an earlier
/// version (controller.json, update.json, ...: JSON documents) is read as well, each file in
/// whichever form its content has; the next store replaces the JSON file by the binary one.
/// Module packages are kept as DIR/modules/<id>.json.
class ControllerStore {
 public:
  explicit ControllerStore(std::filesystem::path dir);

  /// Loads DIR/controller.bin (else DIR/controller.json) if present and valid; a corrupt or
  /// truncated file is reported, never used.
  [[nodiscard]] Result<std::optional<Controller>> load() const;
  /// Stores `c` atomically (temp file, fsync, rename) in the binary form.
  [[nodiscard]] Result<bool> store(const Controller& c) const;
  [[nodiscard]] std::filesystem::path controller_path() const { return dir_ / "controller.bin"; }
  /// Where an earlier version kept the controller (a JSON document).
  [[nodiscard]] std::filesystem::path legacy_controller_path() const { return dir_ / "controller.json"; }

  /// Loads the stored update chain on top of `base`: update.bin, update-2.bin, ... up to the
  /// first missing file. The chain stops at the first file that is corrupt or does not name the
  /// controller before it (id and hash); that file and every later one are reported in `errors`.
  /// When update.bin is a valid update of another controller (the previous one: its deploy was
  /// interrupted between storing the controller and removing the updates), every update file is
  /// removed and listed in `removed`.
  [[nodiscard]] StoredUpdates load_updates(const Controller& base) const;
  /// Stores `u` atomically as the `index`-th update of the chain (1-based; 1 is update.bin) in
  /// the binary form and removes every stored update after it.
  [[nodiscard]] Result<bool> store_update(const ControllerUpdate& u, std::size_t index) const;
  /// Removes every stored update (a new controller was deployed).
  [[nodiscard]] Result<bool> clear_updates() const { return remove_updates_from(1); }
  /// DIR/update.bin for index 1, DIR/update-<index>.bin after it.
  [[nodiscard]] std::filesystem::path update_path(std::size_t index) const;
  /// The same with .json: where an earlier version kept the update.
  [[nodiscard]] std::filesystem::path legacy_update_path(std::size_t index) const;
  /// The stored file of update `index`: update_path() if present, else legacy_update_path() if
  /// present, else update_path().
  [[nodiscard]] std::filesystem::path update_file(std::size_t index) const;

  /// Loads every DIR/modules/*.json; a file that is not a module package is reported in `errors`.
  [[nodiscard]] StoredModules load_modules() const;
  /// Stores `p` atomically as DIR/modules/<id>.json (replacing the package of the same id). Its
  /// id must be a plain name (valid_module_id): it becomes a file name.
  [[nodiscard]] Result<bool> store_module(const ModulePackage& p) const;
  [[nodiscard]] std::filesystem::path module_path(const std::string& id) const {
    return dir_ / "modules" / (id + ".json");
  }

 private:
  /// Removes the stored updates of index `first` and after.
  [[nodiscard]] Result<bool> remove_updates_from(std::size_t first) const;
  /// The indices of the update files present in DIR, ascending.
  [[nodiscard]] std::vector<std::size_t> update_indices() const;

  std::filesystem::path dir_;
};

}  // namespace ama::onboard
