#include "security_identity.hpp"

#include <dds/ddsrt/environ.h>
#include <dds/ddsrt/heap.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "vpsc/errors.hpp"

#if VPSC_HAVE_OPENSSL
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#endif

namespace vpsc::dds {

namespace {

bool equalsIgnoringCase(const std::string& a, const char* b) {
  const size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

std::string trimmed(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

/// XML character data with the five predefined entities and numeric character references (ASCII) decoded.
std::string decodeEntities(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const size_t semi = s.find(';', i);
    if (semi == std::string::npos) {
      out += s.substr(i);
      break;
    }
    const std::string name = s.substr(i + 1, semi - i - 1);
    if (name == "amp")
      out += '&';
    else if (name == "lt")
      out += '<';
    else if (name == "gt")
      out += '>';
    else if (name == "quot")
      out += '"';
    else if (name == "apos")
      out += '\'';
    else if (name.size() > 1 && name[0] == '#')
      out += static_cast<char>(
          std::strtol(name.c_str() + (name[1] == 'x' ? 2 : 1), nullptr, name[1] == 'x' ? 16 : 10));
    else
      out += s.substr(i, semi - i + 1);
    i = semi;
  }
  return out;
}

/// Expands a config value exactly as Cyclone does before it stores it.
std::string expandLikeCyclone(const std::string& value, uint32_t domain) {
  char* expanded = ddsrt_expand_envvars(value.c_str(), domain);
  if (expanded == nullptr) return value;  // a malformed ${...}: Cyclone reports it
  std::string result(expanded);
  ddsrt_free(expanded);
  return result;
}

/// A case-insensitive proper prefix of `full`: a name Cyclone 0.10 would take as `full` abbreviated, if no
/// sibling shares the prefix.
bool isAbbreviationOf(const std::string& name, const char* full) {
  const size_t n = std::strlen(full);
  if (name.empty() || name.size() >= n) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(name[i])) !=
        std::tolower(static_cast<unsigned char>(full[i])))
      return false;
  }
  return true;
}

/// Walks one config source's XML as Cyclone 0.10 reads it -- element names without regard to case, unclosed
/// elements ending at the end of the input, "</>" closing the innermost one -- tracking which <Domain>
/// elements apply, until it has seen the first applicable <Security> element. Cyclone also takes an element
/// name abbreviated to a prefix no sibling shares; on the path to the identity (Domain, Security,
/// Authentication, IdentityCertificate, PrivateKey, Password) such a name is refused here with a
/// ConfigError rather than guessed at: which siblings exist is Cyclone's table, not ours.
class ConfigScan {
 public:
  ConfigScan(uint32_t domain, std::string source_name) : domain_(domain), source_(std::move(source_name)) {}

  /// Scans `text` from `pos`; returns the position after the last top-level element (inline sources end
  /// there, as Cyclone's parser does), or the end of `text`, where every element still open ends. Sets
  /// found() once an applicable <Security> element was read.
  size_t scan(const std::string& text, size_t pos, bool stop_after_top_level) {
    while (pos < text.size() && !done_) {
      if (text.compare(pos, 4, "<!--") == 0) {
        pos = skipPast(text, pos, "-->");
      } else if (text.compare(pos, 2, "<?") == 0) {
        pos = skipPast(text, pos, "?>");
      } else if (text.compare(pos, 9, "<![CDATA[") == 0) {
        const size_t end = text.find("]]>", pos + 9);
        addText(text.substr(pos + 9, (end == std::string::npos ? text.size() : end) - pos - 9), false);
        pos = end == std::string::npos ? text.size() : end + 3;
      } else if (text.compare(pos, 2, "<!") == 0) {
        pos = skipPast(text, pos, ">");
      } else if (text.compare(pos, 2, "</") == 0) {
        pos = skipPast(text, pos, ">");
        close();
        if (stop_after_top_level && stack_.empty()) return pos;
      } else if (text[pos] == '<') {
        pos = openTag(text, pos + 1);
        if (stop_after_top_level && stack_.empty()) return pos;
      } else {
        const size_t end = text.find('<', pos);
        addText(text.substr(pos, (end == std::string::npos ? text.size() : end) - pos), true);
        pos = end == std::string::npos ? text.size() : end;
      }
    }
    while (!stack_.empty() && !done_) close();  // the end of the input closes what is still open
    return pos;
  }
  bool found() const { return done_; }
  const SecurityIdentity& identity() const { return identity_; }
  /// The domain id as the Domain elements seen so far leave it (the next source starts from it).
  uint32_t domain() const { return domain_; }

