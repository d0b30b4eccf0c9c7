#!/usr/bin/env python3
"""CIELAB (D65) of a grid of 8-bit sRGB colours from a colour library Easel does not share code
with: scikit-image if python3 has it, else colour-science. Used by
perception/tests/unit/lab_conversion_test.cpp.

Usage: lab_reference.py STEP OUT. The colours are every STEP-th level of each channel and 255
(red outermost, blue innermost); OUT receives their L, a, b as little-endian float64 triples.
Prints the library it used. Exits 77 with the reason when neither library is importable.
"""

import struct
import sys


def levels(step):
    values = list(range(0, 256, step))
    if values[-1] != 255:
        values.append(255)
    return values


def grid(step):
    v = levels(step)
    return [(r, g, b) for r in v for g in v for b in v]


def with_skimage(colours):
    import numpy as np
    from skimage.color import rgb2lab

    rgb = np.array(colours, dtype=np.float64).reshape(-1, 1, 3) / 255.0
    return rgb2lab(rgb, illuminant="D65", observer="2").reshape(-1, 3), "scikit-image"


def with_colour_science(colours):
    import colour
    import numpy as np

    rgb = np.array(colours, dtype=np.float64) / 255.0
    xyz = colour.sRGB_to_XYZ(rgb)
    d65 = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"]
    return colour.XYZ_to_Lab(xyz, d65), "colour-science"


def main():
    step, out = int(sys.argv[1]), sys.argv[2]
    colours = grid(step)
    lab = None
    reasons = []
    for convert in (with_skimage, with_colour_science):
        try:
            lab, name = convert(colours)
            break
        except ImportError as e:
            reasons.append(str(e))
    if lab is None:
        print("neither scikit-image nor colour-science can be imported by python3 ("
              + "; ".join(reasons) + ")")
        return 77
    with open(out, "wb") as f:
        for row in lab:
            f.write(struct.pack("<3d", *(float(x) for x in row)))
    print(name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
