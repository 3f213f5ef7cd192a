#pragma once
// Seconds on a monotonic clock, for the engine's phase timers and the shear cell's wall times.
#include <chrono>

namespace vibrheo::dem {

inline double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace vibrheo::dem
