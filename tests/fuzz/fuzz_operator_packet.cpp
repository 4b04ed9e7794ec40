// Fuzz target: the operator-input UDP packet (what vpsc-input-bridge does with every datagram). Properties:
// decoding never reads past the datagram (ASan), an accepted packet re-encodes to exactly its bytes, and
// the sequence bookkeeping takes any number. VPSC_FUZZ_WRITE_SEEDS=DIR writes valid packets as seeds.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "operator_packet.hpp"

namespace {

vpsc::input::OperatorSample seedSample(uint32_t sequence, bool tracking) {
  vpsc::input::OperatorSample s;
  s.sequence = sequence;
  s.sender_time_ns = 1797346578138994857ull + sequence;
  for (int c = 0; c < 2; ++c) {
    s.controllers[c].tracking_valid = tracking;
    s.controllers[c].buttons = c == 0 ? 0x3u : 0x0u;
    s.controllers[c].position[0] = 0.1 * c;
    s.controllers[c].position[1] = 1.2;
    s.controllers[c].position[2] = -0.3;
  }
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("VPSC_FUZZ_WRITE_SEEDS")) {
    int n = 0;
    for (uint32_t seq : {0u, 1u, 4294967295u}) {
      for (bool tracking : {true, false}) {
        const vpsc::input::Packet p = vpsc::input::encodePacket(seedSample(seq, tracking));
        std::ofstream(std::string(dir) + "/packet-" + std::to_string(n++), std::ios::binary)
            .write(reinterpret_cast<const char*>(p.data()), static_cast<std::streamsize>(p.size()));
      }
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vpsc::input::OperatorSample s;
  if (vpsc::input::decodePacket(data, size, &s) != vpsc::input::PacketError::kNone) return 0;
  const vpsc::input::Packet again = vpsc::input::encodePacket(s);
  if (size != again.size() || std::memcmp(data, again.data(), size) != 0) {
    std::fprintf(stderr, "an accepted packet does not re-encode to its own bytes\n");
    std::abort();
  }
  static vpsc::input::PacketSequence sequence;
  static double now_s = 0.0;
  now_s += 0.011;
  sequence.check(s.sequence, now_s);
  return 0;
}
