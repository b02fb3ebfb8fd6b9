#!/usr/bin/env python3
"""Renders a test frame: grey floor, optionally a yellow sign board with lines of text
in Pillow's built-in scalable font, and prints JSON with each line's pixel box
(x0, y0, x1, y1, inclusive) as Pillow measured it.

Usage: render_sign.py OUT.png [--lines "CAUTION|WET FLOOR"] [--at X,Y] [--size 44]
       [--width 640] [--height 480]
"""

import argparse
import json

from PIL import Image, ImageDraw, ImageFont


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--lines", default="")
    ap.add_argument("--at", default="200,160")
    ap.add_argument("--size", type=int, default=44)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    args = ap.parse_args()

    img = Image.new("RGB", (args.width, args.height), (200, 200, 195))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=args.size)
    x, y = (int(v) for v in args.at.split(","))
    lines = [l for l in args.lines.split("|") if l]
    boxes = []
    if lines:
        measured = [draw.textbbox((x, y + i * int(args.size * 1.6)), l, font=font) for i, l in enumerate(lines)]
        pad = args.size // 2
        board = [min(b[0] for b in measured) - pad, min(b[1] for b in measured) - pad,
                 max(b[2] for b in measured) + pad, max(b[3] for b in measured) + pad]
        draw.rectangle(board, fill=(250, 210, 0))
        for i, line in enumerate(lines):
            draw.text((x, y + i * int(args.size * 1.6)), line, fill=(0, 0, 0), font=font)
            b = measured[i]
            boxes.append({"text": line, "box": [b[0], b[1], b[2] - 1, b[3] - 1]})
    img.save(args.out)
    print(json.dumps({"image": args.out, "lines": boxes}))


if __name__ == "__main__":
    main()
