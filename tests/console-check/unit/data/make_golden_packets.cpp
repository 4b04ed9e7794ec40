// Writes the golden operator packets of tests/console-check/unit/packet.test.mjs with the project's own
// encoder (vpsc::input::encodePacket), so that the page's packet.js is compared with it byte for byte.
// Not part of the build (the packets are committed); to remake them, from the repository root:
//   g++ -std=c++17 -Isolver/formats -Isolver/base/include tests/console-check/unit/data/make_golden_packets.cpp \
//       solver/formats/operator_packet.cpp solver/base/src/crc32.cpp -o /tmp/make_golden_packets &&
//   /tmp/make_golden_packets tests/console-check/unit/data/operator_packet_engaged.bin \
//       tests/console-check/unit/data/operator_packet_released.bin
// The samples here and in packet.test.mjs must stay the same.
#include <cstdio>
#include <cstdlib>

#include "operator_packet.hpp"
using namespace vpsc::input;
static void write(const char* path, const OperatorSample& s) {
  const Packet p = encodePacket(s);
  FILE* f = std::fopen(path, "wb");
  if (!f || std::fwrite(p.data(), 1, p.size(), f) != p.size() || std::fclose(f) != 0) {
    std::perror(path);
    std::exit(1);
  }
}
int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_golden_packets ENGAGED.bin RELEASED.bin\n");
    return 2;
  }
  OperatorSample a;
  a.sequence = 0xDEADBEEFu;
  a.sender_time_ns = 1766400000123456789ull;
  a.controllers[0].tracking_valid = true;
  a.controllers[0].buttons = 1;
  a.controllers[0].position[0] = 0.125; a.controllers[0].position[1] = -1.5; a.controllers[0].position[2] = 0.3;
  a.controllers[0].orientation[0] = 0.1; a.controllers[0].orientation[1] = -0.2;
  a.controllers[0].orientation[2] = 0.3; a.controllers[0].orientation[3] = 0.9273618495495703;
  a.controllers[1].tracking_valid = true;
  a.controllers[1].buttons = 6;
  a.controllers[1].position[0] = -0.2; a.controllers[1].position[1] = 1.1; a.controllers[1].position[2] = 0.45;
  a.controllers[1].orientation[0] = 0.0; a.controllers[1].orientation[1] = 0.7071067811865476;
  a.controllers[1].orientation[2] = 0.0; a.controllers[1].orientation[3] = 0.7071067811865476;
  write(argv[1], a);
  OperatorSample b;  // defaults: untracked, released, identity; sequence 0, time 0
  b.sequence = 7;
  b.sender_time_ns = 42;
  b.controllers[1].tracking_valid = true;
  write(argv[2], b);
}
