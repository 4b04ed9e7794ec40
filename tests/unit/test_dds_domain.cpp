// The DDS domain of every component, from VPSC_DOMAIN_ID (components/runtime/dds.cpp), checked before any
// participant exists: the ids Cyclone DDS 0.10.2 can use -- 0-232 with its default port mapping, 0-230 with
// DDS Security (its security plugin refuses a governance document naming a higher domain) -- and a clear
// error naming the variable, the value and the valid range otherwise.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>

#include "dds.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::dds {
namespace {

/// Sets VPSC_DOMAIN_ID and CYCLONEDDS_URI for one check, and restores the environment afterwards.
class DomainEnvironment {
 public:
  DomainEnvironment(const char* domain, const std::string& uri) {
    for (const char* name : {"VPSC_DOMAIN_ID", "CYCLONEDDS_URI"}) {
      const char* v = std::getenv(name);
      saved_.push_back({name, v != nullptr, v ? v : ""});
    }
    set("VPSC_DOMAIN_ID", domain);
    set("CYCLONEDDS_URI", uri.empty() ? nullptr : uri.c_str());
  }
  ~DomainEnvironment() {
    for (const Saved& s : saved_) set(s.name, s.was_set ? s.value.c_str() : nullptr);
  }

 private:
  static void set(const char* name, const char* value) {
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  struct Saved {
    const char* name;
    bool was_set;
    std::string value;
  };
  std::vector<Saved> saved_;
};

std::string errorFor(const char* domain, const std::string& uri) {
  DomainEnvironment env(domain, uri);
  try {
    const dds_domainid_t d = domainFromEnvironment();
    return "accepted as " + std::to_string(d);
  } catch (const ConfigError& e) {
    return e.what();
  }
}

dds_domainid_t domainFor(const char* domain, const std::string& uri) {
  DomainEnvironment env(domain, uri);
  return domainFromEnvironment();
}

/// A Cyclone config fragment that loads DDS Security (only its <Security> element matters here: the check
/// comes before Cyclone reads it).
std::string securityFragment() {
  const std::string path = std::filesystem::temp_directory_path().string() + "/vpsc-test-dds-domain-" +
                           std::to_string(getpid()) + ".xml";
  std::ofstream(path) << "<?xml version=\"1.0\"?>\n<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
                         "  <Domain id=\"any\">\n    <Security>\n      <Authentication/>\n    </Security>\n"
                         "  </Domain>\n</CycloneDDS>\n";
  return path;
}

const std::string kLoopback = "file://" VPSC_PARAMS_DIR "/dds/loopback.xml";

TEST(DdsDomain, WithoutSecurityEveryIdOfTheDefaultPortMappingIsAccepted) {
  EXPECT_EQ(domainFor(nullptr, kLoopback), DDS_DOMAIN_DEFAULT);
  EXPECT_EQ(domainFor("", kLoopback), DDS_DOMAIN_DEFAULT);
  for (const char* ok : {"0", "7", "230", "231", "232"}) EXPECT_EQ(domainFor(ok, kLoopback), std::atoi(ok));
  EXPECT_EQ(domainFor("232", ""), 232);
  // Digits only, leading zeros allowed in any number (the value counts, not the digits written).
  for (const auto& [text, id] : {std::pair<const char*, int>{"007", 7},
                                 {"000", 0},
                                 {"0000", 0},
                                 {"0192", 192},
                                 {"000000000000000000000232", 232}})
    EXPECT_EQ(domainFor(text, kLoopback), id) << text;
  for (const char* bad :
       {"233", "0233", "300", "-1", "12x", "1e2", " 7", "7 ", "+7", "0x10", "99999999999999999999"}) {
    const std::string e = errorFor(bad, kLoopback);
    EXPECT_NE(
        e.find("VPSC_DOMAIN_ID: expected a DDS domain id in [0, 232] (with DDS Security [0, 230]), got '" +
               std::string(bad) + "'"),
        std::string::npos)
        << e;
  }
}

TEST(DdsDomain, WithSecurityTheIdsAboveTheGovernanceLimitAreRefusedUpFront) {
  const std::string fragment = securityFragment();
  const std::string secured = kLoopback + ",file://" + fragment;
  for (const char* ok : {"0", "187", "230"}) EXPECT_EQ(domainFor(ok, secured), std::atoi(ok));
  for (const char* bad : {"231", "232", "233"}) {
    const std::string e = errorFor(bad, secured);
    EXPECT_NE(e.find("VPSC_DOMAIN_ID: expected a DDS domain id in [0, 230] with DDS Security (which "
                     "CYCLONEDDS_URI loads; [0, 232] without), got '" +
                     std::string(bad) + "'"),
              std::string::npos)
        << e;
  }
  // Inline XML in CYCLONEDDS_URI counts as well; a file that cannot be read is left to Cyclone.
  const std::string inline_xml =
      "<CycloneDDS><Domain><Security><Authentication/></Security></Domain></CycloneDDS>";
  EXPECT_NE(errorFor("231", inline_xml).find("[0, 230] with DDS Security"), std::string::npos);
  EXPECT_EQ(domainFor("231", kLoopback + ",file:///nonexistent/vpsc.xml"), 231);
  std::filesystem::remove(fragment);
}

// The review's misses: forms Cyclone reads as DDS Security that a text search for "<Security" did not see.
TEST(DdsDomain, SecurityIsSeenInEveryFormCycloneReads) {
  const std::string fragment = securityFragment();
  const std::string lowercase =
      "<cyclonedds><domain id=\"any\"><security><authentication/></security></domain></cyclonedds>";
  for (const std::string& secured : {kLoopback + "," + lowercase, kLoopback + "," + fragment,
                                     kLoopback + ", " + fragment, fragment + "," + kLoopback}) {
    const std::string e = errorFor("231", secured);
    EXPECT_NE(e.find("[0, 230] with DDS Security"), std::string::npos) << secured << "\n" << e;
  }
  // The abbreviated form is refused (it cannot be checked), not passed as if without security.
  const std::string e =
      errorFor("231", kLoopback + ",<Domain id=\"any\"><Secu><Authentication/></Secu></Domain>");
  EXPECT_NE(e.find("write the Security section out in full"), std::string::npos) << e;
  std::filesystem::remove(fragment);
}

TEST(DdsDomain, SecurityInACommentOrForAnotherDomainDoesNotNarrowTheRange) {
  const std::string path = std::filesystem::temp_directory_path().string() + "/vpsc-test-dds-domain-c-" +
                           std::to_string(getpid()) + ".xml";
  std::ofstream(path) << "<CycloneDDS><!-- <Security><Authentication/></Security> -->"
                         "<Domain id=\"any\"><General/></Domain></CycloneDDS>\n";
  EXPECT_EQ(domainFor("231", kLoopback + ",file://" + path), 231);
  EXPECT_EQ(domainFor("231", kLoopback + ",<Domain id=\"7\"><Security><Authentication/></Security></Domain>"),
            231);
  // ... while on domain 7 it applies.
  EXPECT_EQ(domainFor("7", kLoopback + ",<Domain id=\"7\"><Security><Authentication/></Security></Domain>"),
            7);
  EXPECT_NE(errorFor("231", kLoopback + ",<Domain id=\"231\"><Security><Authentication/></Security></Domain>")
                .find("[0, 230] with DDS Security"),
            std::string::npos);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vpsc::dds
