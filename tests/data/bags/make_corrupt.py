#!/usr/bin/env python3
"""Makes the corrupted MCAP fixtures from one valid file (tests/data/bags/make_fixtures.sh runs it).

  python3 make_corrupt.py SMALL.mcap OUT_DIR

Each output breaks one thing; test_mcap.cpp checks the error vpsc-bag reports for it (and its offset).
"""
import os
import struct
import sys

src, out = sys.argv[1], sys.argv[2]
data = open(src, "rb").read()
MAGIC = b"\x89MCAP0\r\n"
assert data.startswith(MAGIC)


def records(buf, start):
    """(offset, opcode, body offset, length) of each record from `start` to the end of the data section."""
    pos = start
    while pos < len(buf):
        op = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        yield pos, op, pos + 9, length
        if op == 0x0F:  # DataEnd
            return
        pos += 9 + length


recs = list(records(data, len(MAGIC)))
first = {}
for r in recs:
    first.setdefault(r[1], r)
os.makedirs(out, exist_ok=True)


def write(name, buf):
    open(os.path.join(out, name), "wb").write(bytes(buf))


write("not_mcap.mcap", b"# this is a text file, not a recording\n" * 4)

chunk_off, _, chunk_body, chunk_len = first[0x06]
# A chunk cut in half: the file ends inside a record.
write("truncated.mcap", data[: chunk_off + chunk_len // 2])

# A flipped byte in a chunk's records: its CRC no longer matches.
buf = bytearray(data)
records_start = chunk_body + 8 + 8 + 8 + 4 + 4 + len("") + 8
buf[records_start + 40] ^= 0xFF
write("bad_chunk_crc.mcap", buf)

# A record of the data section with an opcode MCAP v0 does not define.
buf = bytearray(data)
buf[chunk_off] = 0x42
write("unknown_opcode.mcap", buf)

# A channel that refers to a schema the file does not define.
ch_off, _, ch_body, _ = first[0x04]
buf = bytearray(data)
struct.pack_into("<H", buf, ch_body + 2, 99)
write("channel_without_schema.mcap", buf)

# An interrupted recording: everything before DataEnd, ending on a record boundary (what a killed recorder
# leaves). This one is readable.
data_end = first[0x0F][0]
write("interrupted.mcap", data[:data_end])
print(f"{out}: 6 files from {src} ({len(recs)} data-section records)")
