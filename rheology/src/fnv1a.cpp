#include "vibrheo/rheology/fnv1a.hpp"

#include <cinttypes>
#include <cstdio>

namespace vibrheo::rheology {

std::string Fnv1a::hex() const {
  char out[24];
  std::snprintf(out, sizeof out, "%016" PRIx64, h_);
  return out;
}

}  // namespace vibrheo::rheology
