#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_set>

#include "ama/spec/ast.hpp"
#include "lexer.hpp"

namespace ama::spec {

std::string format(const Diagnostic& d) {
  std::ostringstream os;
  const char* sev = d.severity == Severity::error ? "error" : d.severity == Severity::warning ? "warning" : "note";
  os << (d.location.file.empty() ? "<input>" : d.location.file) << ':' << d.location.line << ':' << d.location.column
     << ": " << sev << ": " << d.message;
  if (!d.excerpt.empty()) {
    std::string line = d.excerpt;
    for (auto& ch : line)
      if (ch == '\t') ch = ' ';
    os << "\n  " << line << "\n  ";
    for (int i = 1; i < d.location.column && i < static_cast<int>(line.size()) + 1; ++i) os << ' ';
    os << '^';
  }
  return os.str();
}

bool has_errors(const std::vector<Diagnostic>& ds) {
  return std::any_of(ds.begin(), ds.end(), [](const Diagnostic& d) { return d.severity == Severity::error; });
}

namespace {

using detail::Tok;
using detail::Token;

struct ParseError : std::exception {};

bool is_upper(const std::string& s) { return !s.empty() && std::isupper(static_cast<unsigned char>(s[0])); }

const std::unordered_set<std::string> kDefinitionKeywords = {"const",
                                                             "range",
                                                             "set",
                                                             "def",
                                                             "fluent",
                                                             "assert",
                                                             "ltl_property",
                                                             "constraint",
                                                             "controllerSpec",
                                                             "updatingController",
                                                             "controller",
                                                             "heuristic",
                                                             "property",
                                                             "deterministic",
                                                             "minimal",
                                                             "progress",
                                                             "menu",
                                                             "animation",
                                                             "graphUpdate"};

class Parser {
 public:
  Parser(std::string_view text, const std::string& file, std::size_t max_errors)
      : file_(file), max_errors_(max_errors) {
    std::size_t start = 0;
    for (std::size_t i = 0; i <= text.size(); ++i) {
      if (i == text.size() || text[i] == '\n') {
        std::string l(text.substr(start, i - start));
        if (!l.empty() && l.back() == '\r') l.pop_back();
        if (l.size() > 200) l.resize(200);
        lines_.push_back(std::move(l));
        start = i + 1;
      }
    }
    toks_ = detail::tokenize(text, diags_, file_, lines_);
  }

  ParseResult run() {
    ParseResult r;
    r.module.file = file_;
    while (!at_end()) {
      const std::size_t before = pos_;
      try {
        parse_definition(r.module);
      } catch (const ParseError&) {
        if (count_errors() >= max_errors_) {
          diags_.push_back({Severity::note, loc(), "too many errors; stopping", {}});
          break;
        }
        recover(before);
      }
    }
    r.diagnostics = std::move(diags_);
    return r;
  }

 private:
  std::string file_;
  std::size_t max_errors_;
  std::vector<std::string> lines_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  std::vector<Diagnostic> diags_;
  int depth_ = 0;

  struct DepthGuard {
    Parser& p;
    explicit DepthGuard(Parser& parser) : p(parser) {
      if (++p.depth_ > kMaxNesting) {
        --p.depth_;
        p.fail("nesting too deep (more than " + std::to_string(kMaxNesting) + " levels)");
      }
    }
    ~DepthGuard() { --p.depth_; }
    DepthGuard(const DepthGuard&) = delete;
    DepthGuard& operator=(const DepthGuard&) = delete;
  };

