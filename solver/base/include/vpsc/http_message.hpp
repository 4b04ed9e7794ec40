// One HTTP request as a server received it, and the response to send, free of any HTTP library: the shared
// web server (components/web/web_server.hpp) fills a Request from websocketpp's parser and sends a Response,
// and the code that judges requests (the console's ConsoleCore) is tested on hand-made ones.
//
// The helpers parse the request target and the Cookie header of a request that may be hostile: every input
// is accepted (nothing throws), anything malformed reads as absent, never as something else. They allocate
// and scan linearly; the request's size is bounded by the server (websocketpp's header limit), not here.
// Header-only, C++17 (the server's translation unit is C++17: websocketpp 0.8 does not compile under C++20).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vpsc::http {

/// `text` lower-cased (ASCII letters only; HTTP header names are ASCII and compared case-insensitively).
inline std::string asciiLower(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

/// Decodes %XX escapes (two hex digits, either case) into `*out`; with `plus_is_space` a '+' becomes ' ' (the
/// query's application/x-www-form-urlencoded convention). False, `*out` unspecified, for a '%' not followed
/// by two hex digits ("%zz", "%4", a trailing "%"): the caller treats the text as malformed. A decoded byte
/// may be anything, '\0' included; the caller compares it, never uses it as a C string.
inline bool percentDecode(std::string_view text, bool plus_is_space, std::string* out) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  out->clear();
  out->reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return false;  // fewer than two characters follow
      const int high = hex(text[i + 1]), low = hex(text[i + 2]);
      if (high < 0 || low < 0) return false;
      out->push_back(static_cast<char>(high * 16 + low));
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out->push_back(' ');
    } else {
      out->push_back(c);
    }
  }
  return true;
}

/// The path of a request target ("/ws?token=ab" -> "/ws"): everything before the first '?' or '#', as sent
/// (not percent-decoded: "/console%2Ejs" is no asset's path, so routing on the raw path can never be tricked
/// into two spellings of one path).
inline std::string_view targetPath(std::string_view target) {
  const size_t end = target.find_first_of("?#");
  return end == std::string_view::npos ? target : target.substr(0, end);
}

/// The query of a request target: after the first '?', up to a '#' ("" when there is no '?' before any '#').
inline std::string_view targetQuery(std::string_view target) {
  const size_t q = target.find_first_of("?#");
  if (q == std::string_view::npos || target[q] == '#') return {};
  const std::string_view rest = target.substr(q + 1);
  return rest.substr(0, rest.find('#'));
}

/// The value of the first query parameter whose percent-decoded name is `name`, percent-decoded ('+' as a
/// space); "" when there is none. Parameters are separated by '&'; "name" alone has the value "". A parameter
/// whose name or value has a bad escape, and one with an empty name ("=x"), are skipped: they are nobody's
/// value. A repeated name gives its first well-formed value (`?token=A&token=B` -> "A"); the caller that must
/// refuse repetition counts with queryParamCount().
inline std::string queryParam(std::string_view target, std::string_view name) {
  std::string_view query = targetQuery(target);
  std::string key, value;
  while (true) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const size_t eq = pair.find('=');
    const std::string_view raw_key = pair.substr(0, eq);
    const std::string_view raw_value =
        eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    if (!raw_key.empty() && percentDecode(raw_key, true, &key) && key == name &&
        percentDecode(raw_value, true, &value)) {
      return value;
    }
    if (amp == std::string_view::npos) return {};
    query.remove_prefix(amp + 1);
  }
}

/// How many parameters of the query have the percent-decoded name `name` (well-formed or not in their value).
inline size_t queryParamCount(std::string_view target, std::string_view name) {
  std::string_view query = targetQuery(target);
  std::string key;
  size_t n = 0;
  while (true) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const std::string_view raw_key = pair.substr(0, pair.find('='));
    if (!raw_key.empty() && percentDecode(raw_key, true, &key) && key == name) ++n;
    if (amp == std::string_view::npos) return n;
    query.remove_prefix(amp + 1);
  }
}

/// The value of the first cookie named `name` (exactly, case-sensitive) in a Cookie header's value
/// ("a=1; vpsc_console_token=ab"); "" when there is none. Cookies are separated by ';' (and ',', which a
/// server's parser uses to join repeated Cookie headers; no cookie value may hold one, RFC 6265 4.1.1),
/// blanks around names and values are ignored, a value in double quotes loses them. No percent-decoding: RFC
/// 6265 defines none, and a browser sends the value as it was set.
inline std::string cookieValue(std::string_view cookie_header, std::string_view name) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  };
  std::string_view rest = cookie_header;
  while (true) {
    const size_t end = rest.find_first_of(";,");
    const std::string_view pair = rest.substr(0, end);
    const size_t eq = pair.find('=');
    if (eq != std::string_view::npos && !name.empty() && trim(pair.substr(0, eq)) == name) {
      std::string_view value = trim(pair.substr(eq + 1));
      if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
        value = value.substr(1, value.size() - 2);
      return std::string(value);
    }
    if (end == std::string_view::npos) return {};
    rest.remove_prefix(end + 1);
  }
}

/// A request as received. The server fills every field; tests and callers may build one by hand.
struct Request {
  std::string method;  ///< as sent ("GET", "HEAD", ...; methods are case-sensitive)
  std::string target;  ///< the request target as sent: path?query (origin form), not decoded
  /// Header fields, names lower-cased, values as sent (outer blanks removed). The order is the server's:
  /// websocketpp's parser keeps them by name and joins a repeated field's values with ", ".
  std::vector<std::pair<std::string, std::string>> headers;
  std::string remote;  ///< the peer, "ip:port" ("127.0.0.1:53422")
  bool tls = false;    ///< received over TLS (https/wss)

  /// The value of the first header field called `name` (any case); "" when there is none.
  std::string header(std::string_view name) const {
    const std::string lower = asciiLower(name);
    for (const auto& [n, v] : headers) {
      if (n == lower) return v;
    }
    return {};
  }
  /// Whether a header field called `name` (any case) is present, even with an empty value.
  bool hasHeader(std::string_view name) const {
    const std::string lower = asciiLower(name);
    for (const auto& [n, v] : headers) {
      if (n == lower) return true;
    }
    return false;
  }
  /// The target's path, not decoded (targetPath()).
  std::string path() const { return std::string(targetPath(target)); }
  /// The first well-formed query parameter called `name`, decoded; "" if none (queryParam()).
  std::string queryParam(std::string_view name) const { return http::queryParam(target, name); }
  /// The first cookie called `name` over every Cookie header; "" if none (cookieValue()).
  std::string cookie(std::string_view name) const {
    for (const auto& [n, v] : headers) {
      if (n != "cookie") continue;
      std::string value = cookieValue(v, name);
      if (!value.empty()) return value;
    }
    return {};
  }
};

/// A response to send: the status code (100-599; the server sends anything else as 500), the body, and the
/// header fields in order. Content-Length is the server's (from the body); the caller sets Content-Type and
/// the rest.
struct Response {
  int status = 200;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;

  /// The value of the first header field called `name` (any case); "" when there is none.
  std::string header(std::string_view name) const {
    const std::string lower = asciiLower(name);
    for (const auto& [n, v] : headers) {
      if (asciiLower(n) == lower) return v;
    }
    return {};
  }
};

}  // namespace vpsc::http
