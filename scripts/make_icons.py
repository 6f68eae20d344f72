#!/usr/bin/env python3
"""Draws the app icons in assets/ (a trajectory spiralling onto a limit cycle, dashed
where it turns back, as in the paper's figures). Standard library only."""
import math
import struct
import zlib
from pathlib import Path


def png(path, size, pixel):
    rows = []
    for j in range(size):
        row = bytearray([0])
        for i in range(size):
            row += bytes(pixel((i + 0.5) / size, (j + 0.5) / size))
        rows.append(bytes(row))
    raw = zlib.compress(b"".join(rows), 9)

    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    head = struct.pack(">IIBBBBB", size, size, 8, 6, 0, 0, 0)
    Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", head) + chunk(b"IDAT", raw) + chunk(b"IEND", b""))


def icon(maskable):
    bg = (34, 52, 78)
    ring = (240, 170, 60)
    trail = (120, 200, 240)

    def pixel(u, v):
        x, y = u - 0.5, v - 0.5
        # Rounded square (full square when maskable: the platform crops it).
        if not maskable:
            q = max(abs(x), abs(y))
            corner = math.hypot(max(abs(x) - 0.38, 0), max(abs(y) - 0.38, 0))
            if q > 0.5 or corner > 0.12:
                return (0, 0, 0, 0)
        scale = 0.75 if maskable else 1.0
        x, y = x / scale, y / scale
        r = math.hypot(x, y)
        th = math.atan2(y, x)
        w = 0.018
        if abs(r - 0.34) < w:
            return ring + (255,)
        # Spiral from inside onto the ring: r = 0.34 (1 − e^(−φ/6)), φ = θ + 2πn.
        for n in range(0, 6):
            phi = th + math.pi + 2 * math.pi * n
            rs = 0.34 * (1 - math.exp(-phi / 6.0))
            if abs(r - rs) < w * 0.8:
                dashed = y < 0
                if dashed and (int(phi * 6) % 2 == 1):
                    break
                return trail + (255,)
        return bg + (255,)

    return pixel


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "assets"
    for name, size, maskable in [
        ("favicon.png", 64, False),
        ("icon-256.png", 256, False),
        ("icon_ios_touch_192.png", 192, True),
        ("maskable_icon_x512.png", 512, True),
        ("icon-1024.png", 1024, False),
    ]:
        png(out / name, size, icon(maskable))
        print("wrote", out / name)
