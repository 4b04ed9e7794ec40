// Waiting for a condition in a test instead of sleeping: polled every 5 ms for up to kPatience. C++17 and
// dependency-free, so that the websocketpp tests (C++17 targets) include it too.
#pragma once

#include <chrono>
#include <thread>

namespace vpsc::test {

constexpr auto kPatience = std::chrono::seconds(20);  // a busy 2-core machine may be slow, never this slow

/// True once condition() is true; false if it has not become true within kPatience.
template <class F>
bool waitFor(F&& condition) {
  const auto until = std::chrono::steady_clock::now() + kPatience;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace vpsc::test
