#!/usr/bin/env python3
"""Copies the PP-OCR text detection and recognition models shipped in the installed
`rapidocr-onnxruntime` wheel into OUT_DIR (the layout lac-edge's `text-signs` backend
reads: ch_PP-OCRv4_det_infer.onnx, ch_PP-OCRv4_rec_infer.onnx). Nothing is downloaded.

Usage: extract_ppocr.py OUT_DIR
"""

import json
import shutil
import sys
from pathlib import Path

import rapidocr_onnxruntime

MODELS = ["ch_PP-OCRv4_det_infer.onnx", "ch_PP-OCRv4_rec_infer.onnx"]


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "models/ppocr")
    out.mkdir(parents=True, exist_ok=True)
    src = Path(rapidocr_onnxruntime.__file__).parent / "models"
    for name in MODELS:
        target = out / name
        if not target.exists() or target.stat().st_size != (src / name).stat().st_size:
            shutil.copyfile(src / name, target)
    print(json.dumps({"dir": str(out), "files": MODELS}))


if __name__ == "__main__":
    main()
