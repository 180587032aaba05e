#pragma once
// Strict reading of JSON input files: every value is read through a JsonAt, which knows its JSON path
// ("$.updates[0].goals"), so that unknown keys, wrong types and out-of-range values are errors naming
// where they are, and an unknown key names the closest known key.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ama::json_input {

/// A bad input value; what() ends with the JSON path of the value ("... at $.grid.rows").
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Levenshtein distance (insertions, deletions, substitutions, adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The known key closest to `key`, if it is close enough to be a plausible misspelling.
std::optional<std::string> closest_key(std::string_view key, const std::vector<std::string>& known);

/// A JSON value and its path. Does not own the value.
class JsonAt {
 public:
  explicit JsonAt(const nlohmann::json& j, std::string path = "$") : j_(&j), path_(std::move(path)) {}

  const nlohmann::json& json() const { return *j_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& message) const;

  /// Requires an object whose keys are all in `known`; an unknown key is an error with the closest key.
  const JsonAt& keys(const std::vector<std::string>& known) const;
  bool has(const std::string& key) const;
  /// A required member.
  JsonAt at(const std::string& key) const;
  /// An optional member.
  std::optional<JsonAt> find(const std::string& key) const;

  /// Requires an array (of `size` elements when given).
  std::size_t array_size(std::optional<std::size_t> size = std::nullopt) const;
  JsonAt operator[](std::size_t i) const;
  /// Every element of an array, with its path.
  std::vector<JsonAt> elements() const;
  /// Every member of an object, with its path.
  std::vector<std::pair<std::string, JsonAt>> members() const;

  double number(double lo = -1e300, double hi = 1e300) const;
  std::int64_t integer(std::int64_t lo = INT64_MIN, std::int64_t hi = INT64_MAX) const;
  std::string string() const;
  bool boolean() const;

  double number_or(const std::string& key, double fallback, double lo = -1e300, double hi = 1e300) const;
  std::int64_t integer_or(const std::string& key, std::int64_t fallback, std::int64_t lo = INT64_MIN,
                          std::int64_t hi = INT64_MAX) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::vector<std::string> strings_or_empty(const std::string& key) const;

 private:
  const nlohmann::json* j_;
  std::string path_;
};

/// The deepest nesting of arrays and objects any JSON input may have (files and package fields;
/// docs/wire.md). Real inputs nest fewer than 10 levels.
inline constexpr std::size_t kMaxJsonDepth = 256;

/// Without building anything: where `text` nests arrays and objects deeper than `max_depth`, as
/// "JSON nested deeper than 256 levels at line 1, column 257 (byte 256)"; nothing when it does not.
std::optional<std::string> depth_error(std::string_view text, std::size_t max_depth = kMaxJsonDepth);

/// Parses `text` after checking its depth (depth_error); a syntax error names the byte where it is.
/// Every JSON input of the project is read through this function. Throws InputError.
nlohmann::json parse(std::string_view text);

/// parse() without exceptions: the value, or a discarded value (`is_discarded()`) with the reason
/// in `*error` when given.
nlohmann::json parse_or_discarded(std::string_view text, std::string* error = nullptr);

}  // namespace ama::json_input