  std::size_t count_errors() const {
    return static_cast<std::size_t>(
        std::count_if(diags_.begin(), diags_.end(), [](const Diagnostic& d) { return d.severity == Severity::error; }));
  }
  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  bool at_end() const { return peek().kind == Tok::end; }
  SourceLocation loc() const { return loc_of(peek()); }
  SourceLocation loc_of(const Token& t) const { return {file_, t.line, t.column}; }
  std::string excerpt(int line) const {
    return line >= 1 && static_cast<std::size_t>(line) <= lines_.size() ? lines_[line - 1] : std::string{};
  }
  bool is(std::string_view p, std::size_t k = 0) const {
    const Token& t = peek(k);
    return (t.kind == Tok::punct || t.kind == Tok::ident) && t.text == p;
  }
  bool is_ident(std::size_t k = 0) const { return peek(k).kind == Tok::ident; }
  bool accept(std::string_view p) {
    if (is(p)) {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string describe(const Token& t) const {
    switch (t.kind) {
      case Tok::end:
        return "end of file";
      case Tok::bad:
        return "unexpected character '" + t.text + "'";
      default:
        return "'" + t.text + "'";
    }
  }
  [[noreturn]] void fail(const std::string& msg) { fail_at(peek(), msg); }
  [[noreturn]] void fail_at(const SourceLocation& l, const std::string& msg) {
    diags_.push_back({Severity::error, l, msg, excerpt(l.line)});
    throw ParseError{};
  }
  std::uint32_t checked_height(std::uint32_t children, const SourceLocation& l, const char* what) {
    if (children + 1 > kMaxTreeHeight)
      fail_at(l, std::string(what) + " nested too deep (more than " + std::to_string(kMaxTreeHeight) +
                     " levels; a long chain of one associative operator has no limit)");
    return children + 1;
  }
  [[noreturn]] void fail_at(const Token& t, const std::string& msg) {
    diags_.push_back({Severity::error, loc_of(t), msg, excerpt(t.line)});
    throw ParseError{};
  }
  void expect(std::string_view p, const char* context) {
    if (!accept(p)) fail("expected '" + std::string(p) + "' " + context + ", found " + describe(peek()));
  }
  std::string expect_ident(const char* what) {
    if (!is_ident()) fail(std::string("expected ") + what + ", found " + describe(peek()));
    return toks_[pos_++].text;
  }
  std::string expect_upper(const char* what) {
    if (!is_ident() || !is_upper(peek().text))
      fail(std::string("expected ") + what + " (a name starting with an upper-case letter), found " + describe(peek()));
    return toks_[pos_++].text;
  }

  bool looks_like_definition_start(std::size_t k) const {
    const Token& t = peek(k);
    if (t.kind == Tok::end) return true;
    if (!t.line_start) return false;
    if (t.kind == Tok::punct && t.text == "||")
      return peek(k + 1).kind == Tok::ident && (peek(k + 2).text == "=" || peek(k + 2).text == "(");
    if (t.kind != Tok::ident) return false;
    if (kDefinitionKeywords.count(t.text)) return true;
    if (is_upper(t.text)) {
      const Token& n = peek(k + 1);
      return n.kind == Tok::punct && (n.text == "=" || n.text == "(" || n.text == "[");
    }
    return false;
  }
  void recover(std::size_t before) {
    if (pos_ == before && !at_end()) ++pos_;
    while (!at_end() && !looks_like_definition_start(0)) {
      if (is(".") && looks_like_definition_start(1)) {
        ++pos_;
        break;
      }
      ++pos_;
    }
  }
  void warn(const Token& t, const std::string& msg) {
    diags_.push_back({Severity::warning, loc_of(t), msg, excerpt(t.line)});
  }

  // ---------------------------------------------------------------- expressions
  ExprPtr make_expr(Expr::Kind k, std::string text, std::vector<ExprPtr> args, const SourceLocation& l) {
    auto e = std::make_shared<Expr>();
    e->kind = k;
    e->text = std::move(text);
    e->args = std::move(args);
    e->location = l;
    std::uint32_t h = 0;
    for (const auto& a : e->args) h = std::max(h, a->height);
    e->height = checked_height(h, l, "expression");
    return e;
  }
  ExprPtr parse_expr() {
    DepthGuard g(*this);
    auto l = loc();
    ExprPtr c = parse_binary(0);
    if (accept("?")) {
      ExprPtr a = parse_expr();
      expect(":", "in conditional expression");
      ExprPtr b = parse_expr();
      return make_expr(Expr::Kind::ternary, "?", {c, a, b}, l);
    }
    return c;
  }
  static int precedence(const std::string& op) {
    if (op == "||") return 1;
    if (op == "&&") return 2;
    if (op == "==" || op == "!=") return 3;
    if (op == "<" || op == "<=" || op == ">" || op == ">=") return 4;
    if (op == "+" || op == "-") return 5;
    if (op == "*" || op == "/" || op == "%" || op == "\\") return 6;
    return -1;
  }
  // The operator at the current token with its precedence, or -1 when there is none.
  int binary_precedence() const {
    const Token& t = peek();
    if (t.kind != Tok::punct) return -1;
    if (t.text == "||" && looks_like_definition_start(0)) return -1;
    return precedence(t.text);
  }
  // Operators of one precedence are read in a loop (left associative); a run of the same operator
  // becomes one node with all its operands, folded left to right, so that a long chain such as
  // `1 + 2 + ... + n` is a flat node rather than a deep tree.
  ExprPtr parse_binary(int min_prec) {
    DepthGuard g(*this);
    ExprPtr lhs = parse_unary_expr();
    for (;;) {
      const int p = binary_precedence();
      if (p < 0 || p < min_prec) break;
      const std::string op = peek().text;
      auto l = loc();
      std::vector<ExprPtr> operands{lhs};
      while (binary_precedence() == p && peek().text == op) {
        ++pos_;
        operands.push_back(parse_binary(p + 1));
      }
      lhs = make_expr(Expr::Kind::binary, op, std::move(operands), l);
    }
    return lhs;
  }
  ExprPtr parse_unary_expr() {
    DepthGuard g(*this);
    auto l = loc();
    if (is("-") || is("+") || is("!")) {
      std::string op = peek().text;
      ++pos_;
      return make_expr(Expr::Kind::unary, op, {parse_unary_expr()}, l);
    }
    if (peek().kind == Tok::integer) {
      auto e = std::make_shared<Expr>();
      e->kind = Expr::Kind::integer;
      e->value = peek().value;
      e->location = l;
      ++pos_;
      return e;
    }
    if (accept("(")) {
      ExprPtr e = parse_expr();
      expect(")", "to close expression");
      return e;
    }
    if (is_ident()) {
      std::string name = toks_[pos_++].text;
      if (accept("(")) {
        std::vector<ExprPtr> args;
        if (!is(")")) {
          args.push_back(parse_expr());
          while (accept(",")) args.push_back(parse_expr());
        }
        expect(")", "to close function arguments");
        return make_expr(Expr::Kind::call, name, std::move(args), l);
      }
      return make_expr(Expr::Kind::name, name, {}, l);
    }
    fail("expected an expression, found " + describe(peek()));
  }

  // ---------------------------------------------------------------- labels and sets
  IndexSpec parse_index_body() {
    IndexSpec s;
    s.location = loc();
    if (is_ident() && is(":", 1)) {
      s.variable = toks_[pos_].text;
      pos_ += 2;
    }
    ExprPtr e = parse_expr();
    if (accept("..")) {
      s.low = e;
      s.high = parse_expr();
    } else {
      s.expr = e;
    }
    return s;
  }
  IndexSpec parse_index() {
    expect("[", "to start an index");
    IndexSpec s = parse_index_body();
    expect("]", "to close an index");
    return s;
  }
  bool label_start(std::size_t k = 0) const {
    const Token& t = peek(k);
    if (t.kind == Tok::ident) return true;
    return t.kind == Tok::punct && (t.text == "{" || t.text == "[");
  }
  Label parse_label() {
    DepthGuard g(*this);
    Label lab;
    lab.location = loc();
    auto part = [&]() {
      LabelPart p;
      if (is_ident()) {
        p.kind = LabelPart::Kind::name;
        p.name = toks_[pos_++].text;
      } else if (is("{")) {
        p.kind = LabelPart::Kind::set;
        p.set = parse_set_literal();
      } else if (is("[")) {
        p.kind = LabelPart::Kind::index;
        p.index = parse_index();
      } else {
        fail("expected an action label, found " + describe(peek()));
      }
      lab.parts.push_back(std::move(p));
    };
    part();
    for (;;) {
      if (is("[")) {
        LabelPart p;
        p.kind = LabelPart::Kind::index;
        p.index = parse_index();
        lab.parts.push_back(std::move(p));
      } else if (is(".") && label_start(1) && !peek(1).line_start) {
        ++pos_;
        part();
      } else {
        break;
      }
    }
    return lab;
  }
  SetExprPtr parse_set_literal() {
    DepthGuard g(*this);
    auto s = std::make_shared<SetExpr>();
    s->literal = true;
    s->location = loc();
    expect("{", "to start a set");
    if (!is("}")) {
      s->elements.push_back(parse_set_element());
      while (accept(",")) s->elements.push_back(parse_set_element());
    }
    expect("}", "to close a set");
    return s;
  }
  Label parse_set_element() { return parse_label_or_difference(); }
  // A label, or a set difference used where a label may stand: `{A\\B}\\{c} -> P`, `S\\{a} -> P`.
  Label parse_label_or_difference() {
    Label l = parse_label();
    if (!is("\\")) return l;
    auto s = std::make_shared<SetExpr>();
    s->location = l.location;
    s->elements.push_back(l);
    // `L \ A \ B ...` is L minus the union of A, B, ...: one subtraction, however long the chain.
    s->minus = parse_subtrahends();
    SetExprPtr base = s;
    Label out;
    out.location = l.location;
    LabelPart part;
    part.kind = LabelPart::Kind::set;
    part.set = base;
    out.parts.push_back(part);
    return out;
  }
  // `{...}`, `NAME`, `label`, each optionally followed by `\ set` (left associative).
  SetExprPtr parse_set_expr() {
    DepthGuard g(*this);
    SetExprPtr base;
    if (is("{")) {
      base = parse_set_literal();
    } else {
      auto s = std::make_shared<SetExpr>();
      s->location = loc();
      s->elements.push_back(parse_label());
      base = s;
    }
    if (!is("\\")) return base;
    // `S \ A \ B ...` is S minus the union of A, B, ...: one subtraction, however long the chain.
    auto w = std::make_shared<SetExpr>(*base);
    w->minus = parse_subtrahends();
    return w;
  }
  // The sets after `\` in a chain of subtractions, as one literal holding all their elements.
  SetExprPtr parse_subtrahends() {
    auto sub = std::make_shared<SetExpr>();
    sub->literal = true;
    sub->location = loc();
    while (is("\\")) {
      ++pos_;
      if (is("{")) {
        const auto rhs = parse_set_literal();
        sub->elements.insert(sub->elements.end(), rhs->elements.begin(), rhs->elements.end());
      } else {
        sub->elements.push_back(parse_label());
      }
    }
    return sub;
  }

  // ---------------------------------------------------------------- processes
  std::vector<Parameter> parse_parameters() {
    std::vector<Parameter> ps;
    if (!accept("(")) return ps;
    do {
      Parameter p;
      p.name = expect_upper("a parameter name");
      expect("=", "after a parameter name (parameters need a default value)");
      p.default_value = parse_expr();
      ps.push_back(std::move(p));
    } while (accept(","));
    expect(")", "to close the parameter list");
    return ps;
  }

  bool proc_start() const {
    if (is("STOP") || is("ERROR") || is("END") || is("if")) return true;
    if (is("(")) return true;
    return is_ident() && is_upper(peek().text) && !is("->", 1) && !is(".", 1);
  }

  ProcExprPtr parse_proc_expr() {
    DepthGuard g(*this);
    auto first = parse_proc_primary();
    if (!is(";")) return first;
    auto seq = std::make_shared<ProcExpr>();
    seq->kind = ProcExpr::Kind::sequence;
    seq->location = first->location;
    seq->sequence.push_back(first);
    while (accept(";")) seq->sequence.push_back(parse_proc_primary());
    return seq;
  }

  ProcExprPtr parse_proc_primary() {
    DepthGuard g(*this);
    auto e = std::make_shared<ProcExpr>();
    e->location = loc();
    if (accept("STOP")) {
      e->kind = ProcExpr::Kind::stop;
      return e;
    }
    if (accept("ERROR")) {
      e->kind = ProcExpr::Kind::error;
      return e;
    }
    if (accept("END")) {
      e->kind = ProcExpr::Kind::end;
      return e;
    }
    if (accept("if")) {
      e->kind = ProcExpr::Kind::conditional;
      e->condition = parse_expr();
      if (!accept("then")) fail("expected 'then' after the condition, found " + describe(peek()));
      e->then_branch = parse_proc_expr();
      if (accept("else")) e->else_branch = parse_proc_expr();
      return e;
    }
    if (accept("(")) {
      e->kind = ProcExpr::Kind::choice;
      e->branches = parse_branches();
      expect(")", "to close the choice");
      if (e->branches.size() == 1 && e->branches[0].actions.empty() && e->branches[0].foreach_branches.empty())
        return e->branches[0].next;
      for (const auto& b : e->branches)
        if (b.actions.empty() && b.foreach_branches.empty())
          fail_at(peek(), "a choice branch must start with an action");
      return e;
    }
    if (is_ident() && is_upper(peek().text)) {
      e->kind = ProcExpr::Kind::ref;
      e->name = toks_[pos_++].text;
      while (is("[")) {
        ++pos_;
        e->indices.push_back(parse_expr());
        expect("]", "to close a process index");
      }
      if (accept("(")) {
        if (!is(")")) {
          e->args.push_back(parse_expr());
          while (accept(",")) e->args.push_back(parse_expr());
        }
        expect(")", "to close process arguments");
      }
      return e;
    }
    fail("expected a process (STOP, ERROR, END, a name, '(' or 'if'), found " + describe(peek()));
  }

  std::vector<Branch> parse_branches() {
    std::vector<Branch> bs;
    do {
      if (is("foreach")) {
        ++pos_;
        Branch b;
        b.foreach = parse_index();
        b.foreach_branches = parse_branches();
        bs.push_back(std::move(b));
        return bs;  // foreach extends to the end of the choice
      }
      bs.push_back(parse_branch());
    } while (accept("|"));
    return bs;
  }

  Branch parse_branch() {
    DepthGuard g(*this);
    Branch b;
    if (accept("when")) b.guard = parse_expr();
    // A nested process instead of an action, e.g. `(P)` or `(if c then P else Q)`.
    if (!b.guard && proc_start_after_arrow()) {
      b.next = parse_proc_expr();
      return b;
    }
    b.actions.push_back(parse_label_or_difference());
    expect("->", "after an action");
    while (label_start() && !proc_start_after_arrow()) {
      b.actions.push_back(parse_label_or_difference());
      expect("->", "after an action");
    }
    b.next = parse_proc_expr();
    return b;
  }
  bool proc_start_after_arrow() const {
    if (is("STOP") || is("ERROR") || is("END") || is("if")) return true;
    if (is_ident() && is_upper(peek().text)) {
      // an upper-case name followed by '->' (after optional indices) is a set of actions
      std::size_t k = 1;
      int depth = 0;
      while (true) {
        const Token& t = peek(k);
        if (t.kind == Tok::end) return true;
        if (t.kind == Tok::punct && t.text == "[")
          ++depth;
        else if (t.kind == Tok::punct && t.text == "]")
          --depth;
        else if (depth == 0)
          return !(t.kind == Tok::punct && (t.text == "->" || t.text == "\\"));
        ++k;
        if (k > 64) return true;
      }
    }
    return false;
  }

  Suffixes parse_suffixes(bool composite) {
    Suffixes s;
    for (;;) {
      if (!composite && is("+")) {
        ++pos_;
        s.alphabet_extension = parse_set_expr();
      } else if (is("/") && is("{", 1)) {
        ++pos_;
        expect("{", "to start a relabelling");
        auto items = parse_relabel_items();
        s.relabel.insert(s.relabel.end(), items.begin(), items.end());
        expect("}", "to close a relabelling");
      } else if (is("\\")) {
        ++pos_;
        s.hide = parse_set_expr();
        s.interface_hide = false;
      } else if (is("@")) {
        ++pos_;
        s.hide = parse_set_expr();
        s.interface_hide = true;
      } else if (composite && (is("<<") || is(">>"))) {
        s.priority_high = is("<<");
        ++pos_;
        s.priority = parse_set_expr();
      } else {
        break;
      }
    }
    return s;
  }
  std::vector<RelabelItem> parse_relabel_items() {
    std::vector<RelabelItem> items;
    if (is("}")) return items;
    do {
      RelabelItem it;
      if (accept("forall")) {
        while (is("[")) it.forall.push_back(parse_index());
        expect("{", "after forall in a relabelling");
        it.nested = parse_relabel_items();
        expect("}", "to close forall in a relabelling");
      } else {
        it.new_label = parse_label();
        expect("/", "between new and old label in a relabelling");
        it.old_label = parse_label();
      }
      items.push_back(std::move(it));
    } while (accept(","));
    return items;
  }

  void parse_process(Module& m, Modifiers mods, const Token& start) {
    auto d = std::make_shared<ProcessDef>();
    d->modifiers = mods;
    d->location = loc_of(start);
    d->name = expect_upper("a process name");
    d->parameters = parse_parameters();
    expect("=", "after the process name");
    d->body = parse_proc_expr();
    while (accept(",")) {
      LocalDef ld;
      ld.location = loc();
      if (is("END") || is("STOP") || is("ERROR"))
        fail("'" + peek().text + "' is a reserved process name and cannot name a local process of '" + d->name + "'");
      ld.name = expect_upper("a local process name");
      while (is("[")) ld.indices.push_back(parse_index());
      expect("=", "after the local process name");
      ld.body = parse_proc_expr();
      d->locals.push_back(std::move(ld));
    }
    d->suffixes = parse_suffixes(false);
    expect(".", "to end the process definition");
    add(m, std::move(d));
  }

  // ---------------------------------------------------------------- composites
  CompExprPtr parse_comp_par() {
    DepthGuard g(*this);
    auto first = parse_comp_item();
    if (!is("||")) return first;
    auto par = std::make_shared<CompExpr>();
    par->kind = CompExpr::Kind::parallel;
    par->location = first->location;
    par->parts.push_back(first);
    while (accept("||")) par->parts.push_back(parse_comp_item());
    return par;
  }
  CompExprPtr with_suffixes(std::shared_ptr<CompExpr> e) {
    e->suffixes = parse_suffixes(true);
    return e;
  }
  CompExprPtr parse_comp_item() {
    DepthGuard g(*this);
    auto e = std::make_shared<CompExpr>();
    e->location = loc();
    if (accept("forall")) {
      e->kind = CompExpr::Kind::forall;
      if (!is("[")) fail("expected '[' after forall, found " + describe(peek()));
      while (is("[")) e->bindings.push_back(parse_index());
      e->parts.push_back(parse_comp_item());
      return e;
    }
    if (accept("if")) {
      e->kind = CompExpr::Kind::conditional;
      e->condition = parse_expr();
      if (!accept("then")) fail("expected 'then' after the condition, found " + describe(peek()));
      e->parts.push_back(parse_comp_item());
      if (accept("else")) e->parts.push_back(parse_comp_item());
      return e;
    }
    if (accept("(")) {
      auto inner = parse_comp_par();
      expect(")", "to close the composition");
      auto wrapped = std::make_shared<CompExpr>(*inner);
      Suffixes s = parse_suffixes(true);
      if (s.relabel.empty() && !s.hide && !s.priority) return wrapped;
      // Apply the suffixes on top of whatever suffixes the inner expression had.
      auto outer = std::make_shared<CompExpr>();
      outer->kind = CompExpr::Kind::parallel;
      outer->location = e->location;
      outer->parts.push_back(wrapped);
      outer->suffixes = s;
      return outer;
    }
    if (is_ident() && is_upper(peek().text) && !is(":", 1) && !is("::", 1)) {
      e->kind = CompExpr::Kind::ref;
      e->name = toks_[pos_++].text;
      while (is("[")) {
        ++pos_;
        e->indices.push_back(parse_expr());
        expect("]", "to close an index");
      }
      if (accept("(")) {
        if (!is(")")) {
          e->args.push_back(parse_expr());
          while (accept(",")) e->args.push_back(parse_expr());
        }
        expect(")", "to close the arguments");
      }
      return with_suffixes(e);
    }
    if (label_start()) {
      e->prefix = parse_label();
      if (accept("::"))
        e->kind = CompExpr::Kind::share;
      else if (accept(":"))
        e->kind = CompExpr::Kind::prefix;
      else
        fail("expected ':' or '::' after a process label, found " + describe(peek()));
      e->parts.push_back(parse_comp_item());
      return e;
    }
    fail("expected a process in the composition, found " + describe(peek()));
  }

  void parse_composite(Module& m, Modifiers mods, const Token& start) {
    expect("||", "to start a composite");
    auto d = std::make_shared<CompositeDef>();
    d->modifiers = mods;
    d->location = loc_of(start);
    d->name = expect_upper("a composite name");
    d->parameters = parse_parameters();
    expect("=", "after the composite name");
    d->body = parse_comp_par();
    d->suffixes = parse_suffixes(true);
    expect(".", "to end the composite definition");
    add(m, std::move(d));
  }

  // controller, heuristic
  void parse_controller(Module& m, const Token& start) {
    expect("||", "after 'controller' / 'heuristic'");
    auto d = std::make_shared<ControllerDef>();
    d->heuristic = start.text == "heuristic";
    d->location = loc_of(start);
    d->name = expect_upper("a controller name");
    expect("=", "after the controller name");
    d->environment = parse_comp_par();
    expect("~", "before the controller specification '{Goal}'");
    expect("{", "before the controller specification name");
    d->spec = expect_upper("a controllerSpec name");
    expect("}", "after the controller specification name");
    expect(".", "to end the controller definition");
    add(m, std::move(d));
  }

  // ---------------------------------------------------------------- formulas
  FormulaAstPtr make_f(FormulaAst::Kind k, std::string op, FormulaAstPtr a, FormulaAstPtr b, const SourceLocation& l) {
    auto f = std::make_shared<FormulaAst>();
    f->kind = k;
    f->op = std::move(op);
    f->lhs = std::move(a);
    f->rhs = std::move(b);
    f->location = l;
    f->height = checked_height(std::max(f->lhs ? f->lhs->height : 0u, f->rhs ? f->rhs->height : 0u), l, "formula");
    return f;
  }
  // A run of `&&` or `||`: left to right as written when short, a balanced tree when long (the
  // operators are associative), so that a chain of any length stays shallow.
  static constexpr std::size_t kLeftChain = 32;
  FormulaAstPtr make_chain(const std::string& op, const std::vector<FormulaAstPtr>& xs, const SourceLocation& l,
                           std::size_t lo, std::size_t hi) {
    if (hi - lo == 1) return xs[lo];
    if (hi - lo <= kLeftChain) {
      auto a = xs[lo];
      for (std::size_t i = lo + 1; i < hi; ++i) a = make_f(FormulaAst::Kind::binary, op, a, xs[i], l);
      return a;
    }
    const std::size_t mid = lo + (hi - lo) / 2;
    return make_f(FormulaAst::Kind::binary, op, make_chain(op, xs, l, lo, mid), make_chain(op, xs, l, mid, hi), l);
  }
  FormulaAstPtr parse_formula() {
    DepthGuard g(*this);
    auto l = loc();
    auto a = parse_f_implies();
    while (is("<->")) {
      ++pos_;
      a = make_f(FormulaAst::Kind::binary, "<->", a, parse_f_implies(), l);
    }
    return a;
  }
  FormulaAstPtr parse_f_implies() {
    DepthGuard g(*this);
    auto l = loc();
    auto a = parse_f_or();
    if (accept("->")) return make_f(FormulaAst::Kind::binary, "->", a, parse_f_implies(), l);
    return a;
  }
  FormulaAstPtr parse_f_or() {
    DepthGuard g(*this);
    auto l = loc();
    std::vector<FormulaAstPtr> xs{parse_f_and()};
    while (is("||") && !looks_like_definition_start(0)) {
      ++pos_;
      xs.push_back(parse_f_and());
    }
    return make_chain("||", xs, l, 0, xs.size());
  }
  FormulaAstPtr parse_f_and() {
    DepthGuard g(*this);
    auto l = loc();
    std::vector<FormulaAstPtr> xs{parse_f_until()};
    while (accept("&&")) xs.push_back(parse_f_until());
    return make_chain("&&", xs, l, 0, xs.size());
  }
  FormulaAstPtr parse_f_until() {
    DepthGuard g(*this);
    auto l = loc();
    auto a = parse_f_unary();
    if (is("U") || is("W") || is("R")) {
      std::string op = peek().text;
      ++pos_;
      return make_f(FormulaAst::Kind::binary, op, a, parse_f_until(), l);
    }
    return a;
  }
  FormulaAstPtr parse_f_unary() {
    DepthGuard g(*this);
    auto l = loc();
    if (accept("!")) return make_f(FormulaAst::Kind::unary, "!", parse_f_unary(), nullptr, l);
    if (accept("[]")) return make_f(FormulaAst::Kind::unary, "[]", parse_f_unary(), nullptr, l);
    if (accept("<>")) return make_f(FormulaAst::Kind::unary, "<>", parse_f_unary(), nullptr, l);
    if (is("X") && !is("[", 1)) {
      ++pos_;
      return make_f(FormulaAst::Kind::unary, "X", parse_f_unary(), nullptr, l);
    }
    if (is("forall") || is("exists")) {
      std::string op = peek().text;
      ++pos_;
      auto f = std::make_shared<FormulaAst>();
      f->kind = FormulaAst::Kind::quantified;
      f->op = op;
      f->location = l;
      if (!is("[")) fail("expected '[' after " + op + ", found " + describe(peek()));
      while (is("[")) f->bindings.push_back(parse_index());
      f->lhs = parse_f_unary();
      f->height = checked_height(f->lhs->height, l, "formula");
      return f;
    }
    if (accept("(")) {
      auto f = parse_formula();
      expect(")", "to close the formula");
      return f;
    }
    if (is("{")) {
      auto f = std::make_shared<FormulaAst>();
      f->kind = FormulaAst::Kind::set_atom;
      f->location = l;
      f->set = parse_set_literal();
      return f;
    }
    if (is("true") || is("false")) {
      auto f = std::make_shared<FormulaAst>();
      f->kind = FormulaAst::Kind::constant;
      f->value = is("true");
      f->location = l;
      ++pos_;
      return f;
    }
    if (is_ident()) {
      auto f = std::make_shared<FormulaAst>();
      f->kind = FormulaAst::Kind::atom;
      f->location = l;
      f->atom = parse_label();
      if (is("(") && f->atom.parts.size() == 1) {
        ++pos_;
        if (!is(")")) {
          f->args.push_back(parse_expr());
          while (accept(",")) f->args.push_back(parse_expr());
        }
        expect(")", "to close the arguments");
      }
      return f;
    }
    fail("expected a formula, found " + describe(peek()));
  }

  // ---------------------------------------------------------------- blocks
  std::vector<BlockField> parse_block() {
    expect("{", "to start the block");
    std::vector<BlockField> fields;
    while (!is("}")) {
      if (at_end()) fail("expected '}' to close the block, found end of file");
      BlockField f;
      f.location = loc();
      f.name = expect_ident("a field name");
      if (accept("=")) f.value = parse_set_expr();
      fields.push_back(std::move(f));
      accept(",");
    }
    expect("}", "to close the block");
    return fields;
  }

  // ---------------------------------------------------------------- definitions
  template <class D>
  static void add(Module& m, std::shared_ptr<D> d) {
    m.definitions.emplace_back(std::shared_ptr<const D>(std::move(d)));
  }
  // A definition `keyword Name = ...`: its location (the keyword's), its name and the '='.
  template <class D>
  std::shared_ptr<D> named(const Token& start, const char* what_name, const char* after_name) {
    auto d = std::make_shared<D>();
    d->location = loc_of(start);
    d->name = expect_upper(what_name);
    expect("=", after_name);
    return d;
  }
  void parse_const(Module& m, const Token& start) {
    auto d = named<ConstDef>(start, "a constant name", "after the constant name");
    d->value = parse_expr();
    add(m, std::move(d));
  }
  void parse_range(Module& m, const Token& start) {
    auto d = named<RangeDef>(start, "a range name", "after the range name");
    d->low = parse_expr();
    expect("..", "in the range");
    d->high = parse_expr();
    add(m, std::move(d));
  }
  void parse_set(Module& m, const Token& start) {
    auto d = named<SetDef>(start, "a set name", "after the set name");
    d->value = parse_set_expr();
    add(m, std::move(d));
  }
  void parse_function(Module& m, const Token& start) {
    auto d = std::make_shared<FunctionDef>();
    d->location = loc_of(start);
    d->name = expect_ident("a function name");
    expect("(", "after the function name");
    if (!is(")")) {
      d->parameters.push_back(expect_ident("a parameter name"));
      while (accept(",")) d->parameters.push_back(expect_ident("a parameter name"));
    }
    expect(")", "to close the parameters");
    expect("=", "after the function parameters");
    d->body = parse_expr();
    add(m, std::move(d));
  }
  void parse_fluent(Module& m, const Token& start) {
    auto d = std::make_shared<FluentDef>();
    d->location = loc_of(start);
    d->name = expect_upper("a fluent name");
    while (is("[")) d->indices.push_back(parse_index());
    expect("=", "after the fluent name");
    expect("<", "to start the fluent's action sets");
    d->initiating = parse_set_expr();
    expect(",", "between initiating and terminating actions");
    d->terminating = parse_set_expr();
    expect(">", "to close the fluent's action sets");
    if (accept("initially")) d->initially = parse_expr();
    add(m, std::move(d));
  }
  // assert, ltl_property, constraint
  void parse_formula_definition(Module& m, const Token& start) {
    auto d = std::make_shared<FormulaDef>();
    d->kind = start.text == "assert"         ? FormulaDef::Kind::assertion
              : start.text == "ltl_property" ? FormulaDef::Kind::ltl_property
                                             : FormulaDef::Kind::constraint;
    d->location = loc_of(start);
    d->name = expect_upper("a name");
    d->parameters = parse_parameters();
    expect("=", "after the name");
    d->formula = parse_formula();
    add(m, std::move(d));
  }
  void parse_controller_spec(Module& m, const Token& start) {
    auto d = named<ControllerSpecDef>(start, "a controllerSpec name", "after the controllerSpec name");
    d->fields = parse_block();
    add(m, std::move(d));
  }
  void parse_updating_controller(Module& m, const Token& start) {
    auto d = named<UpdatingControllerDef>(start, "an updatingController name", "after the updatingController name");
    d->fields = parse_block();
    add(m, std::move(d));
  }
  void parse_graph_update(Module&, const Token& start) {
    expect_upper("a name");
    expect("=", "after the name");
    parse_block();
    warn(start, "'graphUpdate' definitions are parsed but not used");
  }
  // progress, menu
  void parse_unchecked(Module&, const Token& start) {
    expect_upper("a name");
    while (is("[")) parse_index();
    expect("=", "after the name");
    if (accept("if")) {
      parse_set_expr();
      if (!accept("then")) fail("expected 'then', found " + describe(peek()));
    }
    parse_set_expr();
    warn(start, "'" + start.text + "' definitions are parsed but not checked");
  }
  // property, deterministic, minimal (any of them, in any order) before a process or composite
  void parse_with_modifiers(Module& m, const Token& start) {
    Modifiers mods;
    const auto note = [&mods](const std::string& word) {
      if (word == "property") mods.property = true;
      if (word == "deterministic") mods.deterministic = true;
      if (word == "minimal") mods.minimal = true;
    };
    note(start.text);
    while (is("property") || is("deterministic") || is("minimal")) {
      note(peek().text);
      ++pos_;
    }
    if (is("||"))
      parse_composite(m, mods, start);
    else
      parse_process(m, mods, start);
  }

  using DefinitionParser = void (Parser::*)(Module&, const Token&);
  // The definitions that start with a keyword; the keyword is consumed before its parser runs.
  static const std::map<std::string_view, DefinitionParser>& keyword_parsers() {
    static const std::map<std::string_view, DefinitionParser> table{
        {"const", &Parser::parse_const},
        {"range", &Parser::parse_range},
        {"set", &Parser::parse_set},
        {"def", &Parser::parse_function},
        {"fluent", &Parser::parse_fluent},
        {"assert", &Parser::parse_formula_definition},
        {"ltl_property", &Parser::parse_formula_definition},
        {"constraint", &Parser::parse_formula_definition},
        {"controllerSpec", &Parser::parse_controller_spec},
        {"updatingController", &Parser::parse_updating_controller},
        {"controller", &Parser::parse_controller},
        {"heuristic", &Parser::parse_controller},
        {"graphUpdate", &Parser::parse_graph_update},
        {"progress", &Parser::parse_unchecked},
        {"menu", &Parser::parse_unchecked},
        {"property", &Parser::parse_with_modifiers},
        {"deterministic", &Parser::parse_with_modifiers},
        {"minimal", &Parser::parse_with_modifiers},
    };
    return table;
  }
  void parse_definition(Module& m) {
    const Token start = peek();
    if (start.kind == Tok::bad) fail(describe(start));
    if (is("||")) {
      parse_composite(m, {}, start);
      return;
    }
    if (!is_ident()) fail("expected a definition, found " + describe(start));
    if (const auto p = keyword_parsers().find(start.text); p != keyword_parsers().end()) {
      ++pos_;
      (this->*(p->second))(m, start);
      return;
    }
    if (is_upper(start.text)) {
      parse_process(m, {}, start);
      return;
    }
    fail("expected a definition (process, '||composite', const, range, set, fluent, assert, ...), found " +
         describe(start));
  }
};

}  // namespace

ParseResult parse(std::string_view text, const std::string& file_name, std::size_t max_errors) {
  Parser p(text, file_name, max_errors == 0 ? 1 : max_errors);
  return p.run();
}

}  // namespace ama::spec
