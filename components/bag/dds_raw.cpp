#include "dds_raw.hpp"

#include <dds/ddsi/ddsi_keyhash.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsrt/md5.h>

#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>

namespace vpsc::bag {

namespace {

// The serdata: its bytes and its key text, in one allocation.
struct BlobData {
  ddsi_serdata c;
  uint32_t size;         // bytes of CDR including the encapsulation header (0 for SDK_KEY)
  uint32_t key_size;     // bytes of key text
  unsigned char* bytes;  // size bytes, then key_size bytes
};

uint32_t hashKey(const unsigned char* key, uint32_t n) {
  uint32_t h = 2166136261u;  // FNV-1a: the instance hash within this writer only
  for (uint32_t i = 0; i < n; ++i) h = (h ^ key[i]) * 16777619u;
  return h;
}

BlobData* makeData(const ddsi_sertype* type, ddsi_serdata_kind kind, const unsigned char* cdr, uint32_t size,
                   const unsigned char* key, uint32_t key_size) {
  auto* d = static_cast<BlobData*>(std::malloc(sizeof(BlobData) + size + key_size));
  if (!d) return nullptr;
  ddsi_serdata_init(&d->c, type, kind);
  d->size = size;
  d->key_size = key_size;
  d->bytes = reinterpret_cast<unsigned char*>(d + 1);
  if (size && cdr) std::memcpy(d->bytes, cdr, size);  // cdr null: the caller fills the bytes
  if (key_size) std::memcpy(d->bytes + size, key, key_size);
  d->c.hash = hashKey(key, key_size) ^ type->serdata_basehash;
  return d;
}

const BlobData* blob(const ddsi_serdata* d) {
  return reinterpret_cast<const BlobData*>(d);
}

bool sdEqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  const BlobData *x = blob(a), *y = blob(b);
  return x->key_size == y->key_size && std::memcmp(x->bytes + x->size, y->bytes + y->size, x->key_size) == 0;
}
uint32_t sdSize(const ddsi_serdata* d) {
  return blob(d)->size;
}
void sdFree(ddsi_serdata* d) {
  std::free(d);
}
ddsi_serdata* sdFromSerIov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                           const ddsrt_iovec_t* iov, size_t size) {
  // Only used for local construction (the blob topic has writers only); the key is unknown: one instance.
  BlobData* d = makeData(type, kind, nullptr, static_cast<uint32_t>(size), nullptr, 0);
  if (!d) return nullptr;
  size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const size_t n = std::min(static_cast<size_t>(iov[i].iov_len), size - off);
    std::memcpy(d->bytes + off, iov[i].iov_base, n);
    off += n;
  }
  return &d->c;
}
ddsi_serdata* sdFromSer(const ddsi_sertype*, ddsi_serdata_kind, const struct nn_rdata*, size_t) {
  return nullptr;  // no blob readers exist: received data is never turned into blobs
}
ddsi_serdata* sdFromKeyhash(const ddsi_sertype*, const struct ddsi_keyhash*) {
  return nullptr;
}
ddsi_serdata* sdFromSample(const ddsi_sertype*, ddsi_serdata_kind, const void*) {
  return nullptr;
}
void sdToSer(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, blob(d)->bytes + off, sz);
}
ddsi_serdata* sdToSerRef(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = blob(d)->bytes + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}
void sdToSerUnref(ddsi_serdata* d, const ddsrt_iovec_t*) {
  ddsi_serdata_unref(d);
}
bool sdToSample(const ddsi_serdata*, void*, void**, void*) {
  return false;
}
ddsi_serdata* sdToUntyped(const ddsi_serdata* d) {
  const BlobData* b = blob(d);
  BlobData* k = makeData(d->type, SDK_KEY, nullptr, 0, b->bytes + b->size, b->key_size);
  if (!k) return nullptr;
  k->c.type = nullptr;  // untyped, as the interface says
  return &k->c;
}
bool sdUntypedToSample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) {
  return false;
}
size_t sdPrint(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  const int n = std::snprintf(buf, size, "blob %u bytes", blob(d)->size);
  return n < 0 ? 0 : static_cast<size_t>(n);
}
void sdGetKeyhash(const ddsi_serdata* d, ddsi_keyhash* buf, bool) {
  const BlobData* b = blob(d);
  ddsrt_md5_state_t md5;
  ddsrt_md5_init(&md5);
  ddsrt_md5_append(&md5, b->bytes + b->size, b->key_size);
  ddsrt_md5_finish(&md5, reinterpret_cast<ddsrt_md5_byte_t*>(buf->value));
}

