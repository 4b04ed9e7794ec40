// The few operating-system calls of the node runtime, so that the input-side executables build on Windows
// as well as Linux (CMake option VPSC_INPUT_ONLY; docs/deployment.md#the-input-pc-on-windows).
#pragma once

#include <ctime>
#include <string>

namespace vpsc::platform {

/// Arranges for `on_signal(signal number)` to be called on a thread of its own (never in a signal
/// handler) at each SIGINT/SIGTERM (Windows: Ctrl-C, Ctrl-Break, console close). Call once, first in
/// main, before other threads start (POSIX: they inherit the blocked signals).
void watchShutdownSignals(void (*on_signal)(int));
/// Writing to a closed pipe or socket must be an error return, not the end of the process (POSIX SIGPIPE).
void ignoreBrokenPipe();
std::string hostName();
int processId();
/// Thread-safe gmtime.
std::tm utcTime(std::time_t t);

}  // namespace vpsc::platform
