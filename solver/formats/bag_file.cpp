#include "bag_file.hpp"

namespace vpsc::bag {

BagFile::BagFile(const std::string& path) : file_(readMcap(path)) {
  std::map<uint16_t, const idl::Definitions*> by_schema;
  for (const auto& [id, sc] : file_.schemas) {
    if (sc.encoding != "omgidl") continue;  // other encodings: bytes only
    try {
      definitions_.push_back(std::make_unique<idl::Definitions>(
          idl::Definitions::parse(sc.data, path + ": schema " + std::to_string(id) + " '" + sc.name + "'")));
    } catch (const idl::IdlError& e) {
      throw McapError(e.what());
    }
    by_schema[id] = definitions_.back().get();
  }
  for (const auto& [id, c] : file_.channels) {
    if (c.message_encoding != "cdr") {
      throw McapError(path + ": channel " + std::to_string(id) + " ('" + c.topic +
                      "') has message encoding '" + c.message_encoding + "'; vpsc-bag handles 'cdr' only");
    }
    auto it = by_schema.find(c.schema_id);
    if (it == by_schema.end()) continue;
    const std::string& name = file_.schemas.at(c.schema_id).name;
    const idl::Type* t = it->second->find(name);
    if (!t || t->kind != idl::Kind::kStruct) {
      throw McapError(path + ": schema " + std::to_string(c.schema_id) + " is named '" + name +
                      "' but its IDL defines no struct of that name");
    }
    types_[id] = t;
  }
}

const idl::Type* BagFile::typeOf(uint16_t channel) const {
  auto it = types_.find(channel);
  return it == types_.end() ? nullptr : it->second;
}

std::string BagFile::typeNameOf(uint16_t channel) const {
  const Channel& c = file_.channels.at(channel);
  if (c.schema_id != 0) return file_.schemas.at(c.schema_id).name;
  auto it = c.metadata.find("dds_type_name");
  return it == c.metadata.end() ? std::string() : it->second;
}

std::vector<idl::Field> BagFile::decode(size_t i) const {
  const Message& m = file_.messages.at(i);
  const idl::Type* t = typeOf(m.channel_id);
  const Channel& c = file_.channels.at(m.channel_id);
  if (!t) throw McapError(file_.path + ": topic '" + c.topic + "' has no omgidl schema: cannot decode it");
  try {
    return idl::decodeCdr(*t, reinterpret_cast<const uint8_t*>(m.data.data()), m.data.size());
  } catch (const idl::DecodeError& e) {
    throw McapError(file_.path + ": message " + std::to_string(i) + " on '" + c.topic + "' (log time " +
                    std::to_string(m.log_time_ns) + " ns) does not decode as " + t->name + ": " + e.what());
  }
}

std::map<uint16_t, BagFile::DecodeCheck> BagFile::checkDecoding() const {
  std::map<uint16_t, DecodeCheck> checks;
  for (const auto& [id, type] : types_) checks[id];
  for (size_t i = 0; i < file_.messages.size(); ++i) {
    auto it = checks.find(file_.messages[i].channel_id);
    if (it == checks.end()) continue;
    DecodeCheck& c = it->second;
    ++c.messages;
    try {
      decode(i);
    } catch (const McapError& e) {
      if (c.undecodable++ == 0) c.first_error = e.what();
    }
  }
  return checks;
}

std::string BagFile::keyOf(size_t i, const std::vector<idl::Field>& fields) const {
  const idl::Type* t = typeOf(file_.messages.at(i).channel_id);
  if (!t) return "";
  std::string key;
  for (const idl::Member& m : t->members) {
    if (!m.key) continue;
    const idl::Field* f = idl::findField(fields, m.name);
    if (f) key += (key.empty() ? "" : "/") + f->text;
  }
  return key;
}

bool BagFile::keyed(uint16_t channel) const {
  const idl::Type* t = typeOf(channel);
  if (!t) return false;
  for (const idl::Member& m : t->members) {
    if (m.key) return true;
  }
  return false;
}

int64_t BagFile::stampOf(const std::vector<idl::Field>& fields) {
  const idl::Field* sec = idl::findField(fields, "header.stamp.sec");
  const idl::Field* nsec = idl::findField(fields, "header.stamp.nanosec");
  if (!sec || !nsec) return -1;
  return std::stoll(sec->text) * 1000000000LL + std::stoll(nsec->text);
}

}  // namespace vpsc::bag
