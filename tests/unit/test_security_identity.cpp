// The start-up check of a process's DDS Security identity (components/runtime/security_identity.hpp): which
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
using vpsc::dds::checkSecurityIdentityFromEnvironment;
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

  /// The ConfigError message of checkSecurityIdentityFromEnvironment(domain) with CYCLONEDDS_URI set to
  /// `uri` (restored afterwards), or "accepted".
  static std::string startupErrorFor(const std::string& uri, uint32_t domain = 0) {
    const char* saved = std::getenv("CYCLONEDDS_URI");
    const std::string saved_value = saved ? saved : "";
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    std::string result = "accepted";
    try {
      checkSecurityIdentityFromEnvironment(domain);
    } catch (const vpsc::ConfigError& e) {
      result = e.what();
    }
    if (saved)
      setenv("CYCLONEDDS_URI", saved_value.c_str(), 1);
    else
      unsetenv("CYCLONEDDS_URI");
    return result;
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

// The review's repro: Cyclone 0.10 takes element names abbreviated to a unique prefix and elements left
// unclosed in inline XML; neither may hide a key that is not the certificate's.
TEST_F(SecurityIdentityTest, AbbreviatedSecurityElementsAreRefusedAskingForTheSectionInFull) {
  const std::string cert = "file:" + (dir_ / "a.pem").string();
  makeKey("a.key.pem", "a.pem");
  const std::string other_key = "file:" + makeKey("b.key.pem");
  const std::string network =
      write("network.xml", "<CycloneDDS><Domain id=\"any\"><General/></Domain></CycloneDDS>");
  const std::string auth = "<Authentication><IdentityCertificate>" + cert +
                           "</IdentityCertificate><PrivateKey>" + other_key +
                           "</PrivateKey></Authentication>";
  for (const std::string& abbreviated :
       {"<Domain id=\"any\"><Secu>" + auth + "</Secu></Domain>",
        "<Domain id=\"any\"><security><Authent><IdentityCertificate>" + cert +
            "</IdentityCertificate><PrivateKey>" + other_key + "</PrivateKey></Authent></security></Domain>",
        "<Domain id=\"any\"><Security><Authentication><IdentityCertificate>" + cert +
            "</IdentityCertificate><PrivateK>" + other_key +
            "</PrivateK></Authentication></Security></Domain>",
        "<Domain id=\"any\"><Security><Authentication><IdentityCe>" + cert + "</IdentityCe><privatek>" +
            other_key + "</privatek></Authentication></Security></Domain>"}) {
    const std::string e = startupErrorFor(network + "," + abbreviated);
    EXPECT_NE(e.find("write the Security section out in full"), std::string::npos) << abbreviated << "\n"
                                                                                   << e;
    EXPECT_NE(e.find("abbreviated"), std::string::npos) << e;
  }
  // In a Domain for another domain it does not matter (Cyclone skips it).
  EXPECT_EQ(startupErrorFor(network + ",<Domain id=\"7\"><Secu>" + auth + "</Secu></Domain>", 3), "accepted");
}

TEST_F(SecurityIdentityTest, UnclosedElementsEndAtTheEndOfTheInputAndTheirKeyIsChecked) {
  const std::string cert = "file:" + (dir_ / "a.pem").string();
  makeKey("a.key.pem", "a.pem");
  const std::string other_key = "file:" + makeKey("b.key.pem");
  const std::string network = write("network.xml", "<CycloneDDS/>");
  for (const std::string& unclosed :
       {"<Domain id=\"any\"><Security><Authentication><IdentityCertificate>" + cert +
            "</IdentityCertificate><PrivateKey>" + other_key,
        "<Domain id=\"any\"><Security><Authentication><IdentityCertificate>" + cert + "</><PrivateKey>" +
            other_key + "</></>",
        "<CycloneDDS><Domain id=\"any\"><Security><Authentication><PrivateKey>" + other_key +
            "</PrivateKey><IdentityCertificate>" + cert + "\n"}) {
    const std::string e = startupErrorFor(network + "," + unclosed);
    EXPECT_NE(e.find("does not belong to the certificate"), std::string::npos) << unclosed << "\n" << e;
  }
}

TEST_F(SecurityIdentityTest, AnUnsetVariableInAPathIsNamed) {
  const std::string key = makeKey("a.key.pem", "a.pem");
  const char* saved = std::getenv("VPSC_SECURITY_DIR");
  const std::string saved_value = saved ? saved : "";
  const std::string config =
      write("id.xml",
            fragment("file:${VPSC_SECURITY_DIR}/identities/vpsc-monitor/vpsc-monitor.pem", "file:" + key));
  for (const char* value : {static_cast<const char*>(nullptr), ""}) {
    if (value)
      setenv("VPSC_SECURITY_DIR", value, 1);
    else
      unsetenv("VPSC_SECURITY_DIR");
    const std::string e = startupErrorFor(config);
    EXPECT_NE(e.find("cannot read the IdentityCertificate '/identities/vpsc-monitor/vpsc-monitor.pem'"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("VPSC_SECURITY_DIR is unset or empty"), std::string::npos) << e;
    EXPECT_NE(e.find("${VPSC_SECURITY_DIR}/identities/vpsc-monitor/vpsc-monitor.pem"), std::string::npos)
        << e;
  }
  if (saved)
    setenv("VPSC_SECURITY_DIR", saved_value.c_str(), 1);
  else
    unsetenv("VPSC_SECURITY_DIR");
}

TEST_F(SecurityIdentityTest, AnEncryptedKeyWithoutOrWithAWrongPasswordAndADirectoryAreSaidSo) {
  const std::string plain_key = makeKey("a.key.pem", "a.pem");
  const std::string cert = "file:" + (dir_ / "a.pem").string();
  // The same key, encrypted with the password "right".
  FILE* in = std::fopen(plain_key.c_str(), "r");
  EVP_PKEY* key = PEM_read_PrivateKey(in, nullptr, nullptr, nullptr);
  std::fclose(in);
  ASSERT_NE(key, nullptr);
  const std::string encrypted = (dir_ / "a.enc.key.pem").string();
  FILE* out = std::fopen(encrypted.c_str(), "w");
  PEM_write_PrivateKey(out, key, EVP_aes_256_cbc(), nullptr, 0, nullptr, const_cast<char*>("right"));
  std::fclose(out);
  EVP_PKEY_free(key);
  auto errorFor = [&](const std::string& key_value, const std::string& password) {
    try {
      checkSecurityIdentity({cert, key_value, password, "a.xml"});
      return std::string("accepted");
    } catch (const vpsc::ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(errorFor("file:" + encrypted, "right"), "accepted");
  std::string e = errorFor("file:" + encrypted, "");
  EXPECT_NE(e.find("is encrypted and a.xml gives no Password"), std::string::npos) << e;
  EXPECT_EQ(e.find("Password is wrong"), std::string::npos) << e;
  e = errorFor("file:" + encrypted, "wrong");
  EXPECT_NE(e.find("is encrypted and the Password a.xml gives for it is wrong"), std::string::npos) << e;
  e = errorFor("file:" + dir_.string(), "");
  EXPECT_NE(e.find("cannot read the PrivateKey '" + dir_.string() + "' (named in a.xml): it is a directory"),
            std::string::npos)
      << e;
}

}  // namespace
