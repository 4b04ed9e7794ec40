// The start-up check of a process's DDS Security identity (components/common/security_identity.hpp): which
// certificate and key a Cyclone config list gives a participant, and that a key which is not the
// certificate's is refused naming both files. Keys and certificates are made here with OpenSSL (P-256, as
// launch-scripts/security.sh makes them).
#include <gtest/gtest.h>
#include <openssl/ec.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "security_identity.hpp"
#include "vpsc/errors.hpp"

namespace {

using vpsc::dds::checkSecurityIdentity;
using vpsc::dds::SecurityIdentity;
using vpsc::dds::securityIdentityFromConfig;

constexpr uint32_t kDomainDefault = UINT32_MAX;

class SecurityIdentityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("vpsc-security-identity-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  /// A config fragment with one <Security> element naming `cert` and `key` (inside <Domain id=...>).
  static std::string fragment(const std::string& cert, const std::string& key,
                              const std::string& domain = "any") {
    return "<?xml version=\"1.0\"?>\n<!-- a comment with <PrivateKey>not this</PrivateKey> -->\n"
           "<CycloneDDS xmlns=\"https://cdds.io/config\">\n  <Domain id=\"" +
           domain + "\">\n    <Security>\n      <Authentication>\n        <IdentityCertificate>" + cert +
           "</IdentityCertificate>\n        <PrivateKey>\n          " + key +
           "\n        </PrivateKey>\n      </Authentication>\n    </Security>\n  </Domain>\n</CycloneDDS>\n";
  }

  /// A new P-256 key (PEM file) and, if `cert_name` is given, a self-signed certificate for it.
  std::string makeKey(const std::string& key_name, const std::string& cert_name = "") {
    EVP_PKEY* key = EVP_EC_gen("P-256");
    EXPECT_NE(key, nullptr);
    const std::string key_path = (dir_ / key_name).string();
    FILE* f = std::fopen(key_path.c_str(), "w");
    PEM_write_PrivateKey(f, key, nullptr, nullptr, 0, nullptr, nullptr);
    std::fclose(f);
    if (!cert_name.empty()) {
      X509* cert = X509_new();
      ASN1_INTEGER_set(X509_get_serialNumber(cert), 1);
      X509_gmtime_adj(X509_getm_notBefore(cert), 0);
      X509_gmtime_adj(X509_getm_notAfter(cert), 3600);
      X509_set_pubkey(cert, key);
      X509_NAME* name = X509_get_subject_name(cert);
      X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("vpsc"), -1,
                                 -1, 0);
      X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                                 reinterpret_cast<const unsigned char*>("vpsc-test"), -1, -1, 0);
      X509_set_issuer_name(cert, name);
      X509_sign(cert, key, EVP_sha256());
      f = std::fopen((dir_ / cert_name).c_str(), "w");
      PEM_write_X509(f, cert);
      std::fclose(f);
      X509_free(cert);
    }
    EVP_PKEY_free(key);
    return key_path;
  }

  std::filesystem::path dir_;
};

TEST_F(SecurityIdentityTest, FindsTheFragmentAfterTheNetworkConfigAndExpandsItsVariables) {
  const std::string network =
      write("network.xml", "<CycloneDDS><Domain id=\"any\"><General/></Domain></CycloneDDS>");
  setenv("VPSC_TEST_SECURITY_DIR", "/secrets", 1);
  const std::string security = write(
      "id.xml", fragment("file:${VPSC_TEST_SECURITY_DIR}/a.pem", "file:${VPSC_TEST_SECURITY_DIR}/a.key.pem"));
  const auto identity = securityIdentityFromConfig("file://" + network + ", file://" + security, 7);
  ASSERT_TRUE(identity.has_value());
  EXPECT_EQ(identity->certificate, "file:/secrets/a.pem");
  EXPECT_EQ(identity->private_key, "file:/secrets/a.key.pem");  // trimmed, as a path must be
  EXPECT_EQ(identity->config, security);
  // A plain path works as well as file://, and ${CYCLONEDDS_DOMAIN_ID} is the participant's domain.
  const std::string per_domain =
      write("d.xml", fragment("file:/c${CYCLONEDDS_DOMAIN_ID}.pem", "file:/k.pem"));
  EXPECT_EQ(securityIdentityFromConfig(per_domain, 42)->certificate, "file:/c42.pem");
}

TEST_F(SecurityIdentityTest, WithoutSecurityOrWithAnUnreadableSourceThereIsNothingToCheck) {
  const std::string network =
      write("network.xml", "<CycloneDDS><Domain id=\"any\"><General/></Domain></CycloneDDS>");
  EXPECT_FALSE(securityIdentityFromConfig("file://" + network, 0).has_value());
  EXPECT_FALSE(securityIdentityFromConfig("", 0).has_value());
  // Cyclone refuses a missing file itself; the sources after it are never read.
  const std::string security = write("id.xml", fragment("file:/a.pem", "file:/a.key.pem"));
  EXPECT_FALSE(
      securityIdentityFromConfig("file://" + (dir_ / "missing.xml").string() + ",file://" + security, 0));
}

