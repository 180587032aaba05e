#include "lexer.hpp"

#include <array>
#include <cctype>
#include <limits>

namespace ama::spec::detail {

namespace {
constexpr std::array<std::string_view, 39> kPuncts = {
    "<->", "->", "||", "|", "&&", "&", "!=", "!", "==", "<=", ">=", "<<", ">>", "<>", "[]", "..", "::", ".", ",", ";",
    ":",   "=",  "(",  ")", "[",  "]", "{",  "}", "<",  ">",  "+",  "-",  "*",  "/",  "%",  "\\", "?",  "@", "~"};
bool ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
}  // namespace

std::vector<Token> tokenize(std::string_view text, std::vector<Diagnostic>& diagnostics, const std::string& file,
                            const std::vector<std::string>& lines) {
  std::vector<Token> out;
  std::size_t i = 0;
  int line = 1, col = 1;
  bool at_line_start = true;
  auto advance = [&](std::size_t n) {
    for (std::size_t k = 0; k < n && i < text.size(); ++k, ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
        at_line_start = true;
      } else {
        ++col;
      }
    }
  };
  auto excerpt = [&](int l) {
    return l >= 1 && static_cast<std::size_t>(l) <= lines.size() ? lines[l - 1] : std::string{};
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
      advance(1);
      continue;
    }
    if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') advance(1);
      continue;
    }
    if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const int l0 = line, c0 = col;
      advance(2);
      bool closed = false;
      while (i < text.size()) {
        if (text[i] == '*' && i + 1 < text.size() && text[i + 1] == '/') {
          advance(2);
          closed = true;
          break;
        }
        advance(1);
      }
      if (!closed) diagnostics.push_back({Severity::error, {file, l0, c0}, "unterminated comment", excerpt(l0)});
      continue;
    }
    Token t;
    t.line = line;
    t.column = col;
    t.line_start = at_line_start;
    at_line_start = false;
    if (ident_start(c)) {
      std::size_t j = i;
      while (j < text.size() && ident_char(text[j])) ++j;
      t.kind = Tok::ident;
      t.text = std::string(text.substr(i, j - i));
      advance(j - i);
      out.push_back(std::move(t));
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      std::size_t j = i;
      std::int64_t v = 0;
      bool overflow = false;
      while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) {
        const int d = text[j] - '0';
        if (v > (std::numeric_limits<std::int64_t>::max() - d) / 10)
          overflow = true;
        else
          v = v * 10 + d;
        ++j;
      }
      t.kind = Tok::integer;
      t.text = std::string(text.substr(i, j - i));
      t.value = v;
      if (overflow)
        diagnostics.push_back(
            {Severity::error, {file, t.line, t.column}, "integer literal too large: " + t.text, excerpt(t.line)});
      advance(j - i);
      out.push_back(std::move(t));
      continue;
    }
    bool matched = false;
    for (auto p : kPuncts) {
      if (text.substr(i, p.size()) == p) {
        t.kind = Tok::punct;
        t.text = std::string(p);
        advance(p.size());
        out.push_back(std::move(t));
        matched = true;
        break;
      }
    }
    if (matched) continue;
    t.kind = Tok::bad;
    // Keep a whole UTF-8 sequence together so the message shows the character.
    std::size_t n = 1;
    const auto uc = static_cast<unsigned char>(c);
    if (uc >= 0xC0) {
      while (i + n < text.size() && (static_cast<unsigned char>(text[i + n]) & 0xC0) == 0x80 && n < 4) ++n;
    }
    t.text = std::string(text.substr(i, n));
    advance(n);
    out.push_back(std::move(t));
  }
  Token e;
  e.kind = Tok::end;
  e.line = line;
  e.column = col;
  e.line_start = true;
  out.push_back(e);
  return out;
}

}  // namespace ama::spec::detail