 private:
  /// What an element is on the path to the identity; everything else is kOther.
  enum class Kind {
    kRoot,
    kDomain,
    kSecurity,
    kAuthentication,
    kCertificate,
    kPrivateKey,
    kPassword,
    kOther
  };
  struct Element {
    std::string name, text;
    bool skipped;  ///< inside a <Domain> for another domain
    Kind kind;
  };

  static size_t skipPast(const std::string& text, size_t pos, const char* end) {
    const size_t at = text.find(end, pos);
    return at == std::string::npos ? text.size() : at + std::strlen(end);
  }

  [[noreturn]] void refuseAbbreviation(const std::string& name, const char* full) const {
    throw ConfigError(
        "DDS Security: the element <" + name + "> in " + source_ + " looks abbreviated (Cyclone DDS " +
        "reads a unique prefix as the whole name, here <" + full + ">); vpsc checks the " +
        "process's security identity before Cyclone starts and does not interpret abbreviated " +
        "names: write the Security section out in full (Domain, Security, Authentication, " +
        "IdentityCertificate, PrivateKey, Password, each spelt out)");
  }

  /// The kind of an element named `name` inside `parent` (nullptr: at the top of the source), refusing an
  /// abbreviation of a name on the path to the identity.
  Kind classify(const Element* parent, const std::string& name) const {
    struct Child {
      const char* name;
      Kind kind;
    };
    std::vector<Child> children;
    const Kind parent_kind = parent == nullptr ? Kind::kRoot : parent->kind;
    // The top of a source is CycloneDDS, or (inline, as Cyclone allows) what is inside it. Under the root,
    // DDSI2E/DDSI2 and DDSSecurity are Cyclone's old places of Domain and Domain/Security.
    if (parent == nullptr) children.push_back({"CycloneDDS", Kind::kRoot});
    switch (parent_kind) {
      case Kind::kRoot:
        children.insert(children.end(), {{"Domain", Kind::kDomain},
                                         {"DDSI2E", Kind::kDomain},
                                         {"DDSI2", Kind::kDomain},
                                         {"DDSSecurity", Kind::kSecurity},
                                         {"Security", Kind::kSecurity}});
        break;
      case Kind::kDomain:
        children.insert(children.end(), {{"Security", Kind::kSecurity}, {"DDSSecurity", Kind::kSecurity}});
        break;
      case Kind::kSecurity:
        children.push_back({"Authentication", Kind::kAuthentication});
        break;
      case Kind::kAuthentication:
        children.insert(children.end(), {{"IdentityCertificate", Kind::kCertificate},
                                         {"PrivateKey", Kind::kPrivateKey},
                                         {"Password", Kind::kPassword}});
        break;
      default:
        break;
    }
    for (const Child& c : children)
      if (equalsIgnoringCase(name, c.name)) return c.kind;
    for (const Child& c : children)
      if (isAbbreviationOf(name, c.name)) refuseAbbreviation(name, c.name);
    return Kind::kOther;
  }

