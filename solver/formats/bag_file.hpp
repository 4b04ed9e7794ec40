// A recording opened for use: the validated MCAP file plus, per channel, the parsed schema and the type the
// channel carries, so that messages can be decoded (export, compare) and their keys and stamps found
// (play, lockstep). DDS-free.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mcap.hpp"
#include "omgidl.hpp"

namespace vpsc::bag {

class BagFile {
 public:
  /// Reads and validates `path` (McapError on a bad file), parses every "omgidl" schema (McapError naming
  /// the schema on bad IDL) and checks every channel's message encoding is "cdr".
  explicit BagFile(const std::string& path);

  const McapFile& file() const { return file_; }
  /// The channel's root type, or nullptr when it has no (omgidl) schema.
  const idl::Type* typeOf(uint16_t channel) const;
  /// The DDS type name of the channel: its schema's name, else its "dds_type_name" metadata, else "".
  std::string typeNameOf(uint16_t channel) const;
  /// Decodes message i (index into file().messages); McapError names the topic, the message index, its log
  /// time and the byte offset in the message on failure.
  std::vector<idl::Field> decode(size_t i) const;
  /// The message's instance key: its top-level @key members' values joined with '/' ("" if none or no
  /// schema).
  std::string keyOf(size_t i, const std::vector<idl::Field>& fields) const;
  /// What decoding every message of one channel against its schema gave.
  struct DecodeCheck {
    uint64_t messages = 0;     ///< the channel's messages, all tried
    uint64_t undecodable = 0;  ///< of them, those that do not decode
    std::string first_error;   ///< decode()'s error for the first of those ("" if none)
  };
  /// Decodes every message whose channel has an omgidl schema; one entry per such channel (by id). Never
  /// throws for a message that does not decode: this is what `vpsc-bag info` reports, where `play` refuses.
  std::map<uint16_t, DecodeCheck> checkDecoding() const;
  /// Whether the channel's type has @key members (false without a schema: the key is unknown).
  bool keyed(uint16_t channel) const;
  /// header.stamp in ns since the epoch, or -1 if the type has none.
  static int64_t stampOf(const std::vector<idl::Field>& fields);

 private:
  McapFile file_;
  std::vector<std::unique_ptr<idl::Definitions>> definitions_;  // per schema
  std::map<uint16_t, const idl::Type*> types_;                  // per channel
};

}  // namespace vpsc::bag
