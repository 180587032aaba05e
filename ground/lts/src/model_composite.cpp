// Suffixes (relabelling, hiding, priority), modifiers and the composition of composites.
#include "ama/lts/operators.hpp"
#include "model_impl.hpp"

namespace ama::lts {

void CompiledModel::Impl::relabel_pairs(const std::vector<spec::RelabelItem>& items, const Env& env,
                                        std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& it : items) {
    if (!it.nested.empty() || !it.forall.empty()) {
      const std::vector<Env> envs = bind_all(it.forall, env);
      for (const auto& e : envs) relabel_pairs(it.nested, e, out);
      continue;
    }
    for (const auto& nw : expand_label(it.new_label, env))
      for (const auto& old : expand_label(it.old_label, nw.env)) out.emplace_back(old.text, nw.text);
  }
}

Lts CompiledModel::Impl::apply_suffixes(Lts lts, const spec::Suffixes& s, const Env& env) {
  if (s.alphabet_extension) lts = extend_alphabet(lts, intern_set(*s.alphabet_extension, env));
  if (!s.relabel.empty()) {
    std::vector<std::pair<std::string, std::string>> pairs;
    relabel_pairs(s.relabel, env, pairs);
    std::vector<std::pair<LabelId, LabelId>> mapping;
    for (auto l : lts.alphabet()) {
      const std::string name = alphabet.name(l);
      for (const auto& [old, nw] : pairs) {
        if (name == old)
          mapping.emplace_back(l, alphabet.intern(nw));
        else if (name.size() > old.size() && name.compare(0, old.size(), old) == 0 &&
                 (name[old.size()] == '.' || name[old.size()] == '['))
          mapping.emplace_back(l, alphabet.intern(nw + name.substr(old.size())));
      }
    }
    lts = relabel(lts, mapping);
  }
  if (s.hide) {
    const auto names = expand_set(*s.hide, env);
    const auto labels = matching_labels(lts, names);
    lts = s.interface_hide ? restrict_to(lts, labels, tau) : hide(lts, labels, tau);
  }
  if (s.priority) {
    const auto names = expand_set(*s.priority, env);
    lts = prioritise(lts, matching_labels(lts, names), s.priority_high);
  }
  return lts;
}

Lts CompiledModel::Impl::apply_modifiers(Lts lts, const spec::Modifiers& m) {
  if (m.property) lts = make_property(lts, tau);
  if (m.deterministic) lts = determinise(lts, tau, false);
  if (m.minimal) lts = minimise(lts, tau);
  return lts;
}

Lts CompiledModel::Impl::compose_or_throw(const std::vector<const Lts*>& parts, const SourceLocation& at,
                                          const std::string& what) {
  auto r = compose(parts, tau, max_states, "composing " + what + " (" + where(at) + ")");
  if (!r) throw CompileError{at, what + ": " + r.reason() + "; " + limit_hint()};
  return std::move(r).value();
}

void CompiledModel::Impl::apply_composite_suffixes(Parts& sub, const spec::Suffixes& s, const Env& env,
                                                   const SourceLocation& at, Parts& out) {
  std::vector<const Lts*> parts = sub.list;
  if (!s.relabel.empty()) {
    spec::Suffixes only_relabel;
    only_relabel.relabel = s.relabel;
    for (auto& p : parts) p = sub.own(apply_suffixes(*p, only_relabel, env));
  }
  for (auto& o : sub.owned) out.owned.push_back(std::move(o));
  sub.owned.clear();
  if (!s.hide && !s.priority) {
    out.list.insert(out.list.end(), parts.begin(), parts.end());
    return;
  }
  spec::Suffixes rest;
  rest.hide = s.hide;
  rest.interface_hide = s.interface_hide;
  rest.priority = s.priority;
  rest.priority_high = s.priority_high;
  out.list.push_back(out.own(apply_suffixes(compose_or_throw(parts, at, "a hidden sub-composition"), rest, env)));
}

void CompiledModel::Impl::collect(const spec::CompExpr& e, const Env& env, Parts& out) {
  using K = spec::CompExpr::Kind;
  switch (e.kind) {
    case K::parallel: {
      if (!has_suffix(e.suffixes)) {
        for (const auto& p : e.parts) collect(*p, env, out);
        return;
      }
      Parts sub;
      for (const auto& p : e.parts) collect(*p, env, sub);
      apply_composite_suffixes(sub, e.suffixes, env, e.location, out);
      return;
    }
    case K::ref: {
      std::vector<std::int64_t> args;
      for (const auto& a : e.args) args.push_back(eval(*a, env));
      for (const auto& a : e.indices) args.push_back(eval(*a, env));
      if (unfold_composites && !has_suffix(e.suffixes) && !defined.count(e.name)) {
        const auto c = composites.find(e.name);
        if (c != composites.end() && !has_suffix(c->second->suffixes) && !c->second->modifiers.property &&
            !c->second->modifiers.deterministic && !c->second->modifiers.minimal) {
          const std::string key = "unfold:" + args_key(e.name, args);
          if (building.count(key)) throw CompileError{e.location, "'" + e.name + "' is composed from itself"};
          building.insert(key);
          const Unmark unmark{building, key};
          collect(*c->second->body, bind_parameters(c->second->parameters, args, e.name, e.location), out);
          return;
        }
      }
      const Lts* l = get(e.name, args, e.location);
      if (has_suffix(e.suffixes)) l = out.own(apply_suffixes(*l, e.suffixes, env));
      out.list.push_back(l);
      return;
    }
    case K::forall: {
      const std::vector<Env> envs = bind_all(e.bindings, env);
      for (const auto& en : envs) collect(*e.parts[0], en, out);
      return;
    }
    case K::prefix:
    case K::share: {
      Parts sub;
      collect(*e.parts[0], env, sub);
      const Lts child = compose_or_throw(sub.list, e.location, "a prefixed sub-composition");
      std::vector<std::string> prefixes;
      for (auto& x : expand_label(e.prefix, env)) prefixes.push_back(std::move(x.text));
      auto relabelled = [&](const std::vector<std::string>& ps) {
        std::vector<std::pair<LabelId, LabelId>> mapping;
        for (auto l : child.alphabet()) {
          if (l == tau) continue;
          for (const auto& p : ps) mapping.emplace_back(l, alphabet.intern(p + "." + alphabet.name(l)));
        }
        return relabel(child, mapping);
      };
      if (e.kind == K::prefix) {
        for (const auto& p : prefixes) out.list.push_back(out.own(relabelled({p})));
      } else {
        out.list.push_back(out.own(relabelled(prefixes)));
      }
      return;
    }
    case K::conditional: {
      if (eval(*e.condition, env) != 0)
        collect(*e.parts[0], env, out);
      else if (e.parts.size() > 1)
        collect(*e.parts[1], env, out);
      return;
    }
  }
}

}  // namespace ama::lts