  size_t openTag(const std::string& text, size_t pos) {
    size_t p = pos;
    while (p < text.size() && !std::isspace(static_cast<unsigned char>(text[p])) && text[p] != '>' &&
           text[p] != '/')
      ++p;
    const bool skipped = !stack_.empty() && stack_.back().skipped;
    Element e{text.substr(pos, p - pos), "", skipped, Kind::kOther};
    if (!skipped) e.kind = classify(stack_.empty() ? nullptr : &stack_.back(), e.name);
    std::string id_attribute;
    bool has_id = false;
    // Attributes: name="value" or name='value'.
    while (p < text.size() && text[p] != '>' && text.compare(p, 2, "/>") != 0) {
      if (std::isspace(static_cast<unsigned char>(text[p]))) {
        ++p;
        continue;
      }
      size_t n = p;
      while (n < text.size() && text[n] != '=' && text[n] != '>' &&
             !std::isspace(static_cast<unsigned char>(text[n])))
        ++n;
      const std::string attribute = text.substr(p, n - p);
      p = n;
      while (p < text.size() && (std::isspace(static_cast<unsigned char>(text[p])) || text[p] == '=')) ++p;
      if (p < text.size() && (text[p] == '"' || text[p] == '\'')) {
        const size_t close_quote = text.find(text[p], p + 1);
        const size_t value_end = close_quote == std::string::npos ? text.size() : close_quote;
        if (equalsIgnoringCase(attribute, "id")) {
          id_attribute = decodeEntities(text.substr(p + 1, value_end - p - 1));
          has_id = true;
        } else if (e.kind == Kind::kDomain && isAbbreviationOf(attribute, "Id")) {
          refuseAbbreviation(e.name + " " + attribute + "=...", "Domain Id=...");
        }
        p = value_end + 1;
      }
    }
    const bool self_closing = text.compare(p, 2, "/>") == 0;
    p = std::min(text.size(), p + (self_closing ? 2 : 1));
    if (e.kind == Kind::kDomain && has_id) e.skipped = !domainApplies(id_attribute);
    if (!e.skipped && capture_depth_ == 0 && e.kind == Kind::kSecurity) capture_depth_ = stack_.size() + 1;
    stack_.push_back(e);
    if (self_closing) close();
    return p;
  }

  /// Cyclone 0.10 (uf_domainId): "any" applies; a number applies if no Domain id was taken yet (domain
  /// default) or it is the one taken, and then it is taken.
  bool domainApplies(const std::string& id) {
    const std::string v = trimmed(id);
    if (equalsIgnoringCase(v, "any")) return true;
    char* end = nullptr;
    const unsigned long n = std::strtoul(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n >= UINT32_MAX) return true;  // malformed: Cyclone refuses the config
    if (domain_ == UINT32_MAX || domain_ == n) {
      domain_ = static_cast<uint32_t>(n);
      return true;
    }
    return false;
  }

  void addText(const std::string& chars, bool decode) {
    if (!stack_.empty()) stack_.back().text += decode ? decodeEntities(chars) : chars;
  }

  void close() {
    if (stack_.empty()) return;
    const Element e = stack_.back();
    stack_.pop_back();
    if (capture_depth_ == 0 || e.skipped) return;
    const std::string as_written = trimmed(e.text);
    const std::string value = expandLikeCyclone(as_written, domain_);
    if (e.kind == Kind::kCertificate) {
      identity_.certificate = value;
      identity_.certificate_as_written = as_written;
    } else if (e.kind == Kind::kPrivateKey) {
      identity_.private_key = value;
      identity_.private_key_as_written = as_written;
    } else if (e.kind == Kind::kPassword) {
      identity_.password = value;
    }
    if (stack_.size() + 1 == capture_depth_) {
      identity_.config = source_;
      done_ = true;
    }
  }

  uint32_t domain_;
  std::string source_;
  std::vector<Element> stack_;
  size_t capture_depth_ = 0;  ///< the stack depth of the <Security> element being read (0: none)
  bool done_ = false;
  SecurityIdentity identity_;
};

bool readFile(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  text = s.str();
  return true;
}

}  // namespace

