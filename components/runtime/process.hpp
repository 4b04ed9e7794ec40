// Child processes for the integration tests and the latency benchmark: start a component with arguments and
// environment, its output into a log file, and stop it (SIGTERM, then SIGKILL) or wait for its exit. POSIX.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace vpsc::node {

class ChildProcess {
 public:
  ChildProcess() = default;
  /// Starts `program` with `args`; `env` entries ("NAME=value") are added to this process's environment;
  /// stdout and stderr go to log_file. With new_process_group it leads its own process group (signal()
  /// reaches it and its children, like a Ctrl-C in a terminal). Throws std::runtime_error if it cannot start.
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::vector<std::string>& env, const std::string& log_file,
               bool new_process_group = false);
  ~ChildProcess();  ///< stops it if it still runs
  ChildProcess(ChildProcess&& o) noexcept;
  ChildProcess& operator=(ChildProcess&& o) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running();
  /// Waits up to timeout_s for the exit; true if it exited (then exitCode() is valid).
  bool waitExit(double timeout_s);
  /// The exit status (128 + signal for a signal), -1 while running.
  int exitCode() const { return exit_code_; }
  /// SIGTERM, and SIGKILL if still running after grace_s. Returns the exit code.
  int stop(double grace_s = 5.0);
  /// SIGKILL at once (a crash, for tests).
  void kill();
  /// Sends sig to the process, or to its whole process group if it leads one.
  void signal(int sig);
  pid_t pid() const { return pid_; }
  const std::string& logFile() const { return log_file_; }

 private:
  bool reap(bool block);
  pid_t pid_ = -1;
  int exit_code_ = -1;
  bool group_ = false;
  std::string log_file_;
};

/// The whole text of a file ("" if unreadable).
std::string readFile(const std::string& path);

}  // namespace vpsc::node
