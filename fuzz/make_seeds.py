#!/usr/bin/env python3
"""Writes the binary seed inputs of fuzz/corpus/png and fuzz/corpus/limb_chain
(the text formats are seeded with the heads of real files; docs/fuzzing.md).
    /usr/bin/python3 fuzz/make_seeds.py
The PNGs are encoded here (zlib + the chunk layout of the PNG specification,
ISO/IEC 15948), independently of OpenCV, which reads them in the target."""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def png(width, height, bit_depth, colour_type, rows):
    """rows: list of bytes objects, one scanline each (filter byte added)."""
    def chunk(tag, payload):
        body = tag + payload
        return struct.pack(">I", len(payload)) + body + struct.pack(">I", zlib.crc32(body))
    raw = b"".join(b"\x00" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n"
            + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9))
            + chunk(b"IEND", b""))


def disk(u, v, width, height, radius, lit, dark):
    return [[lit if (c - u) ** 2 + (r - v) ** 2 <= radius ** 2 else dark
             for c in range(width)] for r in range(height)]


def write(path, data):
    with open(path, "wb") as f:
        f.write(data)


def png_seeds():
    out = os.path.join(HERE, "corpus", "png")
    os.makedirs(out, exist_ok=True)
    img = disk(3, 8, 16, 12, 9, 3000, 100)
    write(os.path.join(out, "gray16_disk.png"),
          png(16, 12, 16, 0, [b"".join(struct.pack(">H", p) for p in row) for row in img]))
    img = disk(2, 2, 8, 8, 4, 200, 10)
    write(os.path.join(out, "gray8_disk.png"), png(8, 8, 8, 0, [bytes(row) for row in img]))
    rgb = [bytes(sum(([r * 60, c * 60, 90] for c in range(4)), [])) for r in range(4)]
    write(os.path.join(out, "rgb8.png"), png(4, 4, 8, 2, rgb))


def chain_seeds():
    out = os.path.join(HERE, "corpus", "limb_chain")
    os.makedirs(out, exist_ok=True)
    size = 256
    # Image mode: flags, sun (+x), disk centre (u, v), radius, disk DN,
    # background DN / 2, then a small patch of pixel values.
    for flags, name in [(0, "image_nominal_default"), (1, "image_overexposed_default"),
                        (2, "image_nominal_paper"), (3, "image_overexposed_paper")]:
        dn = 4095 if flags & 1 else 3000
        head = struct.pack("<Bbbb", flags, 127, 0, 10) + struct.pack("<hhBHB", 40, 128, 90, dn, 50)
        patch = struct.pack("<BBB", 128, 120, 3) + b"".join(struct.pack("<H", 2500) for _ in range(9))
        write(os.path.join(out, name + ".bin"), head + patch)
    # Segments mode: the runs of the same disk (centre u 40, v 128, radius
    # 90) on rows 38..218, clipped to the detector; then windows of 15 x 15
    # px on its limb at position angles -30, 0 and 30 deg.
    segs = []
    for r in range(38, 219, 2):  # every other row: at most 255 segments
        half = math.sqrt(max(0.0, 90.0 ** 2 - (r - 128) ** 2))
        c0, c1 = max(0, math.ceil(40 - half)), min(size - 1, math.floor(40 + half))
        if c1 >= c0:
            segs.append((r, c0, min(255, c1 - c0)))
    body = bytes([len(segs)]) + b"".join(bytes(s) for s in segs)
    write(os.path.join(out, "segments_nominal_default.bin"),
          struct.pack("<Bbbb", 4, 127, 0, 10) + body)
    windows = b""
    for angle_deg in (-30, 0, 30):
        a = math.radians(angle_deg)
        u, v = 40 + 90 * math.cos(a), 128 + 90 * math.sin(a)
        row0, col0 = int(round(v)) - 7, int(round(u)) - 7
        windows += bytes([row0, col0, 14])  # size 14 % 20 + 1 = 15
        for r in range(15):
            for c in range(15):
                inside = (col0 + c - 40) ** 2 + (row0 + r - 128) ** 2 <= 90 ** 2
                windows += struct.pack("<H", 3000 if inside else 100)
    write(os.path.join(out, "segments_windows_nominal_default.bin"),
          struct.pack("<Bbbb", 12, 127, 0, 10) + body + windows)


if __name__ == "__main__":
    png_seeds()
    chain_seeds()