std::optional<SecurityIdentity> securityIdentityFromConfig(const std::string& config_list, uint32_t domain) {
  // The sources as ddsi_config_init splits them; the Domain ids seen carry over from source to source.
  uint32_t effective_domain = domain;
  size_t cursor = 0;
  auto skipSeparators = [&] {
    while (cursor < config_list.size() &&
           (std::isspace(static_cast<unsigned char>(config_list[cursor])) || config_list[cursor] == ','))
      ++cursor;
  };
  skipSeparators();
  while (cursor < config_list.size()) {
    if (config_list[cursor] == '<') {
      ConfigScan scan(effective_domain, "CYCLONEDDS_URI+" + std::to_string(cursor) + " (inline XML)");
      cursor = scan.scan(config_list, cursor, true);
      if (scan.found()) return scan.identity();
      effective_domain = scan.domain();
    } else {
      const size_t comma = config_list.find(',', cursor);
      std::string token =
          config_list.substr(cursor, comma == std::string::npos ? std::string::npos : comma - cursor);
      cursor = comma == std::string::npos ? config_list.size() : comma + 1;
      std::string text;
      if (!readFile(token, text)) {
        if (token.compare(0, 7, "file://") != 0 || !readFile(token.substr(7), text)) return std::nullopt;
        token = token.substr(7);
      }
      ConfigScan scan(effective_domain, token);
      scan.scan(text, 0, false);
      if (scan.found()) return scan.identity();
      effective_domain = scan.domain();
    }
    skipSeparators();
  }
  return std::nullopt;
}

bool securityInConfig(const std::string& config_list, uint32_t domain) {
  return securityIdentityFromConfig(config_list, domain).has_value();
}

/// For a path that cannot be read: the variables its value as written uses ("${NAME}", "${NAME:-...}")
/// that are unset or empty here, as "; NAME is unset or empty, and the config's value '...' uses it".
std::string unsetVariablesHint(const std::string& as_written) {
  std::string hint;
  for (size_t at = as_written.find("${"); at != std::string::npos; at = as_written.find("${", at + 2)) {
    size_t end = at + 2;
    while (end < as_written.size() &&
           (std::isalnum(static_cast<unsigned char>(as_written[end])) || as_written[end] == '_'))
      ++end;
    const std::string name = as_written.substr(at + 2, end - at - 2);
    const char* value = std::getenv(name.c_str());
    if (!name.empty() && (value == nullptr || *value == '\0') &&
        hint.find(" " + name + " ") == std::string::npos)
      hint += "; " + name + " is unset or empty, and the config's value '" + as_written + "' uses it";
  }
  return hint;
}

#if VPSC_HAVE_OPENSSL

namespace {

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct PkeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};

/// OpenSSL's queued errors as one line (and the queue cleared).
std::string opensslErrors() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out.empty() ? "no details from OpenSSL" : out;
}

/// One configured item's PEM text, and how to name it in a message (its file's path, or "inline data:, in
/// CONFIG").
struct PemItem {
  std::string pem, name;
};

/// As Cyclone's authentication plugin reads a value: "file:PATH" or "file://PATH", "data:,PEM"; anything
/// else (pkcs11:) is not checked here.
std::optional<PemItem> loadPem(const std::string& value, const std::string& as_written, const char* element,
                               const SecurityIdentity& identity) {
  size_t p = 0;
  while (p < value.size() && (value[p] == ' ' || value[p] == '\t')) ++p;
  if (value.compare(p, 5, "file:") == 0) {
    p += 5;
    if (value.compare(p, 2, "//") == 0) p += 2;
    PemItem item{"", value.substr(p)};
    const std::string where = "DDS Security: cannot read the " + std::string(element) + " '" + item.name +
                              "' (named in " + identity.config + "): ";
    std::error_code ignored;
    if (std::filesystem::is_directory(item.name, ignored))
      throw ConfigError(where + "it is a directory, not a PEM file" + unsetVariablesHint(as_written));
    if (!readFile(item.name, item.pem))
      throw ConfigError(where + std::strerror(errno) + unsetVariablesHint(as_written));
    return item;
  }
  if (value.compare(p, 6, "data:,") == 0)
    return PemItem{value.substr(p + 6), "inline data:, in " + identity.config};
  return std::nullopt;
}

}  // namespace

