#pragma once
/// \file fnv1a.hpp
/// FNV-1a, 64 bits: the one hash of the project (run names, dataset and file hashes, seeds drawn from names).
/// Not cryptographic: it names and checks content, it does not authenticate it.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace vibrheo::rheology {

class Fnv1a {
public:
  static constexpr std::uint64_t offset_basis = 14695981039346656037ull;
  static constexpr std::uint64_t prime = 1099511628211ull;

  explicit Fnv1a(std::uint64_t start = offset_basis) : h_(start) {}
  Fnv1a& add(const void* data, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      h_ ^= b[i];
      h_ *= prime;
    }
    return *this;
  }
  Fnv1a& add(std::string_view text) { return add(text.data(), text.size()); }
  std::uint64_t value() const { return h_; }
  /// The value as 16 lower-case hex digits.
  std::string hex() const;

private:
  std::uint64_t h_;
};

}  // namespace vibrheo::rheology
