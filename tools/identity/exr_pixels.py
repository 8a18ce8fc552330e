#!/usr/bin/env python3
"""Prints the SHA-256 of an OpenEXR file with its per-run header values
taken out, for the byte-identity check (tools/identity/check.sh).

A region or tile EXR records `render_ms=...` (the time it took) in glint's
`glint` string attribute, so two renders of the same region differ in that
line and, because the header's length changes, in every chunk offset. This
hashes instead: the magic and version, every header attribute as written
except that the `render_ms` line is dropped from the `glint` attribute, the
chunk offsets relative to the end of the header, and the chunk bytes
unchanged. Everything else in the file is covered.

Only single-part scan-line or tile files (what glint writes) are read.
"""
import hashlib
import struct
import sys


def cstr(data, pos):
    end = data.index(b"\0", pos)
    return data[pos:end], end + 1


def normalized(data):
    if data[:4] != b"\x76\x2f\x31\x01":
        raise SystemExit("not an OpenEXR file")
    flags = struct.unpack_from("<I", data, 4)[0]
    if flags & 0x1000:
        raise SystemExit("multi-part EXR: not supported")
    out = bytearray(data[:8])
    pos = 8
    while True:
        name, pos = cstr(data, pos)
        if not name:
            break
        kind, pos = cstr(data, pos)
        size = struct.unpack_from("<i", data, pos)[0]
        pos += 4
        value = data[pos:pos + size]
        pos += size
        if name == b"glint" and kind == b"string":
            lines = [l for l in value.split(b"\n") if not l.startswith(b"render_ms=")]
            value = b"\n".join(lines)
        out += name + b"\0" + kind + b"\0" + struct.pack("<i", len(value)) + value
    out += b"\0"
    header_end = pos
    first = struct.unpack_from("<Q", data, header_end)[0]
    chunks = (first - header_end) // 8
    for i in range(chunks):
        offset = struct.unpack_from("<Q", data, header_end + 8 * i)[0]
        out += struct.pack("<Q", offset - header_end)
    out += data[header_end + 8 * chunks:]
    return bytes(out)


for path in sys.argv[1:]:
    with open(path, "rb") as f:
        print(hashlib.sha256(normalized(f.read())).hexdigest())
