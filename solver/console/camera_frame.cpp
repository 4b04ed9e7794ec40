// The console's camera frame (camera_frame.hpp).
#include "camera_frame.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>

namespace vpsc::console {

namespace {

void putU32(char* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}
void putI64(char* out, int64_t value) {
  const auto v = static_cast<uint64_t>(value);
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}
uint32_t getU32(const uint8_t* in) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | in[i];
  return v;
}
int64_t getI64(const uint8_t* in) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | in[i];
  return static_cast<int64_t>(v);
}

}  // namespace

std::string encodeCameraFrame(const CameraFrameHeader& header, const uint8_t* jpeg, size_t size) {
  if (size > std::numeric_limits<uint32_t>::max()) {
    throw std::invalid_argument("encodeCameraFrame: a JPEG of " + std::to_string(size) +
                                " bytes does not fit the frame's 32-bit length");
  }
  if (jpeg == nullptr && size > 0) throw std::invalid_argument("encodeCameraFrame: no JPEG bytes");
  std::string out(kCameraFrameHeaderSize + size, '\0');
  char* p = out.data();
  std::memcpy(p, kCameraFrameMagic, 4);
  putU32(p + 4, kCameraFrameVersion);
  putI64(p + 8, header.capture_stamp_ns);
  putI64(p + 16, header.receive_ns);
  putI64(p + 24, header.send_ns);
  putU32(p + 32, header.width);
  putU32(p + 36, header.height);
  putU32(p + 40, static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(p + kCameraFrameHeaderSize, jpeg, size);
  return out;
}

bool decodeCameraFrame(const uint8_t* data, size_t size, CameraFrameHeader* header, std::string* jpeg,
                       std::string* why) {
  const auto fail = [why](const std::string& what) {
    if (why != nullptr) *why = what;
    return false;
  };
  if (size < kCameraFrameHeaderSize) {
    return fail(std::to_string(size) + " bytes: shorter than the " + std::to_string(kCameraFrameHeaderSize) +
                "-byte header");
  }
  if (std::memcmp(data, kCameraFrameMagic, 4) != 0) return fail("magic: not \"VPCF\"");
  const uint32_t version = getU32(data + 4);
  if (version != kCameraFrameVersion) {
    return fail("version " + std::to_string(version) + ": expected " + std::to_string(kCameraFrameVersion));
  }
  const uint32_t length = getU32(data + 40);
  if (length != size - kCameraFrameHeaderSize) {
    return fail("JPEG length " + std::to_string(length) + ": the message has " +
                std::to_string(size - kCameraFrameHeaderSize) + " bytes after the header");
  }
  header->capture_stamp_ns = getI64(data + 8);
  header->receive_ns = getI64(data + 16);
  header->send_ns = getI64(data + 24);
  header->width = getU32(data + 32);
  header->height = getU32(data + 36);
  jpeg->assign(reinterpret_cast<const char*>(data) + kCameraFrameHeaderSize, length);
  return true;
}

void setCameraFrameSendTime(std::string* frame, int64_t send_ns) {
  if (frame->size() < kCameraFrameHeaderSize || std::memcmp(frame->data(), kCameraFrameMagic, 4) != 0) {
    throw std::invalid_argument("setCameraFrameSendTime: not an encoded camera frame");
  }
  putI64(frame->data() + 24, send_ns);
}

}  // namespace vpsc::console
