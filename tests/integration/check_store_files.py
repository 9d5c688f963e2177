#!/usr/bin/env python3
"""check_store_files.py STORE: every file of a (possibly interrupted) store is either
complete and valid or a temporary file (*.tmp.<pid>) that readers ignore: tile and border
files have their magic, every section's CRC-32 and the trailer CRC (store/README.md);
manifest.json, the tile records tiles/*.json and qa/*.json parse as JSON.
Prints the number of files checked and of temporaries; exits 1 on the first bad file."""
import json
import os
import re
import struct
import sys
import zlib

store = sys.argv[1]
TMP = re.compile(r"\.tmp\.\d+$")
checked = temporaries = 0


def bad(path, why):
    print(f"BAD {path}: {why}")
    sys.exit(1)


def check_framed(path, magic):
    b = open(path, "rb").read()
    if len(b) < 28 or b[:8] != magic:
        bad(path, "bad magic or too short")
    if b[-12:-4] != b"TNMEND\0\0":
        bad(path, "no trailer")
    if zlib.crc32(b[:-12]) != struct.unpack("<I", b[-4:])[0]:
        bad(path, "trailer CRC mismatch")
    count = struct.unpack("<I", b[12:16])[0]
    off = 16
    for _ in range(count):
        length = struct.unpack("<Q", b[off + 4:off + 12])[0]
        payload = b[off + 12:off + 12 + length]
        if len(payload) != length or zlib.crc32(payload) != struct.unpack("<I", b[off + 12 + length:off + 16 + length])[0]:
            bad(path, "section CRC mismatch")
        off += 16 + length
    if off != len(b) - 12:
        bad(path, "sections do not end at the trailer")


for root, _, files in os.walk(store):
    for name in files:
        path = os.path.join(root, name)
        if TMP.search(name):
            temporaries += 1
            continue
        checked += 1
        if name.endswith(".tnt"):
            check_framed(path, b"TNMTILE\0")
        elif name.endswith(".tnb"):
            check_framed(path, b"TNMBORD\0")
        elif name.endswith(".json"):
            try:
                json.load(open(path))
            except ValueError as e:
                bad(path, f"not JSON ({e})")
print(f"{checked} files valid, {temporaries} temporary")
