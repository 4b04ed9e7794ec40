#!/usr/bin/env python3
"""Makes the corrupted MCAP fixtures from one valid file (tests/data/bags/make_fixtures.sh runs it).

  python3 make_corrupt.py SMALL.mcap OUT_DIR

Each output breaks one thing; test_mcap.cpp checks the error vpsc-bag reports for it (and its offset);
undecodable.mcap is a valid file with one message that does not decode (tests/CMakeLists.txt checks info,
play and export on it).
"""
import os
import struct
import sys
import zlib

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

# A valid file (every record and CRC right) with one message that does not decode against its schema: the
# second vpsc/joint_states sample's first member, the key `arm` (string<31>), claims 0xFFFFFFFF bytes.
# vpsc-bag info reports it and play refuses the file.
joint_states = None
for off, op, body, length in recs:
    if op == 0x04:  # Channel: id u16, schema_id u16, topic string
        (channel_id, _, topic_len) = struct.unpack_from("<HHI", data, body)
        if data[body + 8 : body + 8 + topic_len] == b"vpsc/joint_states":
            joint_states = channel_id
assert joint_states is not None, "no vpsc/joint_states channel"
buf = bytearray(data)
(records_len,) = struct.unpack_from("<Q", data, records_start - 8)
pos, seen, target = records_start, 0, None
while pos < records_start + records_len:
    op = data[pos]
    (length,) = struct.unpack_from("<Q", data, pos + 1)
    if op == 0x05 and struct.unpack_from("<H", data, pos + 9)[0] == joint_states:
        seen += 1
        if seen == 2:
            target = pos + 9 + 2 + 4 + 8 + 8  # the message data: encapsulation header, then the members
            break
    pos += 9 + length
assert target is not None, "fewer than two vpsc/joint_states messages in the first chunk"
assert data[target : target + 2] == b"\x00\x01", "not little-endian XCDR1"
(arm_len,) = struct.unpack_from("<I", data, target + 4)
assert 0 < arm_len <= 32, f"the first member is not a short string (length {arm_len})"
struct.pack_into("<I", buf, target + 4, 0xFFFFFFFF)
# Its chunk's CRC and the data section's CRC (DataEnd), so that only the message is wrong.
struct.pack_into("<I", buf, chunk_body + 24, zlib.crc32(bytes(buf[records_start : records_start + records_len])))
(data_crc,) = struct.unpack_from("<I", data, first[0x0F][2])
if data_crc:
    struct.pack_into("<I", buf, first[0x0F][2], zlib.crc32(bytes(buf[:data_end])))
write("undecodable.mcap", buf)
print(f"{out}: 7 files from {src} ({len(recs)} data-section records)")
