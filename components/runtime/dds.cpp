#include "dds.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "platform.hpp"
#include "program.hpp"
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

namespace {

/// The highest domain id Cyclone DDS 0.10 can use with its default port mapping (7400 + 250 * id + offsets
/// must stay below 65536: domain 233 fails with "port numbers (65660, 65661) are out of range").
constexpr long kMaxDomainId = 232;
/// With DDS Security: Cyclone's security plugin refuses ("Can not parse governance file") a governance
/// document that names a domain above 230, so launch-scripts/security.sh's documents cover 0-230, and a
/// participant on 231 or 232 fails with "Could not find domain 231 in governance".
constexpr long kMaxSecureDomainId = 230;

/// Whether CYCLONEDDS_URI loads DDS Security on `domain` (UINT32_MAX: the default domain): read as Cyclone
/// reads it (security_identity.hpp, the same scan as the identity check). A source that cannot be read is
/// left to Cyclone to report.
bool securityConfigured(uint32_t domain) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return uri != nullptr && securityInConfig(uri, domain);
}

}  // namespace

dds_domainid_t domainFromEnvironment() {
  const char* text = std::getenv("VPSC_DOMAIN_ID");
  if (text == nullptr || *text == '\0') return DDS_DOMAIN_DEFAULT;
  // Digits only (strtol alone would take " 7" or "+7"), leading zeros in any number (as
  // launch-scripts/dds-domain.sh), at most 3 significant ones (no overflow).
  const size_t length = std::strlen(text);
  const size_t leading_zeros = std::strspn(text, "0");
  const bool well_formed = std::strspn(text, "0123456789") == length && length - leading_zeros <= 3;
  const long v = well_formed ? std::strtol(text, nullptr, 10) : -1;
  const bool secured = securityConfigured(v < 0 ? UINT32_MAX : static_cast<uint32_t>(v));
  const long max = secured ? kMaxSecureDomainId : kMaxDomainId;
  if (v < 0 || v > max) {
    throw ConfigError(std::string("VPSC_DOMAIN_ID: expected a DDS domain id in [0, ") + std::to_string(max) +
                      (secured ? "] with DDS Security (which CYCLONEDDS_URI loads; [0, " +
                                     std::to_string(kMaxDomainId) + "] without)"
                               : "] (with DDS Security [0, " + std::to_string(kMaxSecureDomainId) + "])") +
                      ", got '" + text + "'");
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
std::atomic<dds_entity_t> g_guard{0};
void setShutdownGuard() {
  const dds_entity_t guard = g_guard.load();
  if (guard > 0) dds_set_guardcondition(guard, true);
}
}  // namespace

void installShutdownHandler() {
  // The guard condition belongs to the library, not to a participant: it outlives them all.
  g_guard = check(dds_create_guardcondition(DDS_CYCLONEDDS_HANDLE), "create shutdown guard condition");
  program::onShutdownRequest(setShutdownGuard);
  program::installShutdownHandler();
}

bool shutdownRequested() {
  return program::shutdownRequested();
}

void requestShutdown() {
  program::requestShutdown();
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
