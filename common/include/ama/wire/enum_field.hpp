#pragma once
// Enumeration fields of received samples hold whatever integer the sender chose.

#include <cstring>
#include <type_traits>

namespace ama::wire {

/// An enum field of a received sample as its integer. Its bytes are read as the underlying type:
/// loading them as the enum type is undefined for a value outside the enumeration, and the value
/// is then compared with the enumerators as a number.
template <class E>
long long enum_field(const E& field) {
  static_assert(std::is_enum_v<E>);
  std::underlying_type_t<E> v{};
  std::memcpy(&v, &field, sizeof v);
  return static_cast<long long>(v);
}

}  // namespace ama::wire
