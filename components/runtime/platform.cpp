#include "platform.hpp"

#include <thread>

#ifdef _WIN32
#include <process.h>
#include <windows.h>
#else
#include <pthread.h>
#include <signal.h>
#include <unistd.h>
#endif

namespace vpsc::platform {

#ifdef _WIN32

namespace {
void (*g_on_signal)(int) = nullptr;
BOOL WINAPI consoleHandler(DWORD type) {
  // Runs on a thread the system creates for it: the same contract as the POSIX watcher thread.
  if (g_on_signal) g_on_signal(type == CTRL_C_EVENT ? 2 : 15);
  return TRUE;
}
}  // namespace

void watchShutdownSignals(void (*on_signal)(int)) {
  g_on_signal = on_signal;
  SetConsoleCtrlHandler(consoleHandler, TRUE);
}
void ignoreBrokenPipe() {}  // Windows has no SIGPIPE
std::string hostName() {
  char name[MAX_COMPUTERNAME_LENGTH + 1] = "";
  DWORD n = sizeof name;
  return GetComputerNameA(name, &n) ? std::string(name, n) : std::string();
}
int processId() {
  return _getpid();
}
std::tm utcTime(std::time_t t) {
  std::tm tm{};
  gmtime_s(&tm, &t);
  return tm;
}

#else

void watchShutdownSignals(void (*on_signal)(int)) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, on_signal] {
    for (;;) {
      int sig = 0;
      if (sigwait(&set, &sig) == 0) on_signal(sig);
    }
  }).detach();
}
void ignoreBrokenPipe() {
  ::signal(SIGPIPE, SIG_IGN);
}
std::string hostName() {
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return host;
}
int processId() {
  return static_cast<int>(getpid());
}
std::tm utcTime(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  return tm;
}

#endif

}  // namespace vpsc::platform
