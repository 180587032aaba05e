#include "ama/common/json_input.hpp"

#include <algorithm>
#include <cmath>

namespace ama::json_input {

namespace {
std::string type_name(const nlohmann::json& j) {
  if (j.is_number_integer()) return "an integer";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}
std::string fmt(double v) {
  std::string s = std::to_string(v);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s;
}
}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t k = 0; k <= m; ++k) d[0][k] = k;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t k = 1; k <= m; ++k) {
      d[i][k] = std::min({d[i - 1][k] + 1, d[i][k - 1] + 1, d[i - 1][k - 1] + (a[i - 1] == b[k - 1] ? 0 : 1)});
      if (i > 1 && k > 1 && a[i - 1] == b[k - 2] && a[i - 2] == b[k - 1])
        d[i][k] = std::min(d[i][k], d[i - 2][k - 2] + 1);
    }
  return d[n][m];
}

std::optional<std::string> closest_key(std::string_view key, const std::vector<std::string>& known) {
  std::optional<std::string> best;
  std::size_t best_d = 0;
  for (const auto& k : known) {
    const auto dist = edit_distance(key, k);
    if (!best || dist < best_d) {
      best = k;
      best_d = dist;
    }
  }
  if (!best || best_d > std::max<std::size_t>(2, key.size() / 3)) return std::nullopt;
  return best;
}

void JsonAt::fail(const std::string& message) const { throw InputError(message + " at " + path_); }

const JsonAt& JsonAt::keys(const std::vector<std::string>& known) const {
  if (!j_->is_object()) fail("expected an object, found " + type_name(*j_));
  for (const auto& [k, v] : j_->items()) {
    if (std::find(known.begin(), known.end(), k) != known.end()) continue;
    std::string msg = "unknown key \"" + k + "\" at " + path_;
    if (auto c = closest_key(k, known))
      msg += "; did you mean \"" + *c + "\"?";
    else {
      msg += "; known keys:";
      for (const auto& n : known) msg += " \"" + n + "\"";
    }
    throw InputError(msg);
  }
  return *this;
}

bool JsonAt::has(const std::string& key) const { return j_->is_object() && j_->contains(key); }

JsonAt JsonAt::at(const std::string& key) const {
  if (!j_->is_object()) fail("expected an object, found " + type_name(*j_));
  auto it = j_->find(key);
  if (it == j_->end()) fail("missing key \"" + key + "\"");
  return JsonAt(*it, path_ + "." + key);
}

std::optional<JsonAt> JsonAt::find(const std::string& key) const {
  if (!j_->is_object()) fail("expected an object, found " + type_name(*j_));
  auto it = j_->find(key);
  if (it == j_->end()) return std::nullopt;
  return JsonAt(*it, path_ + "." + key);
}

std::size_t JsonAt::array_size(std::optional<std::size_t> size) const {
  if (!j_->is_array()) fail("expected an array, found " + type_name(*j_));
  if (size && j_->size() != *size)
    fail("expected an array of " + std::to_string(*size) + " elements, found " + std::to_string(j_->size()));
  return j_->size();
}

JsonAt JsonAt::operator[](std::size_t i) const {
  array_size();
  if (i >= j_->size()) fail("missing element " + std::to_string(i));
  return JsonAt((*j_)[i], path_ + "[" + std::to_string(i) + "]");
}

std::vector<JsonAt> JsonAt::elements() const {
  std::vector<JsonAt> out;
  const auto n = array_size();
  for (std::size_t i = 0; i < n; ++i) out.emplace_back((*j_)[i], path_ + "[" + std::to_string(i) + "]");
  return out;
}

std::vector<std::pair<std::string, JsonAt>> JsonAt::members() const {
  if (!j_->is_object()) fail("expected an object, found " + type_name(*j_));
  std::vector<std::pair<std::string, JsonAt>> out;
  for (const auto& [k, v] : j_->items()) out.emplace_back(k, JsonAt(v, path_ + "." + k));
  return out;
}

double JsonAt::number(double lo, double hi) const {
  if (!j_->is_number()) fail("expected a number, found " + type_name(*j_));
  const double v = j_->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    fail("value " + fmt(v) + " is out of range [" + fmt(lo) + ", " + fmt(hi) + "]");
  return v;
}

std::int64_t JsonAt::integer(std::int64_t lo, std::int64_t hi) const {
  if (!j_->is_number_integer()) fail("expected an integer, found " + type_name(*j_));
  const auto v = j_->get<std::int64_t>();
  if (v < lo || v > hi)
    fail("value " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string JsonAt::string() const {
  if (!j_->is_string()) fail("expected a string, found " + type_name(*j_));
  return j_->get<std::string>();
}

bool JsonAt::boolean() const {
  if (!j_->is_boolean()) fail("expected a boolean, found " + type_name(*j_));
  return j_->get<bool>();
}

double JsonAt::number_or(const std::string& key, double fallback, double lo, double hi) const {
  auto v = find(key);
  return v ? v->number(lo, hi) : fallback;
}
std::int64_t JsonAt::integer_or(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
  auto v = find(key);
  return v ? v->integer(lo, hi) : fallback;
}
std::string JsonAt::string_or(const std::string& key, const std::string& fallback) const {
  auto v = find(key);
  return v ? v->string() : fallback;
}
bool JsonAt::boolean_or(const std::string& key, bool fallback) const {
  auto v = find(key);
  return v ? v->boolean() : fallback;
}
std::vector<std::string> JsonAt::strings_or_empty(const std::string& key) const {
  std::vector<std::string> out;
  if (auto v = find(key))
    for (const auto& e : v->elements()) out.push_back(e.string());
  return out;
}

std::optional<std::string> depth_error(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0, line = 1, column = 1;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i, ++column) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      column = 0;
    }
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        return "JSON nested deeper than " + std::to_string(max_depth) + " levels (arrays and objects) at line " +
               std::to_string(line) + ", column " + std::to_string(column) + " (byte " + std::to_string(i) + ")";
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

nlohmann::json parse(std::string_view text) {
  if (auto e = depth_error(text)) throw InputError(*e);
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number too large for a double
    throw InputError(std::string("malformed JSON: ") + e.what());
  }
}

nlohmann::json parse_or_discarded(std::string_view text, std::string* error) {
  try {
    return parse(text);
  } catch (const InputError& e) {
    if (error) *error = e.what();
    return nlohmann::json(nlohmann::json::value_t::discarded);
  }
}

}  // namespace ama::json_input
