#include "security_identity.hpp"

#include <dds/ddsrt/environ.h>
#include <dds/ddsrt/heap.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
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

/// Walks one config source's XML, tracking which <Domain> elements apply, until it has seen the first
/// applicable <Security> element.
class ConfigScan {
 public:
  ConfigScan(uint32_t domain, std::string source_name) : domain_(domain), source_(std::move(source_name)) {}

  /// Scans `text` from `pos`; returns the position after the last top-level element (inline sources end
  /// there, as Cyclone's parser does). Sets found() once a whole applicable <Security> element was read.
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
    return pos;
  }
  bool found() const { return done_; }
  const SecurityIdentity& identity() const { return identity_; }
  /// The domain id as the Domain elements seen so far leave it (the next source starts from it).
  uint32_t domain() const { return domain_; }

 private:
  struct Element {
    std::string name, text;
    bool skipped;  ///< inside a <Domain> for another domain
  };

  static size_t skipPast(const std::string& text, size_t pos, const char* end) {
    const size_t at = text.find(end, pos);
    return at == std::string::npos ? text.size() : at + std::strlen(end);
  }

  size_t openTag(const std::string& text, size_t pos) {
    size_t p = pos;
    while (p < text.size() && !std::isspace(static_cast<unsigned char>(text[p])) && text[p] != '>' &&
           text[p] != '/')
      ++p;
    Element e{text.substr(pos, p - pos), "", !stack_.empty() && stack_.back().skipped};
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
        }
        p = value_end + 1;
      }
    }
    const bool self_closing = text.compare(p, 2, "/>") == 0;
    p = std::min(text.size(), p + (self_closing ? 2 : 1));
    if (!e.skipped && equalsIgnoringCase(e.name, "Domain") && has_id)
      e.skipped = !domainApplies(id_attribute);
    if (!e.skipped && capture_depth_ == 0 &&
        (equalsIgnoringCase(e.name, "Security") || equalsIgnoringCase(e.name, "DDSSecurity")))
      capture_depth_ = stack_.size() + 1;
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
    const std::string value = expandLikeCyclone(trimmed(e.text), domain_);
    if (equalsIgnoringCase(e.name, "IdentityCertificate"))
      identity_.certificate = value;
    else if (equalsIgnoringCase(e.name, "PrivateKey"))
      identity_.private_key = value;
    else if (equalsIgnoringCase(e.name, "Password"))
      identity_.password = value;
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
std::optional<PemItem> loadPem(const std::string& value, const char* element,
                               const SecurityIdentity& identity) {
  size_t p = 0;
  while (p < value.size() && (value[p] == ' ' || value[p] == '\t')) ++p;
  if (value.compare(p, 5, "file:") == 0) {
    p += 5;
    if (value.compare(p, 2, "//") == 0) p += 2;
    PemItem item{"", value.substr(p)};
    if (!readFile(item.name, item.pem)) {
      throw ConfigError("DDS Security: cannot read the " + std::string(element) + " '" + item.name +
                        "' (named in " + identity.config + "): " + std::strerror(errno));
    }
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
  const std::optional<PemItem> cert_pem = loadPem(identity.certificate, "IdentityCertificate", identity);
  const std::optional<PemItem> key_pem = loadPem(identity.private_key, "PrivateKey", identity);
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
    throw ConfigError("DDS Security: the PrivateKey '" + key_pem->name + "' (named in " + identity.config +
                      ") is not a PEM private key, or its Password is wrong: " + opensslErrors());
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
