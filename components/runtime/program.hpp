// What every vpsc executable shares, DDS or not: the log line format, the shutdown request (SIGINT/SIGTERM,
// Ctrl-C on Windows) and a main() wrapper that turns errors into exit codes (2: bad params or flags, 1: any
// other failure). DDS-free, so that the input PC's programs (vpsc-input-send, vpsc-input-device) build for
// Windows with MinGW, where this version of Cyclone DDS does not; the DDS nodes get the same through node.hpp.
#pragma once

#include <functional>
#include <string>

namespace vpsc::program {

// ---- log lines: "<UTC time> <program> <LEVEL> <message>" on stderr ----
enum class Level { kInfo, kWarn, kError };
void setName(const std::string& name);
const std::string& name();
void log(Level level, const std::string& message);
inline void info(const std::string& m) {
  log(Level::kInfo, m);
}
inline void warn(const std::string& m) {
  log(Level::kWarn, m);
}

// ---- shutdown ----
/// Starts watching SIGINT/SIGTERM (Windows: Ctrl-C, Ctrl-Break, console close) on a thread of its own; the
/// first sets shutdownRequested(), a second ends the process at once (a shutdown that hangs). Call first in
/// main, before any other thread starts; runMain does. Later calls do nothing.
void installShutdownHandler();
/// Whether a shutdown signal arrived (or requestShutdown() was called).
bool shutdownRequested();
void requestShutdown();
/// `wake` is called (from the signal thread) when shutdown is requested: a waiting loop's way to wake up
/// early (the DDS runtime sets its waitsets' guard condition). One at a time; nullptr clears it.
void onShutdownRequest(void (*wake)());

/// Sets the program's name for the log, installs the shutdown handler, ignores broken pipes (a closed log
/// pipe must not kill a program mid-run), then runs body(): its value is the exit code; cli::UsageError ->
/// the message and `usage`, exit 2; ConfigError -> the message, exit 2; any other exception -> exit 1.
int runMain(const std::string& program_name, const std::string& usage, const std::function<int()>& body);

}  // namespace vpsc::program
