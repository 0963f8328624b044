#pragma once
// Timing, the first part of the util layer: every stage time in the library, the CLI and the
// tests is wall-clock milliseconds on the steady clock, measured the same way.
#include <chrono>

namespace deepimage::util {

using Clock = std::chrono::steady_clock;

// Milliseconds from start to now.
inline double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Milliseconds fn takes to run.
template <class Fn>
double timeMs(Fn&& fn) {
  const auto start = Clock::now();
  fn();
  return msSince(start);
}

}  // namespace deepimage::util
