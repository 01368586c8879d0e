"""Downscale viewer-check screenshots for the README: `python shrink.py SRC.png DST.png`.

Keeps the aspect ratio at 960 pixels wide (an optimized RGB PNG; a palette loses the
planners' colours).
"""

import sys

from PIL import Image

WIDTH = 960


def main(src: str, dst: str) -> None:
    with Image.open(src) as image:
        rgb = image.convert("RGB")
        height = round(rgb.height * WIDTH / rgb.width)
        small = rgb.resize((WIDTH, height), Image.Resampling.LANCZOS)
        small.save(dst, optimize=True)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: shrink.py SRC.png DST.png", file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
