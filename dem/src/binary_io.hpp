#pragma once
// Little helpers for the checkpoint format: raw native-endian values with length prefixes.
// Checkpoints are for resuming on the same build, not for exchange (run records are HDF5).
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vibrheo::dem::binary {

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void put(std::ostream& out, const std::vector<T>& v) {
  put<std::uint64_t>(out, v.size());
  if (!v.empty()) out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
inline void put(std::ostream& out, const std::string& s) {
  put<std::uint64_t>(out, s.size());
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

template <class T>
void get(std::istream& in, T& v) {
  if (!in.read(reinterpret_cast<char*>(&v), sizeof(T))) throw std::runtime_error("checkpoint truncated");
}
template <class T>
void get(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(in, n);
  if (n > (1ull << 34)) throw std::runtime_error("checkpoint corrupt (absurd array length)");
  v.resize(n);
  if (n > 0 && !in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))))
    throw std::runtime_error("checkpoint truncated");
}
inline void get(std::istream& in, std::string& s) {
  std::uint64_t n = 0;
  get(in, n);
  if (n > (1u << 24)) throw std::runtime_error("checkpoint corrupt (absurd string length)");
  s.resize(n);
  if (n > 0 && !in.read(s.data(), static_cast<std::streamsize>(n))) throw std::runtime_error("checkpoint truncated");
}

}  // namespace vibrheo::dem::binary
