// The console's camera frame: one binary WebSocket message per image, the JPEG behind a 44-byte header, every
// integer little-endian (docs/components/console.md):
//
//   offset size  field
//        0    4  magic "VPCF"
//        4    4  version = 1
//        8    8  capture stamp: ns since the Unix epoch (the image's header.stamp, the camera host's clock)
//       16    8  console receive time: ns since the Unix epoch (the console's clock)
//       24    8  console send time: ns since the Unix epoch (the console's clock; when queued for the client)
//       32    4  width, px
//       36    4  height, px
//       40    4  JPEG length L
//       44    L  JPEG
//
// DDS-free, no clock read. The decoder is what the tests (and any C++ reader) use; the page has its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace vpsc::console {

inline constexpr char kCameraFrameMagic[4] = {'V', 'P', 'C', 'F'};
inline constexpr uint32_t kCameraFrameVersion = 1;
inline constexpr size_t kCameraFrameHeaderSize = 44;

struct CameraFrameHeader {
  int64_t capture_stamp_ns = 0;  ///< the image's header.stamp, ns since the Unix epoch (camera host's clock)
  int64_t receive_ns = 0;        ///< when the console received the image, ns since the Unix epoch
  int64_t send_ns = 0;           ///< when the console queued this message for the client, same clock
  uint32_t width = 0;            ///< px
  uint32_t height = 0;           ///< px
};

/// The message: header then `jpeg` (size bytes). Throws std::invalid_argument when the JPEG does not fit the
/// 32-bit length (>= 4 GiB) or `jpeg` is null with size > 0.
std::string encodeCameraFrame(const CameraFrameHeader& header, const uint8_t* jpeg, size_t size);

/// Reads a message made by encodeCameraFrame. False, with `*why` (if given) naming the problem (shorter than
/// the header, magic, version, a JPEG length that is not the rest of the message), when it is not one; the
/// outputs are then untouched. `*jpeg` gets a copy of the JPEG bytes.
bool decodeCameraFrame(const uint8_t* data, size_t size, CameraFrameHeader* header, std::string* jpeg,
                       std::string* why = nullptr);

/// The send time written into an encoded message (offset 24) for one client, in place. `*frame` must hold an
/// encoded message (at least the header; std::invalid_argument otherwise): the node encodes once per image
/// and stamps each client's copy when it queues it.
void setCameraFrameSendTime(std::string* frame, int64_t send_ns);

}  // namespace vpsc::console
