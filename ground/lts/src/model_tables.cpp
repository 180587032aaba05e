// The definition tables of the compiled model: names registered, controller specifications,
// controllers and updating controllers read, references checked.
#include "model_impl.hpp"

namespace ama::lts {

void CompiledModel::Impl::build_tables() {
  register_definitions();
  build_fluents();
  build_formulas();
  build_controllers();
  check_updating_controllers();
  evaluate_constants_and_sets();
}

void CompiledModel::Impl::register_definitions() {
  auto add_def = [&](const std::string& name, DefinitionKind k, std::size_t params, const SourceLocation& l) {
    for (const auto& d : definitions)
      if (d.name == name) {
        report(Severity::error, l,
               "'" + name + "' is already defined (at line " + std::to_string(d.location.line) + ")");
        return false;
      }
    definitions.push_back({name, k, params, l});
    return true;
  };
  for (const auto& d : module.definitions) {
    if (const auto* constant = spec::as<spec::ConstDef>(d)) {
      if (consts.count(constant->name))
        report(Severity::error, constant->location, "constant '" + constant->name + "' is already defined");
      consts[constant->name] = constant;
    } else if (const auto* range = spec::as<spec::RangeDef>(d)) {
      ranges[range->name] = range;
    } else if (const auto* set = spec::as<spec::SetDef>(d)) {
      sets[set->name] = set;
    } else if (const auto* function = spec::as<spec::FunctionDef>(d)) {
      functions[function->name] = function;
    } else if (const auto* process = spec::as<spec::ProcessDef>(d)) {
      if (add_def(process->name, DefinitionKind::process, process->parameters.size(), process->location))
        processes[process->name] = process;
    } else if (const auto* composite = spec::as<spec::CompositeDef>(d)) {
      if (add_def(composite->name, DefinitionKind::composite, composite->parameters.size(), composite->location))
        composites[composite->name] = composite;
    } else if (const auto* formula = spec::as<spec::FormulaDef>(d)) {
      const auto k = formula->kind;
      if (k != spec::FormulaDef::Kind::assertion &&
          !add_def(formula->name,
                   k == spec::FormulaDef::Kind::constraint ? DefinitionKind::constraint : DefinitionKind::ltl_property,
                   formula->parameters.size(), formula->location))
        continue;
      auto& table = k == spec::FormulaDef::Kind::assertion ? assert_defs : formula_defs;
      if (table.count(formula->name)) {
        report(Severity::error, formula->location, "'" + formula->name + "' is already defined");
        continue;
      }
      table[formula->name] = formula;
    } else if (const auto* controller = spec::as<spec::ControllerDef>(d)) {
      add_def(controller->name, controller->heuristic ? DefinitionKind::heuristic : DefinitionKind::controller, 0,
              controller->location);
    } else if (const auto* updating_controller = spec::as<spec::UpdatingControllerDef>(d)) {
      add_def(updating_controller->name, DefinitionKind::updating_controller, 0, updating_controller->location);
    }
  }
}

void CompiledModel::Impl::build_controllers() {
  for (const auto& d : module.definitions) {
    if (const auto* controller_spec = spec::as<spec::ControllerSpecDef>(d)) {
      const auto& cs = *controller_spec;
      guarded([&] {
        ControllerSpec s;
        s.name = cs.name;
        s.location = cs.location;
        for (const auto& f : cs.fields) {
          if (!f.value) {
            if (f.name == "nonblocking")
              s.nonblocking = true;
            else
              s.flags.push_back(f.name);
            continue;
          }
          if (f.name == "safety")
            s.safety = names_of(f.value);
          else if (f.name == "assumption")
            s.assumptions = names_of(f.value);
          else if (f.name == "liveness")
            s.liveness = names_of(f.value);
          else if (f.name == "failure")
            s.failures = names_of(f.value);
          else if (f.name == "controllable")
            s.controllable = intern_set(*f.value, {});
          else
            s.other_fields.emplace_back(f.name, names_of(f.value));
        }
        for (const auto& n : s.safety)
          if (!formula_defs.count(n))
            report(Severity::error, cs.location, "safety goal '" + n + "' of '" + cs.name + "' is not an ltl_property");
        for (const auto* list : {&s.assumptions, &s.liveness, &s.failures})
          for (const auto& n : *list)
            if (!assert_defs.count(n) && !fluent_index.count(n))
              report(Severity::error, cs.location,
                     "goal '" + n + "' of '" + cs.name + "' is not an assert or a fluent");
        controller_specs.push_back(std::move(s));
      });
    } else if (const auto* controller = spec::as<spec::ControllerDef>(d)) {
      const auto& c = *controller;
      ControllerDefinition cd;
      cd.name = c.name;
      cd.kind = c.heuristic ? DefinitionKind::heuristic : DefinitionKind::controller;
      cd.spec = c.spec;
      cd.location = c.location;
      const auto& env = *c.environment;
      if (env.kind == spec::CompExpr::Kind::ref && env.args.empty() && env.indices.empty() &&
          !has_suffix(env.suffixes)) {
        cd.environment = env.name;
      } else {
        auto comp = std::make_shared<spec::CompositeDef>();
        comp->name = c.name + ".environment";
        comp->body = c.environment;
        comp->location = c.location;
        synthetic_composites.push_back(comp);
        composites[comp->name] = comp.get();
        cd.environment = comp->name;
      }
      controllers.push_back(std::move(cd));
    } else if (const auto* updating_controller = spec::as<spec::UpdatingControllerDef>(d)) {
      const auto& u = *updating_controller;
      guarded([&] {
        UpdatingControllerDefinition ud;
        ud.name = u.name;
        ud.location = u.location;
        for (const auto& f : u.fields) {
          if (!f.value) {
            if (f.name == "nonblocking")
              ud.nonblocking = true;
            else
              ud.flags.push_back(f.name);
            continue;
          }
          auto names = names_of(f.value);
          const std::string one = names.empty() ? std::string{} : names[0];
          if (f.name == "oldController")
            ud.old_controller = one;
          else if (f.name == "mapping")
            ud.mapping = one;
          else if (f.name == "oldEnvironment")
            ud.old_environment = one;
          else if (f.name == "newEnvironment")
            ud.new_environment = one;
          else if (f.name == "oldGoal")
            ud.old_goal = one;
          else if (f.name == "newGoal")
            ud.new_goal = one;
          else if (f.name == "transition")
            ud.transition = names;
          else
            ud.other_fields.emplace_back(f.name, names);
        }
        updating.push_back(std::move(ud));
      });
    }
  }
}

void CompiledModel::Impl::check_updating_controllers() {
  for (const auto& d : module.definitions) {
    const auto* updating_controller = spec::as<spec::UpdatingControllerDef>(d);
    if (!updating_controller) continue;
    const auto& u = *updating_controller;
    auto kind_of = [&](const std::string& n) -> std::optional<DefinitionKind> {
      for (const auto& di : definitions)
        if (di.name == n) return di.kind;
      return std::nullopt;
    };
    auto is_spec = [&](const std::string& n) {
      return std::any_of(controller_specs.begin(), controller_specs.end(),
                         [&](const ControllerSpec& cs) { return cs.name == n; });
    };
    std::set<std::string> given;
    for (const auto& f : u.fields) {
      given.insert(f.name);
      if (!f.value) {
        if (f.name != "nonblocking")
          report(Severity::warning, f.location,
                 "'" + f.name + "' is not a field of an updatingController; it is ignored");
        continue;
      }
      static const std::set<std::string> known{"oldController", "mapping", "oldEnvironment", "newEnvironment",
                                               "oldGoal",       "newGoal", "transition"};
      if (f.name == "oldPropositions" || f.name == "newPropositions") {
        report(Severity::warning, f.location,
               "'" + f.name + "' (MTSA's earlier update syntax) is not used: the state map comes from the synthesis");
        continue;
      }
      if (!known.count(f.name)) {
        report(Severity::warning, f.location,
               "'" + f.name + "' is not a field of an updatingController; it is ignored");
        continue;
      }
      for (const auto& el : f.value->elements) {
        if (el.parts.size() != 1 || el.parts[0].kind != spec::LabelPart::Kind::name) continue;
        const std::string& n = el.parts[0].name;
        const auto at = el.location.line ? el.location : f.location;
        if (f.name == "oldGoal" || f.name == "newGoal") {
          if (!is_spec(n))
            report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not a controllerSpec");
        } else if (f.name == "transition") {
          if (!formula_defs.count(n))
            report(Severity::error, at,
                   "transition requirement '" + n + "' of '" + u.name + "' is not an ltl_property or constraint");
        } else {
          const auto k = kind_of(n);
          if (!k)
            report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not defined");
          else if (*k == DefinitionKind::ltl_property || *k == DefinitionKind::constraint ||
                   (*k == DefinitionKind::updating_controller && f.name != "oldController"))  // an update of an update
            report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not a process or composite");
        }
      }
    }
    for (const char* required : {"oldController", "oldGoal", "newGoal"})
      if (!given.count(required))
        report(Severity::error, u.location, "updatingController '" + u.name + "' has no " + required);
    if (!given.count("mapping") && !(given.count("oldEnvironment") && given.count("newEnvironment")))
      report(Severity::error, u.location,
             "updatingController '" + u.name + "' needs mapping = ... (or oldEnvironment and newEnvironment)");
  }
}

void CompiledModel::Impl::evaluate_constants_and_sets() {
  // In the order written, so that a constant defined by the one above it needs no recursion.
  for (const auto& entry : in_source_order(consts))
    guarded([&] { (void)const_value(entry.first, entry.second->location); });
  for (const auto& entry : ranges)
    guarded([&] {
      (void)eval(*entry.second->low, {});
      (void)eval(*entry.second->high, {});
    });
  for (const auto& entry : in_source_order(sets))
    guarded([&] { (void)named_set(entry.first, entry.second->location); });
}

std::vector<std::string> CompiledModel::Impl::names_of(const spec::SetExprPtr& s) {
  std::vector<std::string> out;
  if (!s) return out;
  for (const auto& el : s->elements) {
    if (el.parts.size() == 1 && el.parts[0].kind == spec::LabelPart::Kind::name)
      out.push_back(el.parts[0].name);
    else if (el.parts.size() == 1 && el.parts[0].kind == spec::LabelPart::Kind::set) {
      auto inner = names_of(el.parts[0].set);
      out.insert(out.end(), inner.begin(), inner.end());
    } else {
      for (auto& x : expand_label(el, {})) out.push_back(x.text);
    }
  }
  return out;
}

void CompiledModel::Impl::check_local_references() {
  for (const auto& [name, def] : processes) {
    std::set<std::string> known{def->name};
    for (const auto& l : def->locals) known.insert(l.name);
    std::vector<const spec::ProcExpr*> todo;
    const auto push = [&](const spec::ProcExprPtr& e) {
      if (e) todo.push_back(e.get());
    };
    std::vector<const std::vector<spec::Branch>*> branch_lists;
    push(def->body);
    for (const auto& l : def->locals) push(l.body);
    while (!todo.empty() || !branch_lists.empty()) {
      if (!branch_lists.empty()) {
        const auto* bs = branch_lists.back();
        branch_lists.pop_back();
        for (const auto& b : *bs) {
          push(b.next);
          if (!b.foreach_branches.empty()) branch_lists.push_back(&b.foreach_branches);
        }
        continue;
      }
      const auto* e = todo.back();
      todo.pop_back();
      using K = spec::ProcExpr::Kind;
      if (e->kind == K::ref && !known.count(e->name)) {
        if (options.undefined_as_stop)
          report(Severity::warning, e->location,
                 "process '" + e->name + "' is not defined in '" + def->name + "'; treated as STOP");
        else
          report(Severity::error, e->location, undefined_process_message(e->name, def->name));
      }
      if (e->kind == K::choice) branch_lists.push_back(&e->branches);
      if (e->kind == K::conditional) {
        push(e->then_branch);
        push(e->else_branch);
      }
      // A sequence `P;Q` names top-level processes; it is refused where it is compiled.
    }
  }
}

std::string CompiledModel::Impl::undefined_process_message(const std::string& ref, const std::string& process) {
  return "process '" + ref + "' is not defined in '" + process +
         "' (define it, or use --undefined-as-stop to read it as STOP as older MTSA models expect)";
}

}  // namespace ama::lts
