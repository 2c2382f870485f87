// Packing numbers and strings into the byte strings the ranks of an MPI job exchange
// (Cluster::Broadcast, Cluster::Gather). Every rank runs the same binary, so a number
// travels as its bytes.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace cascade::parallel {

template <class T>
void Put(std::string* out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

/// Reads a T at `*at` and moves past it; false (nothing read) when the bytes end first.
template <class T>
bool Take(const std::string& in, size_t* at, T* value) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (*at > in.size() || sizeof(T) > in.size() - *at) return false;
  std::memcpy(value, in.data() + *at, sizeof(T));
  *at += sizeof(T);
  return true;
}

inline void PutString(std::string* out, const std::string& s) {
  Put(out, static_cast<uint64_t>(s.size()));
  out->append(s);
}

inline bool TakeString(const std::string& in, size_t* at, std::string* s) {
  uint64_t n = 0;
  if (!Take(in, at, &n) || n > in.size() - *at) return false;
  s->assign(in, *at, n);
  *at += n;
  return true;
}

}  // namespace cascade::parallel
