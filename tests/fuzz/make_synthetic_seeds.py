#!/usr/bin/env python3
"""Writes the synthetic seeds of the decoder fuzz targets (committed under corpus/):
two striped lamps on a 160 x 120 frame (the camera of decoder_setup.hpp) as PNG
(8/16-bit, grey/BGR/BGRA), PGM and BMP for fuzz_decoder_image, and as raw buffers
with fuzz_decoder_raw's 8-byte header. Standard library only.
    python3 tests/fuzz/make_synthetic_seeds.py tests/fuzz/corpus
"""
import os
import struct
import sys
import zlib

LAMPS = ((45, 65, 9, 33.0), (120, 50, 9, 20.8))  # centre x, y, radius px, stripe period lines


def scene(cols):
    def f(x, y):
        v = 10
        for cx, cy, r, per in LAMPS:
            if (x - cx) ** 2 + (y - cy) ** 2 <= r * r:
                line = x if cols else y
                v = 230 if (line / per) % 1.0 < 0.5 else 12
        return v
    return f


def png(path, w, h, ch, bits, pix):
    raw = bytearray()
    for y in range(h):
        raw.append(0)
        for x in range(w):
            v = pix(x, y)
            for _ in range(ch):
                raw += struct.pack(">H", v * 257) if bits == 16 else bytes([v])

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    ct = {1: 0, 3: 2, 4: 6}[ch]
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bits, ct, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + chunk(b"IEND", b""))


def raw(path, w, h, ch, bits, cols, pix):
    out = bytearray([w & 255, w >> 8, h & 255, h >> 8, ch, 1 if bits == 16 else 0, 0, cols])
    for y in range(h):
        for x in range(w):
            v = pix(x, y)
            for _ in range(ch):
                out += struct.pack("<H", v * 257) if bits == 16 else bytes([v])
    with open(path, "wb") as f:
        f.write(out)


def main(root):
    img, rawdir = os.path.join(root, "decoder_image"), os.path.join(root, "decoder_raw")
    os.makedirs(img, exist_ok=True)
    os.makedirs(rawdir, exist_ok=True)
    for cols in (0, 1):
        name = "cols" if cols else "rows"
        for bits in (8, 16):
            for ch in (1, 3, 4):
                png(os.path.join(img, f"synthetic_{name}_{bits}bit_{ch}ch.png"), 160, 120, ch, bits, scene(cols))
            for ch in (1, 3):
                raw(os.path.join(rawdir, f"synthetic_{name}_{bits}bit_{ch}ch.raw"), 160, 120, ch, bits, cols,
                    scene(cols))
    w, h = 64, 48

    def small(x, y):
        return 230 if ((x - 30) ** 2 + (y - 24) ** 2 <= 100 and (y // 6) % 2 == 0) else 12

    with open(os.path.join(img, "synthetic_rows.pgm"), "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h) + bytes(small(x, y) for y in range(h) for x in range(w)))
    row = (w * 3 + 3) // 4 * 4
    pix = bytearray()
    for y in reversed(range(h)):  # BMP rows run bottom-up
        r = bytearray()
        for x in range(w):
            r += bytes([small(x, y)] * 3)
        pix += r + b"\0" * (row - w * 3)
    hdr = b"BM" + struct.pack("<IHHI", 54 + len(pix), 0, 0, 54) + struct.pack(
        "<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(pix), 2835, 2835, 0, 0)
    with open(os.path.join(img, "synthetic_rows.bmp"), "wb") as f:
        f.write(hdr + pix)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "corpus"))
