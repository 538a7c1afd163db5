#pragma once
/// Minimal binary (de)serialisation for checkpoints: raw little-endian PODs and vectors with a
/// length prefix. A checkpoint is only ever read back by the same build on the same machine type.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "polyshear/core/errors.h"

namespace polyshear::dem {

template <class T>
void put(std::ostream& os, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void put_vec(std::ostream& os, const std::vector<T>& v) {
  put<std::uint64_t>(os, v.size());
  if (!v.empty()) os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
inline void put_str(std::ostream& os, const std::string& s) {
  put<std::uint64_t>(os, s.size());
  os.write(s.data(), static_cast<std::streamsize>(s.size()));
}
template <class T>
T get(std::istream& is) {
  T v{};
  is.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!is) throw RuntimeFailure("checkpoint: truncated or unreadable file");
  return v;
}
/// The capacity a growing per-pair array is given for `count` elements: 1/64 and 64 more, so that
/// the partial rebuilds that follow, each adding a few pairs, insert without a reallocation
/// (System's reserve_with_slack, and get_vec with slack).
inline std::size_t capacity_with_slack(std::size_t count) { return count + count / 64 + 64; }
/// Reads a vector; with `slack`, its capacity is capacity_with_slack of its length.
template <class T>
void get_vec(std::istream& is, std::vector<T>& v, bool slack = false) {
  const auto n = get<std::uint64_t>(is);
  if (n > (std::uint64_t(1) << 40)) throw RuntimeFailure("checkpoint: corrupt vector length");
  if (slack) v.reserve(capacity_with_slack(static_cast<std::size_t>(n)));
  v.resize(static_cast<std::size_t>(n));
  if (n) is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!is) throw RuntimeFailure("checkpoint: truncated or unreadable file");
}
inline std::string get_str(std::istream& is) {
  const auto n = get<std::uint64_t>(is);
  if (n > (std::uint64_t(1) << 32)) throw RuntimeFailure("checkpoint: corrupt string length");
  std::string s(static_cast<std::size_t>(n), '\0');
  is.read(s.data(), static_cast<std::streamsize>(n));
  if (!is) throw RuntimeFailure("checkpoint: truncated or unreadable file");
  return s;
}

}  // namespace polyshear::dem
