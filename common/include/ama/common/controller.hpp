#pragma once
/// Controllers: an LTS over actions each marked controllable or not, named by id and content hash.

#include <cstdint>
#include <string>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"

namespace ama {

/// Identifies a deployed controller, e.g. "Patrol@3f2a9c01b2d4".
struct ControllerId {
  std::string value;
  friend bool operator==(const ControllerId&, const ControllerId&) = default;
};

/// Which hybrid module performs an action (or reports it as an event).
struct ActionBinding {
  std::string action;  ///< action name, e.g. "go[3]"
  std::string module;  ///< module id, e.g. "motion"
  friend bool operator==(const ActionBinding&, const ActionBinding&) = default;
};

/// One binding of a controller, as names held by the controller.
struct ActionBindingRef {
  const std::string& action;
  const std::string& module;
  operator ActionBinding() const { return {action, module}; }  // NOLINT(google-explicit-constructor)
};

/// A controller keeps its bindings as (action id, module index) pairs over one table of module
/// ids (8 bytes a binding, not two strings); BindingList reads them as names.
struct BindingIndex {
  LabelId action = 0;
  std::uint32_t module = 0;  ///< index into the controller's binding_modules()
  friend bool operator==(const BindingIndex&, const BindingIndex&) = default;
};

/// The bindings of a controller, in their order, read as names (a view into the controller).
class BindingList {
 public:
  BindingList(const std::vector<std::string>& actions, const std::vector<BindingIndex>& index,
              const std::vector<std::string>& modules)
      : actions_(&actions), index_(&index), modules_(&modules) {}
  [[nodiscard]] std::size_t size() const { return index_->size(); }
  [[nodiscard]] bool empty() const { return index_->empty(); }
  [[nodiscard]] ActionBindingRef operator[](std::size_t i) const {
    const BindingIndex& b = (*index_)[i];
    return {(*actions_)[b.action], (*modules_)[b.module]};
  }
  class iterator {
   public:
    iterator(const BindingList* list, std::size_t i) : list_(list), i_(i) {}
    ActionBindingRef operator*() const { return (*list_)[i_]; }
    iterator& operator++() {
      ++i_;
      return *this;
    }
    friend bool operator==(const iterator& a, const iterator& b) { return a.i_ == b.i_; }

   private:
    const BindingList* list_;
    std::size_t i_;
  };
  [[nodiscard]] iterator begin() const { return {this, 0}; }
  [[nodiscard]] iterator end() const { return {this, size()}; }
  /// The bindings as values.
  [[nodiscard]] std::vector<ActionBinding> to_vector() const;
  operator std::vector<ActionBinding>() const { return to_vector(); }  // NOLINT(google-explicit-constructor)

 private:
  const std::vector<std::string>* actions_;
  const std::vector<BindingIndex>* index_;
  const std::vector<std::string>* modules_;
};

/// Limits every received controller (file or wire) must respect, checked by
/// check_controller_size() before anything proportional to a claimed size is allocated.
inline constexpr std::uint64_t kMaxControllerStates = 1ull << 26;
inline constexpr std::uint64_t kMaxControllerActions = 1ull << 20;
inline constexpr std::uint64_t kMaxControllerTransitions = 1ull << 27;

/// The one size check of a controller as claimed by a document or a package, from the numbers
/// it states and the transitions actually present: at most the limits above, at least one state,
/// and no more states than the transitions can touch (every state other than the initial one is
/// the source or target of a transition, so states <= 2 * transitions + 1). A package claiming
/// 2^26 states with a handful of transitions is refused here, before the LTS is built.
Result<bool> check_controller_size(std::uint64_t states, std::uint64_t actions, std::uint64_t transitions);

/// An immutable controller. The Lts labels index alphabet(); controllable(l) says who owns l.
class Controller {
 public:
  Controller() = default;
  /// Builds the controller and computes its hash; the id defaults to name@hash[0..12).
  /// Fails when sizes disagree (controllable flags vs alphabet, labels out of range).
  static Result<Controller> make(std::string name, Alphabet actions, std::vector<bool> controllable, Lts lts,
                                 std::vector<ActionBinding> bindings = {}, std::string id = {});
  /// As make(), with the bindings already as indices (the compact file form): every action id and
  /// module index must be in range.
  static Result<Controller> make_indexed(std::string name, Alphabet actions, std::vector<bool> controllable, Lts lts,
                                         std::vector<BindingIndex> bindings, std::vector<std::string> binding_modules,
                                         std::string id = {});

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const ControllerId& id() const { return id_; }
  /// "sha256:" followed by 64 hex digits, over the canonical content (see docs/controller-format.md).
  [[nodiscard]] const std::string& hash() const { return hash_; }
  [[nodiscard]] const Alphabet& alphabet() const { return alphabet_; }
  [[nodiscard]] bool controllable(LabelId l) const { return controllable_.at(l); }
  [[nodiscard]] const std::vector<bool>& controllable_flags() const { return controllable_; }
  [[nodiscard]] const Lts& lts() const { return lts_; }
  [[nodiscard]] BindingList bindings() const { return {alphabet_.names(), binding_index_, binding_modules_}; }
  /// The bindings as (action id, module index) pairs, and the module ids they index.
  [[nodiscard]] const std::vector<BindingIndex>& binding_index() const { return binding_index_; }
  [[nodiscard]] const std::vector<std::string>& binding_modules() const { return binding_modules_; }

  friend bool operator==(const Controller&, const Controller&) = default;

 private:
  std::string name_;
  ControllerId id_;
  std::string hash_;
  Alphabet alphabet_;
  std::vector<bool> controllable_;
  Lts lts_;
  std::vector<BindingIndex> binding_index_;
  std::vector<std::string> binding_modules_;
};

/// The canonical hash of a controller's content (name, actions with flags, states, initial, transitions).
[[nodiscard]] std::string controller_content_hash(const std::string& name, const Alphabet& actions,
                                                  const std::vector<bool>& controllable, const Lts& lts);

/// Old controller state -> state of the update controller to continue from at beginUpdate.
class StateMap {
 public:
  StateMap() = default;
  explicit StateMap(std::vector<StateId> targets) : targets_(std::move(targets)) {}
  [[nodiscard]] std::size_t size() const { return targets_.size(); }
  [[nodiscard]] StateId at(StateId old_state) const { return targets_.at(old_state); }
  [[nodiscard]] const std::vector<StateId>& targets() const { return targets_; }
  friend bool operator==(const StateMap&, const StateMap&) = default;

 private:
  std::vector<StateId> targets_;
};

/// A Dynamic Controller Update: the update controller C_u, pinned to the old controller it replaces.
struct ControllerUpdate {
  std::string update_id;
  ControllerId old_controller_id;
  std::string old_controller_hash;
  Controller update_controller;
  StateMap state_map;                     ///< indexed by the old controller's states
  std::vector<std::string> modules_bind;  ///< modules bound at reconfigure
  std::vector<std::string> modules_unbind;
  friend bool operator==(const ControllerUpdate&, const ControllerUpdate&) = default;
};

}  // namespace ama
