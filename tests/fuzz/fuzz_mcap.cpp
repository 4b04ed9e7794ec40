// Fuzz target: reading a recording as vpsc-bag play does before it publishes anything -- the MCAP records
// (lengths, CRCs, opcodes, chunks, indexes), the schemas' OMG IDL, and every message's CDR against its
// schema. A bad file must be a McapError (naming file and offset); anything else is a finding.
#include "bag_file.hpp"
#include "fuzz_support.hpp"
#include "mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vpsc::fuzz::writeInput(data, size, ".mcap");
  try {
    const vpsc::bag::BagFile bag(path);
    for (size_t i = 0; i < bag.file().messages.size(); ++i) bag.decode(i);
  } catch (const vpsc::bag::McapError&) {
  }
  return 0;
}
