"""Writes field.asc and dome.png (see README.md). Python 3, standard library only."""
import math
import struct
import zlib

N = 64


def field(x, y):
    # A field falling 2 % to the east, a long swell across it and a low knoll to the north-east.
    return (101.0 - 0.02 * x + 0.25 * math.sin(2 * math.pi * y / 48.0)
            + 0.8 * math.exp(-((x - 50) ** 2 + (y - 52) ** 2) / (2 * 6.0 ** 2)))


with open("field.asc", "w") as f:
    f.write(f"ncols {N}\nnrows {N}\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n")
    for r in range(N):
        y = (N - 1 - r) + 0.5  # the first row is the northern one
        f.write(" ".join(f"{field(c + 0.5, y):.3f}" for c in range(N)) + "\n")

# 32 x 32 16-bit greyscale PNG: a dome 0.5 m high on a 0.25 m base at 0.1 mm per level.
W = 32
rows = []
for r in range(W):
    line = b"\x00"
    for c in range(W):
        d = math.hypot(c - 15.5, r - 15.5) / 15.5
        z = 0.25 + 0.5 * max(0.0, 1 - d * d)
        line += struct.pack(">H", round(z / 1e-4))
    rows.append(line)


def chunk(kind, data):
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


png = (b"\x89PNG\r\n\x1a\n"
       + chunk(b"IHDR", struct.pack(">IIBBBBB", W, W, 16, 0, 0, 0, 0))
       + chunk(b"IDAT", zlib.compress(b"".join(rows), 9))
       + chunk(b"IEND", b""))
with open("dome.png", "wb") as f:
    f.write(png)
