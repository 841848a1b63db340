#!/usr/bin/env python3
"""Writes the seeds of fuzz_texture into fuzz/seeds/texture: one tiny image of each kind
of file a scene may name as a texture, so that the fuzzer starts inside every decoder.
Run from the repository root; the JPEGs need cjpeg (Debian's libjpeg-turbo-progs)."""

import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

OUT = os.path.join("fuzz", "seeds", "texture")
W, H = 3, 2
# A 3x2 image: red, green, blue over white, grey, black; alpha falling along the rows.
RGB = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255), (128, 128, 128), (0, 0, 0)]
ALPHA = [255, 128, 0, 255, 64, 0]
GREY = [0, 64, 128, 192, 255, 32]


def write(name, data):
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)


def png_chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def png(color_type, depth, rows, extra=b"", interlace=0):
    """rows: the filtered scanlines' bytes (a filter byte, then the row)."""
    ihdr = struct.pack(">IIBBBBB", W, H, depth, color_type, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + extra +
            png_chunk(b"IDAT", zlib.compress(rows, 9)) + png_chunk(b"IEND", b""))


def rows_of(pixels, filter_byte=0):
    out = b""
    for y in range(H):
        out += bytes([filter_byte]) + b"".join(pixels[y * W:(y + 1) * W])
    return out


def pngs():
    rgb = [bytes(c) for c in RGB]
    rgba = [bytes(c) + bytes([a]) for c, a in zip(RGB, ALPHA)]
    write("rgb.png", png(2, 8, rows_of(rgb)))
    write("rgba-sub-filter.png", png(6, 8, rows_of(rgba, 1)))
    grey16 = [struct.pack(">H", g * 257) for g in GREY]
    write("grey16.png", png(0, 16, rows_of(grey16, 2)))
    # Palette with transparency: indices 0..5 into the six colours.
    plte = png_chunk(b"PLTE", b"".join(rgb)) + png_chunk(b"tRNS", bytes(ALPHA))
    write("palette-trns.png", png(3, 8, rows_of([bytes([i]) for i in range(6)]), plte))
    # Adam7: the passes that the 3x2 image's pixels fall in, each its own filtered rows.
    write("interlaced.png", png(2, 8, adam7(rgb), interlace=1))


def adam7(pixels):
    passes = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2),
              (0, 1, 1, 2)]
    out = b""
    for x0, y0, dx, dy in passes:
        xs = list(range(x0, W, dx))
        ys = list(range(y0, H, dy))
        if not xs or not ys:
            continue
        for y in ys:
            out += b"\x00" + b"".join(pixels[y * W + x] for x in xs)
    return out


def pnms():
    write("rgb-p6.ppm", b"P6\n# a comment\n%d %d\n255\n" % (W, H) + b"".join(bytes(c) for c in RGB))
    write("grey-p5.pgm", b"P5 %d %d 255\n" % (W, H) + bytes(GREY))
    write("grey16-p5.pgm", b"P5\n%d %d\n65535\n" % (W, H) + b"".join(struct.pack(">H", g * 257)
                                                                   for g in GREY))
    # ASCII PPM: stb_image reads only the binary P5 and P6, so this one is refused.
    write("rgb-p3.ppm", b"P3\n%d %d\n255\n" % (W, H) +
          b"\n".join(b"%d %d %d" % c for c in RGB) + b"\n")


def tga_header(image_type, depth, colormap=None, descriptor=0):
    cmap_type, cmap_len, cmap_depth = (1, len(colormap), 24) if colormap else (0, 0, 0)
    return struct.pack("<BBBHHBHHHHBB", 0, cmap_type, image_type, 0, cmap_len, cmap_depth, 0, 0,
                       W, H, depth, descriptor)


def tgas():
    bgr = [bytes((b, g, r)) for r, g, b in RGB]
    bgra = [bytes((b, g, r, a)) for (r, g, b), a in zip(RGB, ALPHA)]
    # Uncompressed true colour, rows from the bottom (TGA's default).
    write("rgb.tga", tga_header(2, 24) + b"".join(bgr))
    # RLE true colour with alpha, rows from the top: a run of two, then four raw pixels.
    rle = bytes([0x81]) + bgra[0] + bytes([0x03]) + b"".join(bgra[2:6])
    write("rgba-rle.tga", tga_header(10, 32, descriptor=0x28) + rle)
    # Colour-mapped, and RLE grey.
    write("colormap.tga", tga_header(1, 8, colormap=RGB) + b"".join(bgr) + bytes(range(6)))
    write("grey-rle.tga", tga_header(11, 8) + bytes([0x82, GREY[0], 0x02]) + bytes(GREY[3:6]))


def jpegs():
    cjpeg = shutil.which("cjpeg")
    if not cjpeg:
        print("texture_seeds.py: no cjpeg (apt-get install libjpeg-turbo-progs); JPEGs left out",
              file=sys.stderr)
        return
    with tempfile.TemporaryDirectory() as tmp:
        ppm = os.path.join(tmp, "in.ppm")
        # 16x8, so that chroma subsampling leaves two MCUs.
        with open(ppm, "wb") as f:
            f.write(b"P6 16 8 255\n" + b"".join(bytes(RGB[(x // 4 + y // 4) % 6])
                                                for y in range(8) for x in range(16)))
        for name, args in [("baseline.jpg", ["-quality", "50", "-optimize"]),
                           ("progressive.jpg", ["-quality", "25", "-progressive"]),
                           ("grey.jpg", ["-quality", "50", "-grayscale", "-optimize"]),
                           ("restart.jpg", ["-quality", "25", "-restart", "1B", "-sample", "1x1", "-optimize"])]:
            data = subprocess.run([cjpeg] + args + [ppm], check=True, capture_output=True).stdout
            write(name, data)


def others():
    # BMP, 24-bit bottom-up rows padded to 4 bytes, and the classic 1x1 GIF.
    row_bytes = (3 * W + 3) // 4 * 4
    pixels = b""
    for y in reversed(range(H)):
        row = b"".join(bytes((b, g, r)) for r, g, b in RGB[y * W:(y + 1) * W])
        pixels += row + b"\0" * (row_bytes - len(row))
    info = struct.pack("<IiiHHIIiiII", 40, W, H, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
    write("rgb.bmp", b"BM" + struct.pack("<IHHI", 14 + 40 + len(pixels), 0, 0, 54) + info + pixels)
    write("pixel.gif", bytes.fromhex("47494638396101000100800000ffffff00000021f90401000000002c"
                                     "00000000010001000002024401003b"))


def main():
    os.makedirs(OUT, exist_ok=True)
    pngs()
    pnms()
    tgas()
    jpegs()
    others()


if __name__ == "__main__":
    main()
