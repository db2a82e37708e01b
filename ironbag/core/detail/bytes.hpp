#pragma once
// Byte-order aware loads and stores of trivially copyable scalars, whatever the host's order
// (the model file is little-endian, PCD binary data too, PLY may be either). Private to the
// library.
#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

namespace ironbag::detail {

/// Loads a T stored in byte order `order` at `p` (no alignment needed; the caller checked bounds).
template <typename T>
T load(const char* p, std::endian order) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (order != std::endian::native) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// Appends `value` to `out` in byte order `order`.
template <typename T>
void store(std::string& out, T value, std::endian order) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (order != std::endian::native) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace ironbag::detail
