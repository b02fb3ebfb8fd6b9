#!/usr/bin/env python3
"""Renders a test frame: grey floor, optionally a sign board with lines of text, and
prints JSON with each line's pixel box (x0, y0, x1, y1, inclusive) as Pillow measured it
before any rotation.

Usage: render_sign.py OUT.png [--lines "CAUTION|WET FLOOR"] [--at X,Y] [--size 44]
       [--width 640] [--height 480] [--font default|PATH.ttf] [--ink R,G,B]
       [--board R,G,B] [--rotate DEGREES] [--blur RADIUS] [--jpeg QUALITY]
       render_sign.py --batch SPECS.json
         (a JSON list of objects with the same keys, "out" for OUT; one JSON line each)

The text is Pillow's built-in scalable font by default. --rotate turns the whole frame
about the board's centre (counter-clockwise, degrees), --blur applies a Gaussian blur,
--jpeg saves the frame as JPEG of that quality (whatever OUT's extension).
"""

import argparse
import json

from PIL import Image, ImageDraw, ImageFilter, ImageFont

FLOOR = (200, 200, 195)


def colour(text):
    return tuple(int(v) for v in text.split(","))


def render(out, lines="", at="200,160", size=44, width=640, height=480, font="default",
           ink="0,0,0", board="250,210,0", rotate=0.0, blur=0.0, jpeg=0):
    img = Image.new("RGB", (int(width), int(height)), FLOOR)
    draw = ImageDraw.Draw(img)
    size = int(size)
    face = ImageFont.load_default(size=size) if font == "default" else ImageFont.truetype(font, size)
    x, y = (int(v) for v in at.split(","))
    lines = [l for l in lines.split("|") if l]
    boxes = []
    centre = None
    if lines:
        pitch = int(size * 1.6)
        measured = [draw.textbbox((x, y + i * pitch), l, font=face) for i, l in enumerate(lines)]
        pad = size // 2
        rect = [min(b[0] for b in measured) - pad, min(b[1] for b in measured) - pad,
                max(b[2] for b in measured) + pad, max(b[3] for b in measured) + pad]
        draw.rectangle(rect, fill=colour(board))
        centre = ((rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2)
        for i, line in enumerate(lines):
            draw.text((x, y + i * pitch), line, fill=colour(ink), font=face)
            b = measured[i]
            boxes.append({"text": line, "box": [b[0], b[1], b[2] - 1, b[3] - 1]})
    if float(rotate) != 0.0:
        img = img.rotate(float(rotate), resample=Image.BICUBIC, center=centre, fillcolor=FLOOR)
    if float(blur) > 0.0:
        img = img.filter(ImageFilter.GaussianBlur(float(blur)))
    if int(jpeg) > 0:
        img.save(out, format="JPEG", quality=int(jpeg))
    else:
        img.save(out, format="PNG")
    return {"image": out, "lines": boxes}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?")
    ap.add_argument("--batch")
    ap.add_argument("--lines", default="")
    ap.add_argument("--at", default="200,160")
    ap.add_argument("--size", type=int, default=44)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--font", default="default")
    ap.add_argument("--ink", default="0,0,0")
    ap.add_argument("--board", default="250,210,0")
    ap.add_argument("--rotate", type=float, default=0.0)
    ap.add_argument("--blur", type=float, default=0.0)
    ap.add_argument("--jpeg", type=int, default=0)
    args = ap.parse_args()
    if args.batch:
        with open(args.batch) as f:
            for spec in json.load(f):
                print(json.dumps(render(**spec)))
        return
    if not args.out:
        ap.error("OUT or --batch is required")
    options = vars(args)
    del options["batch"]
    print(json.dumps(render(**options)))


if __name__ == "__main__":
    main()
