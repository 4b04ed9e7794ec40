// The DDS Security identity a process's Cyclone DDS config gives it, checked before the participant is
// created: Cyclone 0.10's authentication plugin loads the certificate and the private key without checking
// that they belong together, so a process given the wrong key (a copied file, another identity's key in its
// config) starts, and then no handshake with it succeeds. Here that is an error at start-up naming both
// files.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace vpsc::dds {

/// The identity of the first <Security> element (Cyclone uses only the first) that applies to a domain, with
/// its values expanded as Cyclone expands them (${VAR}, ${VAR:-default}, ${CYCLONEDDS_DOMAIN_ID}).
struct SecurityIdentity {
  std::string certificate;  ///< Authentication/IdentityCertificate, e.g. "file:/dir/identities/X/X.pem"
  std::string private_key;  ///< Authentication/PrivateKey
  std::string password;     ///< Authentication/Password (of an encrypted private key; empty: none)
  std::string config;       ///< the config source that holds this <Security> element (a file, or inline)
  /// The two values as the config writes them, before ${VAR} expansion (to name an unset variable).
  std::string certificate_as_written = {}, private_key_as_written = {};
};

/// Reads a Cyclone config list the way Cyclone 0.10 does (the CYCLONEDDS_URI syntax: sources separated by
/// commas, each an XML file -- with or without "file://" -- or inline XML starting with '<'); element names
/// are matched without regard to case, <Domain id="N"> elements for another domain are skipped. `domain` is
/// the participant's (UINT32_MAX: DDS_DOMAIN_DEFAULT, the first numeric Domain id then decides); comments
/// are skipped, elements left open end at the end of the input. Returns nothing without an applicable
/// <Security> element (one lacking a certificate or a private key gives empty values: Cyclone reports it).
/// A source that cannot be read ends the scan: Cyclone refuses it. Throws ConfigError for an abbreviated
/// element name on the path to the identity (Domain, Security, Authentication, IdentityCertificate,
/// PrivateKey, Password), which Cyclone would take but which is not interpreted here.
std::optional<SecurityIdentity> securityIdentityFromConfig(const std::string& config_list, uint32_t domain);

/// Whether Cyclone loads DDS Security for `domain` from this config list: securityIdentityFromConfig finds
/// an applicable <Security> element (and throws as it does). Used for the domain range (dds.cpp).
bool securityInConfig(const std::string& config_list, uint32_t domain);

/// Whether this build can check a key against its certificate (it needs OpenSSL's libcrypto).
bool canCheckSecurityIdentity();

/// Throws ConfigError naming both files unless the private key is the one of the certificate's public key;
/// also when either cannot be read or parsed (naming the file and the config). Values other than "file:" and
/// "data:," (e.g. "pkcs11:") are not checked.
void checkSecurityIdentity(const SecurityIdentity& identity);

/// The above for this process: its config from $CYCLONEDDS_URI, for `domain`. Called by dds::Participant
/// before it creates the participant; does nothing without security in the config.
void checkSecurityIdentityFromEnvironment(uint32_t domain);

}  // namespace vpsc::dds
