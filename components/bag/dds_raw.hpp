// Raw CDR in and out of Cyclone DDS (0.10), for recording and replay without knowing the types at compile
// time.
// - Recording: any reader's samples as their serialized bytes (dds_takecdr), which begin with the 4-byte
//   encapsulation header: exactly MCAP's "cdr" message encoding.
// - Replay: Cyclone 0.10 has no dynamic types, so a small opaque "blob" sertype with the recorded *type name*
//   (and no type information: it matches typed readers by name) carries recorded bytes to ordinary typed
//   readers (dds_writecdr). Each sample carries its key as text (the decoded @key fields), so a keyed topic
//   keeps one writer instance per key, as the original writer had.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <string>

struct ddsi_sertype;

namespace vpsc::bag {

/// A topic of `type_name` whose samples are opaque CDR bytes. The participant owns the topic entity.
class BlobTopic {
 public:
  /// `keyed`: the type has @key members (DDS matches keyed and keyless topic kinds separately).
  BlobTopic(dds_entity_t participant, const std::string& topic_name, const std::string& type_name,
            bool keyed);
  dds_entity_t get() const { return topic_; }
  /// Writes one recorded message (encapsulation header included) with `key` as its instance; the source
  /// timestamp is now. Returns the DDS return code.
  dds_return_t write(dds_entity_t writer, const std::string& cdr, const std::string& key) const;

 private:
  dds_entity_t topic_ = 0;
  struct ddsi_sertype* sertype_ = nullptr;  // owned by the topic
};

/// Takes one sample of `reader` as bytes. False when there is none. `info` gets its sample info (invalid
/// samples -- disposes, unregisters -- come back with info.valid_data false and empty bytes).
bool takeRaw(dds_entity_t reader, std::string* cdr, dds_sample_info_t* info);

}  // namespace vpsc::bag