TEST_F(SecurityIdentityTest, OnlyTheDomainsThatApplyAndOnlyTheFirstSecurityElementCount) {
  const std::string both =
      write("both.xml",
            "<CycloneDDS><Domain id=\"5\"><Security><Authentication>"
            "<IdentityCertificate>file:/five.pem</IdentityCertificate><PrivateKey>file:/five.key</PrivateKey>"
            "</Authentication></Security></Domain>"
            "<Domain id=\"any\"><Security><Authentication>"
            "<IdentityCertificate>file:/any.pem</IdentityCertificate><PrivateKey>file:/any.key</PrivateKey>"
            "</Authentication></Security></Domain></CycloneDDS>");
  EXPECT_EQ(securityIdentityFromConfig(both, 5)->certificate, "file:/five.pem");
  EXPECT_EQ(securityIdentityFromConfig(both, 7)->certificate, "file:/any.pem");
  // DDS_DOMAIN_DEFAULT: the first numeric Domain id is taken (Cyclone does the same).
  EXPECT_EQ(securityIdentityFromConfig(both, kDomainDefault)->certificate, "file:/five.pem");
  // Two fragments with security: Cyclone uses the first one's.
  const std::string first = write("first.xml", fragment("file:/first.pem", "file:/first.key"));
  const std::string second = write("second.xml", fragment("file:/second.pem", "file:/second.key"));
  EXPECT_EQ(securityIdentityFromConfig(first + "," + second, 0)->private_key, "file:/first.key");
  // A domain taken in one source decides for the next: domain 9 from the first, so the second's 3 is skipped.
  const std::string nine = write("nine.xml", "<CycloneDDS><Domain id=\"9\"><General/></Domain></CycloneDDS>");
  const std::string three = write("three.xml", fragment("file:/three.pem", "file:/three.key", "3"));
  EXPECT_FALSE(securityIdentityFromConfig(nine + "," + three, kDomainDefault).has_value());
}

TEST_F(SecurityIdentityTest, ReadsInlineXmlWithAnyCaseCommentsAndCdata) {
  const std::string network = write("network.xml", "<CycloneDDS/>");
  const std::string inline_xml =
      "<domain ID=\"any\"><!-- <PrivateKey>file:/no</PrivateKey> --><SECURITY><authentication>"
      "<identitycertificate><![CDATA[file:/a&b.pem]]></identitycertificate>"
      "<privatekey>file:/a&amp;b.key</privatekey><Password>secret</Password></authentication></SECURITY></"
      "domain>";
  const auto identity = securityIdentityFromConfig(network + "," + inline_xml + ",file:///x.xml", 0);
  ASSERT_TRUE(identity.has_value());
  EXPECT_EQ(identity->certificate, "file:/a&b.pem");
  EXPECT_EQ(identity->private_key, "file:/a&b.key");
  EXPECT_EQ(identity->password, "secret");
  EXPECT_NE(identity->config.find("inline XML"), std::string::npos) << identity->config;
}

TEST_F(SecurityIdentityTest, TheCertificatesOwnKeyPasses) {
  const std::string key = makeKey("a.key.pem", "a.pem");
  EXPECT_NO_THROW(checkSecurityIdentity({"file:" + (dir_ / "a.pem").string(), "file://" + key, "", "a.xml"}));
}

TEST_F(SecurityIdentityTest, AnotherKeyIsRefusedNamingBothFiles) {
  makeKey("a.key.pem", "a.pem");
  const std::string other = makeKey("b.key.pem");
  const std::string cert = (dir_ / "a.pem").string();
  try {
    checkSecurityIdentity({"file:" + cert, "file:" + other, "", "/x/config/a.xml"});
    FAIL() << "a key that is not the certificate's was accepted";
  } catch (const vpsc::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the private key '" + other + "' does not belong to the certificate '" + cert + "'"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("CN=vpsc-test,O=vpsc"), std::string::npos) << m;
    EXPECT_NE(m.find("/x/config/a.xml"), std::string::npos) << m;
  }
}

TEST_F(SecurityIdentityTest, UnreadableOrMalformedFilesAreNamed) {
  const std::string key = makeKey("a.key.pem", "a.pem");
  const std::string missing = (dir_ / "missing.pem").string();
  EXPECT_THROW(
      {
        try {
          checkSecurityIdentity({"file:" + missing, "file:" + key, "", "a.xml"});
        } catch (const vpsc::ConfigError& e) {
          EXPECT_NE(std::string(e.what()).find("cannot read the IdentityCertificate '" + missing + "'"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      vpsc::ConfigError);
  // A certificate where the key should be.
  EXPECT_THROW(
      {
        try {
          checkSecurityIdentity(
              {"file:" + (dir_ / "a.pem").string(), "file:" + (dir_ / "a.pem").string(), "", "a.xml"});
        } catch (const vpsc::ConfigError& e) {
          EXPECT_NE(std::string(e.what()).find("is not a PEM private key"), std::string::npos) << e.what();
          throw;
        }
      },
      vpsc::ConfigError);
  // pkcs11: is not checked here (nothing to read); Cyclone reports it.
  EXPECT_NO_THROW(checkSecurityIdentity({"pkcs11:token", "file:" + key, "", "a.xml"}));
}

}  // namespace