const ddsi_serdata_ops kSerdataOps = [] {
  ddsi_serdata_ops ops{};
  ops.eqkey = sdEqkey;
  ops.get_size = sdSize;
  ops.from_ser = sdFromSer;
  ops.from_ser_iov = sdFromSerIov;
  ops.from_keyhash = sdFromKeyhash;
  ops.from_sample = sdFromSample;
  ops.to_ser = sdToSer;
  ops.to_ser_ref = sdToSerRef;
  ops.to_ser_unref = sdToSerUnref;
  ops.to_sample = sdToSample;
  ops.to_untyped = sdToUntyped;
  ops.untyped_to_sample = sdUntypedToSample;
  ops.free = sdFree;
  ops.print = sdPrint;
  ops.get_keyhash = sdGetKeyhash;
  return ops;
}();

void stFree(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete t;
}
void stZeroSamples(const ddsi_sertype*, void*, size_t) {}
void stReallocSamples(void** ptrs, const ddsi_sertype*, void*, size_t, size_t count) {
  for (size_t i = 0; i < count; ++i) ptrs[i] = nullptr;
}
void stFreeSamples(const ddsi_sertype*, void**, size_t, dds_free_op_t) {}
bool stEqual(const ddsi_sertype*, const ddsi_sertype*) {
  return true;
}  // same name and ops: the same
uint32_t stHash(const ddsi_sertype*) {
  return 0;
}

const ddsi_sertype_ops kSertypeOps = [] {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;
  ops.free = stFree;
  ops.zero_samples = stZeroSamples;
  ops.realloc_samples = stReallocSamples;
  ops.free_samples = stFreeSamples;
  ops.equal = stEqual;
  ops.hash = stHash;
  // No type_id/type_map/type_info: matched by type name against typed endpoints.
  return ops;
}();

}  // namespace

BlobTopic::BlobTopic(dds_entity_t participant, const std::string& topic_name, const std::string& type_name,
                     bool keyed) {
  auto* st = new ddsi_sertype;
  ddsi_sertype_init_flags(st, type_name.c_str(), &kSertypeOps, &kSerdataOps,
                          keyed ? 0u : DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
  ddsi_sertype* created = st;
  topic_ = dds_create_topic_sertype(participant, topic_name.c_str(), &created, nullptr, nullptr, nullptr);
  if (topic_ < 0) {
    ddsi_sertype_fini(st);
    delete st;
    throw std::runtime_error("create replay topic '" + topic_name + "' of type '" + type_name +
                             "': " + dds_strretcode(-topic_));
  }
  sertype_ = created;  // Cyclone may hand back an equal sertype it already had
}

dds_return_t BlobTopic::write(dds_entity_t writer, const std::string& cdr, const std::string& key) const {
  BlobData* d =
      makeData(sertype_, SDK_DATA, reinterpret_cast<const unsigned char*>(cdr.data()),
               static_cast<uint32_t>(cdr.size()), reinterpret_cast<const unsigned char*>(key.data()),
               static_cast<uint32_t>(key.size()));
  if (!d) return DDS_RETCODE_OUT_OF_RESOURCES;
  return dds_writecdr(writer, &d->c);  // takes the reference
}

bool takeRaw(dds_entity_t reader, std::string* cdr, dds_sample_info_t* info) {
  ddsi_serdata* sd = nullptr;
  const dds_return_t n = dds_takecdr(reader, &sd, 1, info, DDS_ANY_STATE);
  if (n <= 0) return false;
  cdr->clear();
  if (info->valid_data) {
    const uint32_t size = ddsi_serdata_size(sd);
    cdr->resize(size);
    ddsi_serdata_to_ser(sd, 0, size, cdr->data());
  }
  ddsi_serdata_unref(sd);
  return true;
}

}  // namespace vpsc::bag
