// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320; zlib's and MCAP's): crc32("123456789") = 0xCBF43926.
// Portable and dependency-free: the MCAP files and the operator-input UDP packets use it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vpsc {

/// The CRC of `size` bytes, continuing from `crc` (0 to start).
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace vpsc
