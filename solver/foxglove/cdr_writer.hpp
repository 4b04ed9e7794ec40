// A small XCDR1 little-endian writer for @final types: what foxglove_messages.cpp encodes Foxglove's schemas
// with, byte for byte what Cyclone DDS writes for the graph's own @final types and what Foxglove's
// @foxglove/omgidl-serialization (encoding "cdr") and vpsc's solver/formats/omgidl.hpp decoder read.
//
// Layout: the encapsulation header 00 01 00 00 (CDR_LE, options 0), then the members in declaration order,
// each primitive aligned to its own size (1, 2, 4 or 8: XCDR1 aligns doubles and 64-bit integers to 8)
// relative to the first byte after the header; strings as a uint32 length that counts the terminating NUL,
// the bytes, the NUL; sequences as a uint32 element count, then the elements; fixed arrays as their elements
// only.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

namespace vpsc::foxglove {

class CdrWriter {
 public:
  CdrWriter() { out_.assign("\x00\x01\x00\x00", 4); }

  /// Reserves room for `bytes` more (a large payload: an image), so the writes after it do not reallocate.
  void reserve(size_t bytes) { out_.reserve(out_.size() + bytes); }

  void boolean(bool v) { out_.push_back(v ? '\x01' : '\x00'); }
  void u8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void i32(int32_t v) { primitive(v); }
  void u32(uint32_t v) { primitive(v); }
  void i64(int64_t v) { primitive(v); }
  void u64(uint64_t v) { primitive(v); }
  void f64(double v) { primitive(v); }

  void string(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    out_.append(s);
    out_.push_back('\0');
  }
  /// A sequence<uint8>/sequence<octet>: the count, then the bytes as they are (no alignment inside).
  void bytes(const std::string& b) {
    u32(static_cast<uint32_t>(b.size()));
    out_.append(b);
  }
  /// A sequence's element count; the caller writes the elements after it.
  void count(size_t n) { u32(static_cast<uint32_t>(n)); }

  /// The message so far, header included.
  const std::string& data() const& { return out_; }
  std::string take() && { return std::move(out_); }

 private:
  static constexpr size_t kHeader = 4;  // alignment counts from the byte after the encapsulation header

  void align(size_t n) {
    const size_t body = out_.size() - kHeader;
    const size_t padded = (body + n - 1) / n * n;
    out_.append(padded - body, '\0');
  }
  template <typename T>
  void primitive(T v) {
    static_assert(std::is_arithmetic_v<T>);
    align(sizeof(T));
    // Little-endian on the wire: the byte order of every machine vpsc builds on (x86-64, aarch64), checked
    // at compile time so a big-endian port fails to build instead of writing wrong bytes.
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "CdrWriter writes the host's bytes as CDR_LE");
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }

  std::string out_;
};

}  // namespace vpsc::foxglove
