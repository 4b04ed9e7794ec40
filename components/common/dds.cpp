#include "dds.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <thread>

#include "platform.hpp"
#include "security_identity.hpp"

#include "vpsc/errors.hpp"

namespace vpsc::dds {

Qos::Qos(QosProfile profile) : q_(dds_create_qos()) {
  switch (profile) {
    case QosProfile::kControlStream:
      dds_qset_reliability(q_, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q_, DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::kLatched:
      dds_qset_reliability(q_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q_, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case QosProfile::kStepLog:
      dds_qset_reliability(q_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, 256);
      dds_qset_durability(q_, DDS_DURABILITY_VOLATILE);
      break;
  }
}

dds_domainid_t domainFromEnvironment() {
  const char* text = std::getenv("VPSC_DOMAIN_ID");
  if (text == nullptr || *text == '\0') return DDS_DOMAIN_DEFAULT;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw ConfigError(std::string("VPSC_DOMAIN_ID: expected a DDS domain id in [0, 232], got '") + text +
                      "'");
  }
  return static_cast<dds_domainid_t>(v);
}

Participant::Participant() : domain_(domainFromEnvironment()) {
  // Cyclone would accept a private key that is not the certificate's, and then no peer would accept us.
  checkSecurityIdentityFromEnvironment(domain_);
  p_ = Entity(check(dds_create_participant(domain_, nullptr, nullptr),
                    "create participant (check CYCLONEDDS_URI and VPSC_DOMAIN_ID)"));
}

namespace {
std::atomic<bool> g_shutdown{false};
std::atomic<dds_entity_t> g_guard{0};

void onSignal(int sig) {
  if (g_shutdown.exchange(true)) std::_Exit(128 + sig);  // a second signal: the shutdown hangs, stop now
  const dds_entity_t guard = g_guard.load();
  if (guard > 0) dds_set_guardcondition(guard, true);
}
}  // namespace

void installShutdownHandler() {
  // The guard condition belongs to the library, not to a participant: it outlives them all.
  g_guard = check(dds_create_guardcondition(DDS_CYCLONEDDS_HANDLE), "create shutdown guard condition");
  platform::watchShutdownSignals(onSignal);
}

bool shutdownRequested() {
  return g_shutdown.load();
}

void requestShutdown() {
  g_shutdown = true;
  const dds_entity_t guard = g_guard.load();
  if (guard > 0) dds_set_guardcondition(guard, true);
}

WaitSet::WaitSet(const Participant& participant) {
  // Owned by the library, like the shutdown guard: a waitset may only attach descendants of its owner.
  (void)participant;
  ws_ = Entity(check(dds_create_waitset(DDS_CYCLONEDDS_HANDLE), "create waitset"));
  guard_ = g_guard.load();
  if (guard_ > 0) check(dds_waitset_attach(ws_.get(), guard_, guard_), "attach the shutdown guard");
}

WaitSet::~WaitSet() {
  if (guard_ > 0) dds_waitset_detach(ws_.get(), guard_);
}

void WaitSet::attach(dds_entity_t condition) {
  check(dds_waitset_attach(ws_.get(), condition, condition), "attach a condition to the waitset");
}

bool WaitSet::waitUntil(std::chrono::steady_clock::time_point deadline) {
  if (shutdownRequested()) return false;
  const auto remaining = deadline - std::chrono::steady_clock::now();
  const dds_duration_t timeout =
      std::max<dds_duration_t>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(remaining).count());
  dds_waitset_wait(ws_.get(), nullptr, 0, timeout);
  return !shutdownRequested();
}

}  // namespace vpsc::dds