bool canCheckSecurityIdentity() {
  return true;
}

void checkSecurityIdentity(const SecurityIdentity& identity) {
  const std::optional<PemItem> cert_pem =
      loadPem(identity.certificate, identity.certificate_as_written, "IdentityCertificate", identity);
  const std::optional<PemItem> key_pem =
      loadPem(identity.private_key, identity.private_key_as_written, "PrivateKey", identity);
  if (!cert_pem || !key_pem) return;
  ERR_clear_error();
  std::unique_ptr<BIO, BioFree> cert_bio(
      BIO_new_mem_buf(cert_pem->pem.data(), static_cast<int>(cert_pem->pem.size())));
  std::unique_ptr<X509, X509Free> cert(PEM_read_bio_X509(cert_bio.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    throw ConfigError("DDS Security: the IdentityCertificate '" + cert_pem->name + "' (named in " +
                      identity.config + ") is not a PEM certificate: " + opensslErrors());
  }
  std::unique_ptr<BIO, BioFree> key_bio(
      BIO_new_mem_buf(key_pem->pem.data(), static_cast<int>(key_pem->pem.size())));
  // The password as Cyclone passes it (an empty one for an unencrypted key).
  std::unique_ptr<EVP_PKEY, PkeyFree> key(
      PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, const_cast<char*>(identity.password.c_str())));
  if (!key) {
    // PKCS#8 ("BEGIN ENCRYPTED PRIVATE KEY") or the traditional form ("Proc-Type: 4,ENCRYPTED").
    const bool encrypted = key_pem->pem.find("ENCRYPTED") != std::string::npos;
    const std::string what =
        "DDS Security: the PrivateKey '" + key_pem->name + "' (named in " + identity.config + ") ";
    if (encrypted && identity.password.empty())
      throw ConfigError(what + "is encrypted and " + identity.config +
                        " gives no Password (Security/Authentication/Password) to decrypt it");
    throw ConfigError(what +
                      (encrypted
                           ? "is encrypted and the Password " + identity.config + " gives for it is wrong: "
                           : std::string("is not a PEM private key: ")) +
                      opensslErrors());
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    std::string subject = "?";
    std::unique_ptr<BIO, BioFree> out(BIO_new(BIO_s_mem()));
    if (X509_NAME_print_ex(out.get(), X509_get_subject_name(cert.get()), 0, XN_FLAG_RFC2253) >= 0) {
      char* data = nullptr;
      const long n = BIO_get_mem_data(out.get(), &data);
      subject.assign(data, static_cast<size_t>(n));
    }
    throw ConfigError("DDS Security: the private key '" + key_pem->name +
                      "' does not belong to the certificate '" + cert_pem->name + "' (" + subject +
                      "): " + identity.config +
                      " names them as this process's identity (PrivateKey, IdentityCertificate), and no peer "
                      "would accept it. Give the process the key made with that certificate "
                      "(launch-scripts/security.sh keeps each identity's pair in identities/NAME/)");
  }
}

#else  // built without OpenSSL (an input-only build without it): Cyclone's own checks only

bool canCheckSecurityIdentity() {
  return false;
}

void checkSecurityIdentity(const SecurityIdentity&) {}

#endif

void checkSecurityIdentityFromEnvironment(uint32_t domain) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0' || !canCheckSecurityIdentity()) return;
  const std::optional<SecurityIdentity> identity = securityIdentityFromConfig(uri, domain);
  if (identity) checkSecurityIdentity(*identity);
}

}  // namespace vpsc::dds
