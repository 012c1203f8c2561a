#pragma once
/// @file stopwatch.hpp
/// Wall-clock milliseconds since construction, for the backends' per-phase timings.

#include <chrono>

namespace softinv::cpu {

class Stopwatch {
 public:
  [[nodiscard]] double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace softinv::cpu
