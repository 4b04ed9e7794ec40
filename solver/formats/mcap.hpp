// MCAP (https://mcap.dev, format version 0) written and read directly: the recording format of ROS 2 and
// Foxglove. No MCAP library is packaged in Debian 12 and the format is small. DDS-free: vpsc-bag, its tests
// and any tool use it.
//
// Writer: Header, then Schema/Channel records as they appear, messages in uncompressed Chunks (each followed
// by its MessageIndex records), DataEnd with the data section's CRC, then the summary section (schemas,
// channels, Statistics, ChunkIndex records), SummaryOffset records and the Footer. A chunk is written with
// one write() call when it is full or when flush() is called, so a recorder killed at any moment leaves a
// file that ends on a record boundary: readable up to its last flush, without a summary.
//
// Reader: reads the whole file (recordings of this project are MB, not GB), checks every record's length,
// the CRCs that are present (chunk, data section, summary), that every message's channel and every channel's
// schema are defined, and reports the first problem with its byte offset. A file without DataEnd/summary
// (an interrupted recording) is read up to its last complete record, and says so.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "vpsc/crc32.hpp"  // vpsc::crc32, in this namespace as bag::crc32 for the format code

namespace vpsc::bag {

using vpsc::crc32;

/// A malformed or unreadable file: what.what() names the file, the byte offset and what was expected.
struct McapError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Schema {
  uint16_t id = 0;
  std::string name;      ///< the type's fully qualified name, e.g. "vpsc_msgs::JointState"
  std::string encoding;  ///< "omgidl" for this project's recordings
  std::string data;      ///< the IDL text defining the type
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic;
  std::string message_encoding;  ///< "cdr"
  std::map<std::string, std::string> metadata;
};

/// A Metadata record: a named map of text (e.g. "vpsc": which pair and scene a recording's derived channels
/// were made with).
struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;      ///< when it was received (recorder's clock), ns since the Unix epoch
  uint64_t publish_time_ns = 0;  ///< its source timestamp, ns since the Unix epoch
  std::string data;              ///< the message bytes (for "cdr": encapsulation header + XCDR1 body)
};

class McapWriter {
 public:
  /// Creates (truncates) `path`. `chunk_bytes`: a chunk is closed when it holds this much.
  explicit McapWriter(const std::string& path, const std::string& library = "vpsc-bag",
                      size_t chunk_bytes = 1 << 20);
  ~McapWriter();  ///< close() if not closed; errors are swallowed (call close() to see them)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Returns the schema id (1, 2, ...).
  uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Returns the channel id (1, 2, ...). schema_id 0 = none.
  uint16_t addChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata);
  void write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
             size_t size);
  /// Writes a Metadata record into the data section at once (outside chunks; the open chunk goes out
  /// first), indexed in the summary by a MetadataIndex record.
  void addMetadata(const Metadata& metadata);
  /// Writes the open chunk (if any) to the file and flushes it to the kernel.
  void flush();
  /// Flushes, writes DataEnd, the summary and the footer, and closes the file.
  void close();

  uint64_t messageCount() const { return message_count_; }
  uint64_t bytesWritten() const { return file_offset_; }

 private:
  void writeOut(const std::string& bytes);  // to the file at file_offset_, all or throw
  void closeChunk(std::string* out);

  std::string path_;
  int fd_ = -1;
  size_t chunk_bytes_;
  uint64_t file_offset_ = 0;
  uint32_t data_crc_ = 0;  // running CRC of everything written before DataEnd
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::string pending_;  // schema/channel records waiting to go out before the next chunk
  // The open chunk: its records, and per channel (log time, offset in the records) for its MessageIndex.
  std::string chunk_records_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_entries_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::string chunk_index_records_;     // ChunkIndex records for the summary
  std::string metadata_index_records_;  // MetadataIndex records for the summary
  uint32_t metadata_count_ = 0;
  uint32_t chunk_count_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::map<uint16_t, uint32_t> channel_sequence_;
  uint64_t message_count_ = 0, first_ns_ = 0, last_ns_ = 0;
  bool closed_ = false;
};

/// A whole MCAP file, validated.
struct McapFile {
  std::string path;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;   ///< in file order (the recorder writes them in receive order)
  std::vector<Metadata> metadata;  ///< the data section's Metadata records, in file order
  bool has_summary = false;        ///< false: the recording was interrupted (no DataEnd/summary/footer)
  bool has_data_end = false;
  uint64_t size_bytes = 0;
  uint64_t chunk_count = 0;
  uint64_t skipped_private_records = 0;  ///< opcodes 0x80-0xFF (user records), skipped as the spec says
  std::string library;                   ///< the Header's library string
  std::string profile;
  std::string note;  ///< why the summary is missing, when it is
  /// The channel of a topic name, or nullptr.
  const Channel* channelOf(const std::string& topic) const;
  /// The first Metadata record of that name, or nullptr.
  const Metadata* metadataOf(const std::string& name) const;
};

/// Reads and validates `path`; throws McapError naming the file and the byte offset of the first problem.
McapFile readMcap(const std::string& path);
/// The same from bytes in memory (tests, fuzzing); `name` is used in errors.
McapFile parseMcap(const std::string& bytes, const std::string& name);

}  // namespace vpsc::bag
