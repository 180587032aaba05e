#pragma once
/// The Module Loader: stores module packages ahead of time and binds / unbinds them into the
/// hybrid control layer in one step (at deploy, at `reconfigure`, at fallback). Translates names
/// between the controller's vocabulary and each module's (package parameter `names`).

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/onboard/module.hpp"

namespace ama::onboard {

/// An event or fault reported by a bound module, in the controller's vocabulary.
struct ModuleReport {
  std::string module;  ///< module id
  std::string name;    ///< event name, or the fault text
  bool fault = false;
};

/// Whether `id` can name a module: 1 to 64 of [A-Za-z0-9_.-], not starting with '.' (it names the
/// module's file in the state directory).
bool valid_module_id(std::string_view id);

class ModuleLoader {
 public:
  explicit ModuleLoader(ModuleRegistry registry = builtin_module_registry());

  /// Checks the package (its kind is known and its parameters make a module) and stores it,
  /// replacing a stored package of the same id; a bound instance runs on until it is rebound.
  Result<bool> store(ModulePackage package);
  /// The checks of store() without storing anything (a package that passes is then stored).
  [[nodiscard]] Result<bool> check(const ModulePackage& package) const;
  [[nodiscard]] bool is_stored(const std::string& id) const { return stored_.count(id) != 0; }
  [[nodiscard]] bool is_bound(const std::string& id) const { return bound_.count(id) != 0; }
  /// Ids of the bound modules, sorted.
  [[nodiscard]] std::vector<std::string> bound() const;
  [[nodiscard]] std::vector<std::string> stored() const;

  /// One step: unbinds `unbind`, then binds each of `bind` not already bound (a fresh instance;
  /// a module in both lists is restarted). Fails, changing nothing, when one of `bind` is not
  /// stored or cannot be created.
  Result<bool> reconfigure(const std::vector<std::string>& bind, const std::vector<std::string>& unbind,
                           ModuleContext& context);
  /// Binds exactly `ids` (others unbound, already bound ones kept running). All or nothing.
  Result<bool> bind_exactly(const std::vector<std::string>& ids, ModuleContext& context);

  /// Starts `action` (controller vocabulary) on the bound module `id`.
  StartResult start(const std::string& id, std::string_view action, ModuleContext& context);
  /// Whether the bound module `id` performs `action` (controller vocabulary).
  [[nodiscard]] bool performs(const std::string& id, std::string_view action) const;
  /// Polls every bound module in id order; reports in the controller's vocabulary.
  void poll(ModuleContext& context, std::vector<ModuleReport>& out);
  /// The bound instance (for tests and status), or nullptr.
  [[nodiscard]] Module* bound_module(const std::string& id) const;

 private:
  struct Names {
    std::map<std::string, std::string, std::less<>> to_controller;  ///< module name -> controller name
    std::map<std::string, std::string, std::less<>> to_module;
  };
  struct Bound {
    std::unique_ptr<Module> module;
    std::shared_ptr<const Names> names;
  };
  struct Stored {
    ModulePackage package;
    std::shared_ptr<const Names> names;
  };
  Result<Bound> instantiate(const Stored& s) const;
  Result<Stored> prepared(ModulePackage package) const;
  static std::string translate(const std::map<std::string, std::string, std::less<>>& m, std::string_view name);

  ModuleRegistry registry_;
  std::map<std::string, Stored> stored_;
  std::map<std::string, Bound> bound_;
};

/// Action -> module table of one controller (its bindings), indexed by LabelId. An action may be
/// bound to several modules (an update controller whose action belongs to both workspaces): it is
/// performed by the first of them that is bound, and its events are taken from any of them.
class BindingTable {
 public:
  BindingTable() = default;
  explicit BindingTable(const Controller& c);
  /// c's bindings, plus `inherited` ones for actions of c that c does not bind itself (an update
  /// keeps the modules of the controller it replaces unless it says otherwise).
  BindingTable(const Controller& c, const std::vector<ActionBinding>& inherited);
  /// The bindings in force (c's own first, then the inherited ones used).
  [[nodiscard]] const std::vector<ActionBinding>& bindings() const { return bindings_; }
  /// The (first) module bound to `label`, or nullptr when the action has no binding.
  [[nodiscard]] const std::string* module_of(LabelId label) const {
    return label < module_.size() && !module_[label].empty() ? &modules_[static_cast<std::size_t>(module_[label][0])]
                                                             : nullptr;
  }
  /// The module that performs `label` now: the first of its modules that `loader` has bound, else
  /// the first (whose absence is then the fault); nullptr when the action has no binding.
  [[nodiscard]] const std::string* performer_of(LabelId label, const ModuleLoader& loader) const;
  /// Whether `module` is one of the modules bound to `label`.
  [[nodiscard]] bool binds(LabelId label, const std::string& module) const;
  /// Modules the bindings name, sorted, unique.
  [[nodiscard]] const std::vector<std::string>& modules() const { return modules_; }

 private:
  std::vector<std::vector<int>> module_;
  std::vector<std::string> modules_;
  std::vector<ActionBinding> bindings_;
};

}  // namespace ama::onboard
