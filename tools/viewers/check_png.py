#!/usr/bin/env python3
"""Judge a viewer screenshot: fail on a black, blank or error frame.

    check_png.py SHOT.png [--small OUT.png WIDTH] [--colours '#1f77b4,#ff7f0e,...']

- black: almost every pixel darker than BLACK_LEVEL;
- blank: almost no detail (the share of pixels away from the frame's most common colour is
  below MIN_DETAIL) -- the viewer's empty or welcome screen, a frame before anything loaded;
- error frame: none of the scheme colours given with --colours is drawn (at least
  MIN_COLOUR_PIXELS pixels within COLOUR_TOLERANCE of each): the recording's UAVs, routes and
  plot lines are missing.
With --small, also writes a copy scaled to WIDTH pixels wide, as an optimised palette PNG (the
docs' screenshots). Prints one line of measurements; exit status 1 when the frame fails.
"""
import sys

import numpy as np
from PIL import Image

BLACK_LEVEL = 12          # 0..255 luminance below which a pixel counts as black
MAX_BLACK_SHARE = 0.98
MIN_DETAIL = 0.05         # share of pixels not of the dominant colour
COLOUR_TOLERANCE = 40     # max channel distance (0..255) to count as a scheme colour
MIN_COLOUR_PIXELS = 200   # per scheme colour, at the shot's resolution


def parse(argv):
    args = {"small": None, "colours": []}
    rest = []
    i = 0
    while i < len(argv):
        if argv[i] == "--small":
            args["small"] = (argv[i + 1], int(argv[i + 2]))
            i += 3
        elif argv[i] == "--colours":
            args["colours"] = [c for c in argv[i + 1].split(",") if c]
            i += 2
        else:
            rest.append(argv[i])
            i += 1
    if len(rest) != 1:
        raise SystemExit(__doc__)
    return rest[0], args


def main(argv):
    path, args = parse(argv)
    img = Image.open(path).convert("RGB")
    px = np.asarray(img).reshape(-1, 3).astype(np.int16)
    lum = 0.2126 * px[:, 0] + 0.7152 * px[:, 1] + 0.0722 * px[:, 2]
    black = float(np.mean(lum < BLACK_LEVEL))
    values, counts = np.unique(px // 8, axis=0, return_counts=True)
    detail = 1.0 - counts.max() / len(px)
    found = {}
    for hexc in args["colours"]:
        c = np.array([int(hexc[i:i + 2], 16) for i in (1, 3, 5)], dtype=np.int16)
        found[hexc] = int(np.sum(np.max(np.abs(px - c), axis=1) <= COLOUR_TOLERANCE))
    problems = []
    if black > MAX_BLACK_SHARE:
        problems.append(f"black frame ({black:.1%} black pixels)")
    if detail < MIN_DETAIL:
        problems.append(f"blank frame ({detail:.1%} of pixels off the dominant colour)")
    missing = [c for c, n in found.items() if n < MIN_COLOUR_PIXELS]
    if missing:
        problems.append(f"scheme colours not drawn: {missing}")
    print(f"{path}: {img.width}x{img.height}, black {black:.1%}, detail {detail:.1%}, "
          f"scheme colour pixels {found}" + ("" if not problems else " -- " + "; ".join(problems)))
    if args["small"] is not None:
        out, width = args["small"]
        h = round(img.height * width / img.width)
        small = img.resize((width, h), Image.LANCZOS).quantize(colors=128, method=Image.MEDIANCUT)
        small.save(out, optimize=True)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
