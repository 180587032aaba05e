#pragma once
/// A value or the reason there is none; for code paths that report outcomes instead of throwing.

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ama {

struct Failure {
  std::string reason;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Failure f) : reason_(std::move(f.reason)) {}  // NOLINT

  [[nodiscard]] bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  [[nodiscard]] T& value() & {
    if (!value_) throw std::logic_error("Result has no value: " + reason_);
    return *value_;
  }
  [[nodiscard]] const T& value() const& {
    if (!value_) throw std::logic_error("Result has no value: " + reason_);
    return *value_;
  }
  [[nodiscard]] T&& value() && {
    if (!value_) throw std::logic_error("Result has no value: " + reason_);
    return std::move(*value_);
  }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::optional<T> value_;
  std::string reason_;
};

}  // namespace ama
