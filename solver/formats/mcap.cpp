#include "mcap.hpp"

#include "vpsc/crc32.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace vpsc::bag {

namespace {

constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const char* opcodeName(uint8_t op) {
  static const char* names[] = {"invalid",    "Header",        "Footer",          "Schema",
                                "Channel",    "Message",       "Chunk",           "MessageIndex",
                                "ChunkIndex", "Attachment",    "AttachmentIndex", "Statistics",
                                "Metadata",   "MetadataIndex", "SummaryOffset",   "DataEnd"};
  return op < 16 ? names[op] : op >= 0x80 ? "private" : "unknown";
}

// ---- encoding (little-endian, as the format says) ----
void putU8(std::string& s, uint8_t v) {
  s.push_back(static_cast<char>(v));
}
void putU16(std::string& s, uint16_t v) {
  for (int i = 0; i < 2; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void putU32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void putU64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void putString(std::string& s, const std::string& v) {
  putU32(s, static_cast<uint32_t>(v.size()));
  s += v;
}
void putRecord(std::string& out, uint8_t op, const std::string& body) {
  putU8(out, op);
  putU64(out, body.size());
  out += body;
}

std::string schemaRecord(const Schema& sc) {
  std::string b;
  putU16(b, sc.id);
  putString(b, sc.name);
  putString(b, sc.encoding);
  putString(b, sc.data);  // bytes: u32 length prefix, as a string
  std::string r;
  putRecord(r, kSchema, b);
  return r;
}

/// MCAP's Map<string, string>: its byte length, then each key and value as a string.
void putStringMap(std::string& b, const std::map<std::string, std::string>& entries) {
  std::string map;
  for (const auto& [k, v] : entries) {
    putString(map, k);
    putString(map, v);
  }
  putString(b, map);
}

std::string channelRecord(const Channel& c) {
  std::string b;
  putU16(b, c.id);
  putU16(b, c.schema_id);
  putString(b, c.topic);
  putString(b, c.message_encoding);
  putStringMap(b, c.metadata);
  std::string r;
  putRecord(r, kChannel, b);
  return r;
}

std::string metadataRecord(const Metadata& m) {
  std::string b;
  putString(b, m.name);
  putStringMap(b, m.entries);
  std::string r;
  putRecord(r, kMetadata, b);
  return r;
}

// ---- decoding: every read is bounds-checked against its record, and errors name the file offset ----
class Cursor {
 public:
  Cursor(const std::string& name, const uint8_t* data, size_t size, uint64_t base, const char* what)
      : name_(name), data_(data), size_(size), base_(base), what_(what) {}
  [[noreturn]] void fail(const std::string& msg) const {
    std::ostringstream os;
    os << name_ << ": offset " << (base_ + pos_) << ": " << what_ << ": " << msg;
    throw McapError(os.str());
  }
  void need(size_t n, const char* field) const {
    if (size_ - pos_ < n) {
      fail(std::string("field '") + field + "' needs " + std::to_string(n) + " bytes, the record has " +
           std::to_string(size_ - pos_) + " left");
    }
  }
  uint8_t u8(const char* f) {
    need(1, f);
    return data_[pos_++];
  }
  uint16_t u16(const char* f) { return static_cast<uint16_t>(le(2, f)); }
  uint32_t u32(const char* f) { return static_cast<uint32_t>(le(4, f)); }
  uint64_t u64(const char* f) { return le(8, f); }
  std::string str(const char* f) {
    const uint32_t n = u32(f);
    need(n, f);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
    pos_ = size_;
    return s;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return size_ - pos_; }
  uint64_t offset() const { return base_ + pos_; }
  const uint8_t* here() const { return data_ + pos_; }
  void skip(size_t n, const char* f) {
    need(n, f);
    pos_ += n;
  }
  /// A Map<string, string> (its byte length, then key/value strings); errors inside it name `what`.
  std::map<std::string, std::string> stringMap(const char* f, const char* what) {
    const uint32_t n = u32(f);
    need(n, f);
    Cursor m(name_, here(), n, offset(), what);
    std::map<std::string, std::string> entries;
    while (m.left() > 0) {
      std::string k = m.str("metadata key");
      entries[k] = m.str("metadata value");
    }
    pos_ += n;
    return entries;
  }

 private:
  uint64_t le(int n, const char* f) {
    need(static_cast<size_t>(n), f);
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(data_[pos_ + i]) << (8 * i);
    pos_ += static_cast<size_t>(n);
    return v;
  }
  const std::string& name_;
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  uint64_t base_;
  const char* what_;
};

struct RawRecord {
  uint8_t op;
  uint64_t offset;  // of the opcode, in the file
  const uint8_t* body;
  uint64_t length;
};

/// The next record at `c`, or false at the end. Throws on a truncated record.
bool nextRecord(Cursor& c, RawRecord* r, const char* where) {
  if (c.left() == 0) return false;
  r->offset = c.offset();
  if (c.left() < 9) c.fail(std::string("truncated record header in ") + where);
  r->op = c.u8("opcode");
  r->length = c.u64("record length");
  if (r->length > c.left()) {
    std::ostringstream os;
    os << "truncated " << opcodeName(r->op) << " record (opcode 0x" << std::hex << int(r->op) << std::dec
       << ") at offset " << r->offset << ": its length is " << r->length << " bytes, " << c.left()
       << " bytes are left in " << where;
    c.fail(os.str());
  }
  r->body = c.here();
  c.skip(r->length, "record body");
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------------------------ writer

McapWriter::McapWriter(const std::string& path, const std::string& library, size_t chunk_bytes)
    : path_(path), chunk_bytes_(chunk_bytes) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(path + ": cannot create: " + std::strerror(errno));
  std::string head(kMagic, sizeof kMagic), body;
  putString(body, "");  // profile: none (the schemas say what the bytes are)
  putString(body, library);
  putRecord(head, kHeader, body);
  writeOut(head);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::writeOut(const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw McapError(path_ + ": write failed at offset " + std::to_string(file_offset_ + done) + ": " +
                      std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  data_crc_ = crc32(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), data_crc_);
  file_offset_ += bytes.size();
}

uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding,
                               const std::string& data) {
  Schema sc{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(sc);
  pending_ += schemaRecord(sc);
  return sc.id;
}

uint16_t McapWriter::addChannel(uint16_t schema_id, const std::string& topic, const std::string& encoding,
                                const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size())
    throw McapError(path_ + ": channel '" + topic + "': no schema " + std::to_string(schema_id));
  Channel c{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic, encoding, metadata};
  channels_.push_back(c);
  pending_ += channelRecord(c);
  return c.id;
}

void McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                       const uint8_t* data, size_t size) {
  if (closed_) throw McapError(path_ + ": write after close");
  if (channel_id == 0 || channel_id > channels_.size())
    throw McapError(path_ + ": write to unknown channel " + std::to_string(channel_id));
  // Schemas and channels go into the data section before the first message that uses them, outside chunks
  // (a reader that skips chunks still sees them).
  if (!pending_.empty()) {
    std::string out;
    closeChunk(&out);
    out += pending_;
    pending_.clear();
    writeOut(out);
  }
  if (chunk_records_.empty()) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_entries_[channel_id].emplace_back(log_time_ns, chunk_records_.size());
  std::string body;
  body.reserve(22 + size);
  putU16(body, channel_id);
  putU32(body, channel_sequence_[channel_id]++);
  putU64(body, log_time_ns);
  putU64(body, publish_time_ns);
  body.append(reinterpret_cast<const char*>(data), size);
  putRecord(chunk_records_, kMessage, body);
  if (message_count_ == 0) first_ns_ = last_ns_ = log_time_ns;
  first_ns_ = std::min(first_ns_, log_time_ns);
  last_ns_ = std::max(last_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_records_.size() >= chunk_bytes_) flush();
}

void McapWriter::addMetadata(const Metadata& metadata) {
  if (closed_) throw McapError(path_ + ": metadata after close");
  std::string out = pending_;
  pending_.clear();
  closeChunk(&out);
  const uint64_t offset = file_offset_ + out.size();
  const std::string record = metadataRecord(metadata);
  out += record;
  std::string index;
  putU64(index, offset);
  putU64(index, record.size());
  putString(index, metadata.name);
  putRecord(metadata_index_records_, kMetadataIndex, index);
  ++metadata_count_;
  writeOut(out);
}

void McapWriter::closeChunk(std::string* out) {
  if (chunk_records_.empty()) return;
  const uint64_t chunk_start = file_offset_ + out->size();
  std::string body;
  putU64(body, chunk_start_ns_);
  putU64(body, chunk_end_ns_);
  putU64(body, chunk_records_.size());
  putU32(body, crc32(reinterpret_cast<const uint8_t*>(chunk_records_.data()), chunk_records_.size()));
  putString(body, "");  // no compression
  putU64(body, chunk_records_.size());
  body += chunk_records_;
  putRecord(*out, kChunk, body);
  const uint64_t chunk_length = file_offset_ + out->size() - chunk_start;
  const uint64_t index_start = file_offset_ + out->size();
  std::string offsets;
  for (const auto& [channel, entries] : chunk_index_entries_) {
    putU16(offsets, channel);
    putU64(offsets, file_offset_ + out->size());
    std::string ib, list;
    putU16(ib, channel);
    for (const auto& [t, off] : entries) {
      putU64(list, t);
      putU64(list, off);
    }
    putString(ib, list);
    putRecord(*out, kMessageIndex, ib);
  }
  std::string ci;
  putU64(ci, chunk_start_ns_);
  putU64(ci, chunk_end_ns_);
  putU64(ci, chunk_start);
  putU64(ci, chunk_length);
  putString(ci, offsets);
  putU64(ci, file_offset_ + out->size() - index_start);
  putString(ci, "");
  putU64(ci, chunk_records_.size());
  putU64(ci, chunk_records_.size());
  putRecord(chunk_index_records_, kChunkIndex, ci);
  ++chunk_count_;
  chunk_records_.clear();
  chunk_index_entries_.clear();
}

void McapWriter::flush() {
  if (closed_) return;
  std::string out = pending_;
  pending_.clear();
  closeChunk(&out);
  if (!out.empty()) writeOut(out);  // one write(): a kill leaves the file on a record boundary
}

void McapWriter::close() {
  if (closed_ || fd_ < 0) return;
  flush();
  closed_ = true;
  std::string tail, b;
  putU32(b, data_crc_);
  putRecord(tail, kDataEnd, b);
  // Summary: schemas, channels, statistics, chunk indexes; then one SummaryOffset per group.
  const uint64_t summary_start = file_offset_ + tail.size();
  std::string summary;
  struct Group {
    uint8_t op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](uint8_t op, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({op, summary_start + summary.size(), records.size()});
    summary += records;
  };
  std::string s_records, c_records;
  for (const Schema& sc : schemas_) s_records += schemaRecord(sc);
  for (const Channel& c : channels_) c_records += channelRecord(c);
  group(kSchema, s_records);
  group(kChannel, c_records);
  std::string st, counts, st_record;
  putU64(st, message_count_);
  putU16(st, static_cast<uint16_t>(schemas_.size()));
  putU32(st, static_cast<uint32_t>(channels_.size()));
  putU32(st, 0);  // attachments
  putU32(st, metadata_count_);
  putU32(st, chunk_count_);
  putU64(st, first_ns_);
  putU64(st, last_ns_);
  for (const auto& [channel, n] : channel_counts_) {
    putU16(counts, channel);
    putU64(counts, n);
  }
  putString(st, counts);
  putRecord(st_record, kStatistics, st);
  group(kStatistics, st_record);
  group(kMetadataIndex, metadata_index_records_);
  group(kChunkIndex, chunk_index_records_);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string so;
    putU8(so, g.op);
    putU64(so, g.start);
    putU64(so, g.length);
    putRecord(summary, kSummaryOffset, so);
  }
  std::string footer_body;
  putU64(footer_body, summary_start);
  putU64(footer_body, summary_offset_start);
  // The summary CRC covers the summary section and the footer up to (not including) the CRC itself.
  std::string crc_part = summary;
  putU8(crc_part, kFooter);
  putU64(crc_part, 20);
  crc_part += footer_body;
  putU32(footer_body, crc32(reinterpret_cast<const uint8_t*>(crc_part.data()), crc_part.size()));
  tail += summary;
  putRecord(tail, kFooter, footer_body);
  tail.append(kMagic, sizeof kMagic);
  writeOut(tail);
  ::close(fd_);
  fd_ = -1;
}

// ------------------------------------------------------------------------------------------------ reader

const Channel* McapFile::channelOf(const std::string& topic) const {
  for (const auto& [id, c] : channels) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

const Metadata* McapFile::metadataOf(const std::string& name) const {
  for (const Metadata& m : metadata) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

namespace {

class Parser {
 public:
  Parser(const std::string& bytes, const std::string& name, McapFile* out)
      : bytes_(bytes), name_(name), out_(out) {}

  void run() {
    const auto* data = reinterpret_cast<const uint8_t*>(bytes_.data());
    out_->size_bytes = bytes_.size();
    if (bytes_.size() < sizeof kMagic || std::memcmp(data, kMagic, sizeof kMagic) != 0) {
      throw McapError(name_ +
                      ": offset 0: not an MCAP file (it does not begin with the MCAP magic "
                      "\\x89MCAP0\\r\\n)");
    }
    Cursor c(name_, data + sizeof kMagic, bytes_.size() - sizeof kMagic, sizeof kMagic, "data section");
    RawRecord r;
    bool first = true;
    while (nextRecord(c, &r, "the file")) {
      if (first && r.op != kHeader)
        fail(r.offset, "the first record must be a Header, got " + describe(r.op));
      first = false;
      if (r.op == kDataEnd) {
        Cursor b = body(r, "DataEnd");
        const uint32_t crc = b.u32("data_section_crc");
        const uint32_t actual = crc32(data, r.offset);
        if (crc != 0 && crc != actual) {
          fail(r.offset,
               "data section CRC mismatch: DataEnd says " + hex(crc) + ", the bytes give " + hex(actual));
        }
        out_->has_data_end = true;
        readSummaryAndFooter(c.offset());
        return;
      }
      dataRecord(r, false);
    }
    if (first) fail(sizeof kMagic, "the file ends after the magic: no Header record");
    // No DataEnd: an interrupted recording, read up to its last complete record.
  }

 private:
  [[noreturn]] void fail(uint64_t offset, const std::string& msg) const {
    throw McapError(name_ + ": offset " + std::to_string(offset) + ": " + msg);
  }
  static std::string hex(uint32_t v) {
    std::ostringstream os;
    os << "0x" << std::hex << v;
    return os.str();
  }
  static std::string describe(uint8_t op) {
    std::ostringstream os;
    os << opcodeName(op) << " (opcode 0x" << std::hex << int(op) << ")";
    return os.str();
  }
  Cursor body(const RawRecord& r, const char* what) const {
    return Cursor(name_, r.body, r.length, r.offset + 9, what);
  }

  void dataRecord(const RawRecord& r, bool in_chunk) {
    switch (r.op) {
      case kHeader: {
        if (in_chunk || header_seen_) fail(r.offset, "a second Header record");
        header_seen_ = true;
        Cursor b = body(r, "Header");
        out_->profile = b.str("profile");
        out_->library = b.str("library");
        return;
      }
      case kSchema:
        schema(r);
        return;
      case kChannel:
        channel(r);
        return;
      case kMessage:
        message(r);
        return;
      case kChunk:
        if (in_chunk) fail(r.offset, "a Chunk inside a Chunk");
        chunk(r);
        return;
      case kMessageIndex:
      case kAttachment:
        if (in_chunk) fail(r.offset, describe(r.op) + " is not allowed inside a Chunk");
        return;  // indexes are rebuilt from the messages; attachments are not used by vpsc
      case kMetadata:
        if (in_chunk) fail(r.offset, describe(r.op) + " is not allowed inside a Chunk");
        metadata(r);
        return;
      case kFooter:
        fail(r.offset, "Footer before DataEnd");
      case kChunkIndex:
      case kAttachmentIndex:
      case kStatistics:
      case kMetadataIndex:
      case kSummaryOffset:
        fail(r.offset, describe(r.op) + " belongs in the summary section, not the data section");
      default:
        break;
    }
    if (r.op >= 0x80) {  // user-defined records: readers skip them
      ++out_->skipped_private_records;
      return;
    }
    fail(r.offset, "a record with opcode " + hex(r.op) + ": not a record type of MCAP version 0");
  }

  void schema(const RawRecord& r) {
    Cursor b = body(r, "Schema");
    Schema sc;
    sc.id = b.u16("id");
    sc.name = b.str("name");
    sc.encoding = b.str("encoding");
    sc.data = b.str("data");
    if (sc.id == 0) fail(r.offset, "Schema '" + sc.name + "' has id 0 (reserved for 'no schema')");
    auto it = out_->schemas.find(sc.id);
    if (it != out_->schemas.end() && (it->second.name != sc.name || it->second.data != sc.data)) {
      fail(r.offset, "Schema id " + std::to_string(sc.id) + " redefined ('" + it->second.name + "' then '" +
                         sc.name + "')");
    }
    out_->schemas[sc.id] = sc;
  }

  void channel(const RawRecord& r) {
    Cursor b = body(r, "Channel");
    Channel c;
    c.id = b.u16("id");
    c.schema_id = b.u16("schema_id");
    c.topic = b.str("topic");
    c.message_encoding = b.str("message_encoding");
    c.metadata = b.stringMap("metadata", "Channel metadata");
    if (c.schema_id != 0 && !out_->schemas.count(c.schema_id)) {
      fail(r.offset, "Channel " + std::to_string(c.id) + " ('" + c.topic + "') refers to schema " +
                         std::to_string(c.schema_id) + ", which the file does not define before it");
    }
    auto it = out_->channels.find(c.id);
    if (it != out_->channels.end() && it->second.topic != c.topic) {
      fail(r.offset, "Channel id " + std::to_string(c.id) + " redefined ('" + it->second.topic + "' then '" +
                         c.topic + "')");
    }
    out_->channels[c.id] = c;
  }

  void metadata(const RawRecord& r) {
    Cursor b = body(r, "Metadata");
    Metadata md;
    md.name = b.str("name");
    md.entries = b.stringMap("metadata", "Metadata map");
    out_->metadata.push_back(std::move(md));
  }

  void message(const RawRecord& r) {
    Cursor b = body(r, "Message");
    Message m;
    m.channel_id = b.u16("channel_id");
    m.sequence = b.u32("sequence");
    m.log_time_ns = b.u64("log_time");
    m.publish_time_ns = b.u64("publish_time");
    m.data = b.rest();
    if (!out_->channels.count(m.channel_id)) {
      fail(r.offset, "Message on channel " + std::to_string(m.channel_id) +
                         ", which the file does not define before it");
    }
    out_->messages.push_back(std::move(m));
  }

  void chunk(const RawRecord& r) {
    Cursor b = body(r, "Chunk");
    b.u64("message_start_time");
    b.u64("message_end_time");
    const uint64_t uncompressed_size = b.u64("uncompressed_size");
    const uint32_t crc = b.u32("uncompressed_crc");
    const std::string compression = b.str("compression");
    const uint64_t size = b.u64("records length");
    if (size > b.left()) {
      fail(b.offset(), "Chunk records length " + std::to_string(size) + " exceeds the record's " +
                           std::to_string(b.left()) + " remaining bytes");
    }
    if (!compression.empty()) {
      fail(r.offset, "Chunk compressed with '" + compression +
                         "': vpsc-bag reads uncompressed chunks only (re-save with `mcap convert "
                         "--compression none`)");
    }
    if (uncompressed_size != size) {
      fail(r.offset, "Chunk uncompressed_size " + std::to_string(uncompressed_size) +
                         " differs from its records length " + std::to_string(size));
    }
    const uint64_t records_offset = b.offset();
    if (crc != 0) {
      const uint32_t actual = crc32(b.here(), size);
      if (actual != crc) {
        fail(r.offset,
             "Chunk CRC mismatch: the chunk says " + hex(crc) + ", its records give " + hex(actual));
      }
    }
    Cursor records(name_, b.here(), size, records_offset, "Chunk records");
    RawRecord inner;
    while (nextRecord(records, &inner, "the chunk")) dataRecord(inner, true);
    ++out_->chunk_count;
  }

  void readSummaryAndFooter(uint64_t after_data_end) {
    const auto* data = reinterpret_cast<const uint8_t*>(bytes_.data());
    const size_t n = bytes_.size();
    // Footer (9 + 20 bytes) then the magic.
    // A recorder killed while closing leaves a complete, CRC-checked data section and part of the summary:
    // the data is good; only the index is missing.
    if (n < after_data_end + 29 + sizeof kMagic ||
        std::memcmp(data + n - sizeof kMagic, kMagic, sizeof kMagic) != 0) {
      out_->has_summary = false;
      out_->note =
          "the file ends inside its summary section (the recorder was stopped while closing it); "
          "its data section is complete";
      return;
    }
    const uint64_t footer_at = n - sizeof kMagic - 29;
    Cursor f(name_, data + footer_at, 29, footer_at, "Footer");
    if (f.u8("opcode") != kFooter || f.u64("length") != 20)
      fail(footer_at, "no Footer record before the closing magic");
    const uint64_t summary_start = f.u64("summary_start");
    const uint64_t summary_offset_start = f.u64("summary_offset_start");
    const uint32_t summary_crc = f.u32("summary_crc");
    if (summary_start == 0) {
      out_->has_summary = false;
      return;
    }
    if (summary_start < after_data_end || summary_start > footer_at ||
        (summary_offset_start != 0 &&
         (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
      fail(footer_at, "Footer summary offsets (" + std::to_string(summary_start) + ", " +
                          std::to_string(summary_offset_start) + ") lie outside the summary section");
    }
    if (summary_crc != 0) {
      const uint32_t actual = crc32(data + summary_start, footer_at + 1 + 8 + 16 - summary_start);
      if (actual != summary_crc) {
        fail(footer_at,
             "summary CRC mismatch: the footer says " + hex(summary_crc) + ", the bytes give " + hex(actual));
      }
    }
    // The summary must parse as records, and its schemas/channels must agree with the data section's.
    Cursor s(name_, data + summary_start, footer_at - summary_start, summary_start, "summary section");
    RawRecord r;
    while (nextRecord(s, &r, "the summary section")) {
      switch (r.op) {
        case kSchema:
        case kChannel:
          if (r.op == kSchema) {
            schema(r);  // must agree with the data section's definition of the same id
          } else {
            channel(r);
          }
          break;
        case kStatistics: {
          Cursor b = body(r, "Statistics");
          const uint64_t count = b.u64("message_count");
          if (count != out_->messages.size()) {
            fail(r.offset, "Statistics says " + std::to_string(count) + " messages, the data section has " +
                               std::to_string(out_->messages.size()));
          }
          break;
        }
        case kChunkIndex:
        case kAttachmentIndex:
        case kMetadataIndex:
        case kSummaryOffset:
        case kMetadata:
          break;
        default:
          if (r.op < 0x80) fail(r.offset, describe(r.op) + " is not allowed in the summary section");
      }
    }
    out_->has_summary = true;
  }

  const std::string& bytes_;
  const std::string& name_;
  McapFile* out_;
  bool header_seen_ = false;
};

}  // namespace

McapFile parseMcap(const std::string& bytes, const std::string& name) {
  McapFile f;
  f.path = name;
  Parser(bytes, name, &f).run();
  return f;
}

McapFile readMcap(const std::string& path) {
  // A directory opens as a stream and fails only on the first read, with the standard library's own
  // exception (no path in it): name it here, as every other bad path is.
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) throw McapError(path + ": a directory, not an MCAP file");
  // A FIFO, a socket or a device (/dev/zero) would be read without end, or block: a recording is a file.
  const std::filesystem::file_status st = std::filesystem::status(path, ignored);
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    throw McapError(path + ": not a regular file (a FIFO, socket or device); an MCAP recording is read from a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure&) {  // libstdc++ throws from the read itself (e.g. EISDIR, EIO)
    throw McapError(path + ": read error: " + std::strerror(errno));
  }
  if (in.bad()) throw McapError(path + ": read error");
  return parseMcap(bytes, path);
}

}  // namespace vpsc::bag
