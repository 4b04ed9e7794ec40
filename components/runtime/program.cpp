#include "program.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <mutex>

#include "platform.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::program {

namespace {
std::string g_name = "vpsc";
std::mutex g_log_mutex;
std::atomic<bool> g_shutdown{false};
std::atomic<void (*)()> g_wake{nullptr};
std::once_flag g_handler_installed;

void onSignal(int sig) {
  if (g_shutdown.exchange(true)) std::_Exit(128 + sig);  // a second signal: the shutdown hangs, stop now
  if (void (*wake)() = g_wake.load()) wake();
}
}  // namespace

void setName(const std::string& name) {
  g_name = name;
}
const std::string& name() {
  return g_name;
}

void log(Level level, const std::string& message) {
  const auto now = std::chrono::system_clock::now();
  const long long ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::tm tm = platform::utcTime(static_cast<std::time_t>(ms / 1000));
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", &tm);
  const char* level_name = level == Level::kInfo ? "INFO " : level == Level::kWarn ? "WARN " : "ERROR";
  std::lock_guard<std::mutex> lock(g_log_mutex);
  std::fprintf(stderr, "%s.%03dZ %s %s %s\n", when, static_cast<int>(ms % 1000), g_name.c_str(), level_name,
               message.c_str());
  std::fflush(stderr);
}

void installShutdownHandler() {
  std::call_once(g_handler_installed, [] { platform::watchShutdownSignals(onSignal); });
}

bool shutdownRequested() {
  return g_shutdown.load();
}

void requestShutdown() {
  g_shutdown = true;
  if (void (*wake)() = g_wake.load()) wake();
}

void onShutdownRequest(void (*wake)()) {
  g_wake = wake;
  if (wake && g_shutdown.load()) wake();  // requested before the waker was there
}

int runMain(const std::string& program_name, const std::string& usage, const std::function<int()>& body) {
  setName(program_name);
  platform::ignoreBrokenPipe();
  try {
    installShutdownHandler();
    return body();
  } catch (const cli::UsageError& e) {
    log(Level::kError, e.what());
    std::cerr << usage;
    return 2;
  } catch (const ConfigError& e) {
    log(Level::kError, e.what());
    return 2;
  } catch (const std::exception& e) {
    log(Level::kError, e.what());
    return 1;
  }
}

}  // namespace vpsc::program
