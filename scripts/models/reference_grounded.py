#!/usr/bin/env python3
"""Reference implementation of lac-edge's `onnx-grounded` pipeline in numpy + Python
onnxruntime, written from the public Grounding DINO and SAM pre/post-processing, to
check the Rust pipeline number for number and to time the same models from Python.

Pipeline: Grounding DINO (resize shorter side to 800 / longer at most 1333, ImageNet
normalisation; caption "a . b ." tokenised with tokenizer.json; phrase-wise text
self-attention mask and position ids as `generate_masks_with_special_tokens_and_transfer_map`)
-> sigmoid scores, box threshold on the best token, label = the label whose tokens score
highest (kept above the text threshold) -> boxes to pixels -> class-agnostic NMS ->
EdgeSAM (longest side to 1024, SAM pixel normalisation, zero padding; box prompt as two
points labelled 2 and 3) -> best-scoring mask per box, upsampled 256 -> 1024, cropped,
resized to the frame, thresholded at 0 -> union per label.

Resizing is bilinear with half-pixel centres and edge clamping, computed in float32.

Usage: reference_grounded.py --models DIR --image FILE --labels "a,b" --out DIR
       [--box-threshold 0.4] [--text-threshold 0.8] [--nms 0.8] [--repeat N]
"""

import argparse
import json
import time
import tomllib
from pathlib import Path

import numpy as np
import onnxruntime as ort
from PIL import Image
from tokenizers import Tokenizer

GDINO_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
GDINO_STD = np.array([0.229, 0.224, 0.225], np.float32)
SAM_MEAN = np.array([123.675, 116.28, 103.53], np.float32)
SAM_STD = np.array([58.395, 57.12, 57.375], np.float32)


def axis_weights(n_in, n_out):
    """Source indices and float32 weights of a half-pixel bilinear resize along one axis."""
    src = (np.arange(n_out, dtype=np.float64) + 0.5) * (n_in / n_out) - 0.5
    src = np.clip(src, 0.0, n_in - 1)
    i0 = np.floor(src).astype(np.int64)
    i1 = np.minimum(i0 + 1, n_in - 1)
    frac = (src - i0).astype(np.float32)
    return i0, i1, frac


def resize_bilinear(a, out_h, out_w):
    """a: (H, W) or (H, W, C) float32 -> (out_h, out_w[, C]) float32."""
    a = a.astype(np.float32)
    h, w = a.shape[:2]
    y0, y1, fy = axis_weights(h, out_h)
    x0, x1, fx = axis_weights(w, out_w)
    if a.ndim == 3:
        fx = fx[None, :, None]
        fy = fy[:, None, None]
    else:
        fx = fx[None, :]
        fy = fy[:, None]
    one = np.float32(1.0)
    top = a[y0][:, x0] * (one - fx) + a[y0][:, x1] * fx
    bottom = a[y1][:, x0] * (one - fx) + a[y1][:, x1] * fx
    return (top * (one - fy) + bottom * fy).astype(np.float32)


def gdino_size(h, w, shorter, max_side):
    """torchvision-style resize of the shorter side, capping the longer side."""
    size = shorter
    lo, hi = float(min(h, w)), float(max(h, w))
    if hi / lo * size > max_side:
        size = int(round(max_side * lo / hi))
    if w < h:
        return int(size * h / w), size
    return size, int(size * w / h)


def gdino_image(rgb, shorter, max_side):
    h, w = rgb.shape[:2]
    oh, ow = gdino_size(h, w, shorter, max_side)
    resized = resize_bilinear(rgb.astype(np.float32), oh, ow)
    norm = (resized / np.float32(255.0) - GDINO_MEAN) / GDINO_STD
    return norm.transpose(2, 0, 1)[None].astype(np.float32)


def caption_of(labels):
    return " . ".join(l.strip().lower() for l in labels) + " ."


def text_inputs(tokenizer, labels, max_len):
    caption = caption_of(labels)
    enc = tokenizer.encode(caption)
    ids = list(enc.ids)[:max_len]
    offsets = list(enc.offsets)[:max_len]
    if len(enc.ids) > max_len:
        ids[-1] = tokenizer.token_to_id("[SEP]")
    n = len(ids)
    special = {tokenizer.token_to_id(t) for t in ["[CLS]", "[SEP]", ".", "?"]}
    # generate_masks_with_special_tokens_and_transfer_map, batch of one.
    attention = np.eye(n, dtype=bool)
    position = np.zeros(n, np.int64)
    previous = 0
    for col in [i for i, t in enumerate(ids) if t in special]:
        if col == 0 or col == n - 1:
            attention[col, col] = True
            position[col] = 0
        else:
            attention[previous + 1 : col + 1, previous + 1 : col + 1] = True
            position[previous + 1 : col + 1] = np.arange(0, col - previous)
        previous = col
    # Token span of each label (its characters in the caption).
    spans = []
    start = 0
    for label in labels:
        text = label.strip().lower()
        begin = caption.index(text, start)
        end = begin + len(text)
        start = end
        spans.append([t for t, (a, b) in enumerate(offsets) if ids[t] not in special and a >= begin and b <= end and b > a])
    return {
        "caption": caption,
        "input_ids": np.array([ids], np.int64),
        "attention_mask": np.ones((1, n), bool),
        "position_ids": position[None],
        "token_type_ids": np.zeros((1, n), np.int64),
        "text_token_mask": attention[None],
        "spans": spans,
    }


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x.astype(np.float64)))


def decode(logits, boxes, spans, n_tokens, width, height, box_thr, text_thr):
    probs = sigmoid(logits[0][:, :n_tokens])
    out = []
    for q in range(probs.shape[0]):
        score = probs[q].max()
        if not score > box_thr:
            continue
        label_scores = [probs[q, s].max() if s else 0.0 for s in spans]
        best = int(np.argmax(label_scores))
        if not label_scores[best] > text_thr:
            continue
        cx, cy, bw, bh = boxes[0][q].astype(np.float64)
        x0 = min(max((cx - bw / 2) * width, 0.0), width)
        y0 = min(max((cy - bh / 2) * height, 0.0), height)
        x1 = min(max((cx + bw / 2) * width, 0.0), width)
        y1 = min(max((cy + bh / 2) * height, 0.0), height)
        out.append({"query": q, "label": best, "score": float(score), "box": [x0, y0, x1, y1]})
    return out


def iou(a, b):
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def nms(dets, thr):
    order = sorted(range(len(dets)), key=lambda i: (-dets[i]["score"], i))
    keep = []
    for i in order:
        if all(iou(dets[i]["box"], dets[k]["box"]) <= thr for k in keep):
            keep.append(i)
    return [dets[i] for i in keep]


def sam_image(rgb, size):
    h, w = rgb.shape[:2]
    scale = size / max(h, w)
    nh, nw = int(h * scale + 0.5), int(w * scale + 0.5)
    resized = resize_bilinear(rgb.astype(np.float32), nh, nw)
    norm = (resized - SAM_MEAN) / SAM_STD
    padded = np.zeros((size, size, 3), np.float32)
    padded[:nh, :nw] = norm
    return padded.transpose(2, 0, 1)[None], (nh, nw)


def sam_mask(low_res, resized, size, height, width, threshold):
    up = resize_bilinear(low_res, size, size)[: resized[0], : resized[1]]
    full = resize_bilinear(up, height, width)
    return full > threshold


def session(path, threads):
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    return ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])


class Pipeline:
    def __init__(self, models, threads):
        manifest = tomllib.loads((models / "models.toml").read_text())
        g, s = manifest["grounding_dino"], manifest["edge_sam"]
        self.max_len = g.get("max_text_len", 256)
        self.shorter = g.get("shorter_side", 800)
        self.max_side = g.get("max_side", 1333)
        self.sam_size = s.get("image_size", 1024)
        self.tokenizer = Tokenizer.from_file(str(models / g.get("tokenizer", "tokenizer.json")))
        self.gdino = session(models / g["model"], threads)
        self.encoder = session(models / s["encoder"], threads)
        self.decoder = session(models / s["decoder"], threads)

    def run(self, rgb, labels, box_thr, text_thr, nms_thr):
        height, width = rgb.shape[:2]
        t0 = time.perf_counter()
        img = gdino_image(rgb, self.shorter, self.max_side)
        text = text_inputs(self.tokenizer, labels, self.max_len)
        feeds = {k: text[k] for k in ["input_ids", "attention_mask", "position_ids", "token_type_ids", "text_token_mask"]}
        feeds["img"] = img
        logits, boxes = self.gdino.run(["logits", "boxes"], feeds)
        n_tokens = text["input_ids"].shape[1]
        dets = nms(decode(logits, boxes, text["spans"], n_tokens, width, height, box_thr, text_thr), nms_thr)
        t1 = time.perf_counter()
        result = {"text": text, "img": img, "detections": dets, "box_masks": [], "choices": []}
        label_masks = np.zeros((len(labels), height, width), bool)
        conf = [0.0] * len(labels)
        if dets:
            sam_in, resized = sam_image(rgb, self.sam_size)
            result["sam_image"] = sam_in
            (emb,) = self.encoder.run(["image_embeddings"], {"image": sam_in})
            sx, sy = resized[1] / width, resized[0] / height
            for d in dets:
                x0, y0, x1, y1 = d["box"]
                coords = np.array([[[x0 * sx, y0 * sy], [x1 * sx, y1 * sy]]], np.float32)
                labels_in = np.array([[2.0, 3.0]], np.float32)
                scores, masks = self.decoder.run(
                    ["scores", "masks"],
                    {"image_embeddings": emb, "point_coords": coords, "point_labels": labels_in},
                )
                best = int(np.argmax(scores[0]))
                mask = sam_mask(masks[0, best], resized, self.sam_size, height, width, 0.0)
                result["box_masks"].append(mask)
                result["choices"].append(best)
                label_masks[d["label"]] |= mask
                conf[d["label"]] = max(conf[d["label"]], d["score"])
        t2 = time.perf_counter()
        result["label_masks"] = label_masks
        result["confidence"] = conf
        result["timings_ms"] = {"detector": (t1 - t0) * 1e3, "segmenter": (t2 - t1) * 1e3, "total": (t2 - t0) * 1e3}
        return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", type=Path, required=True)
    ap.add_argument("--image", type=Path, required=True)
    ap.add_argument("--labels", required=True)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--box-threshold", type=float, default=0.4)
    ap.add_argument("--text-threshold", type=float, default=0.8)
    ap.add_argument("--nms", type=float, default=0.8)
    ap.add_argument("--repeat", type=int, default=0, help="time N more runs after a warm-up")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()

    labels = [l.strip() for l in args.labels.split(",") if l.strip()]
    rgb = np.asarray(Image.open(args.image).convert("RGB"))
    pipe = Pipeline(args.models, args.threads)
    r = pipe.run(rgb, labels, args.box_threshold, args.text_threshold, args.nms)
    report = {
        "caption": r["text"]["caption"],
        "input_ids": r["text"]["input_ids"][0].tolist(),
        "position_ids": r["text"]["position_ids"][0].tolist(),
        "spans": r["text"]["spans"],
        "detections": r["detections"],
        "mask_choices": r["choices"],
        "labels": [
            {"label": labels[i], "confidence": r["confidence"][i], "area": int(r["label_masks"][i].sum())}
            for i in range(len(labels))
        ],
    }
    if args.repeat > 0:
        times = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            pipe.run(rgb, labels, args.box_threshold, args.text_threshold, args.nms)
            times.append((time.perf_counter() - t) * 1e3)
        report["ms_per_frame"] = {"mean": float(np.mean(times)), "min": float(np.min(times)), "runs": len(times)}
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        np.save(args.out / "gdino_img.npy", r["img"])
        np.save(args.out / "text_token_mask.npy", r["text"]["text_token_mask"][0].astype(np.uint8))
        if "sam_image" in r:
            np.save(args.out / "sam_image.npy", r["sam_image"])
        np.save(args.out / "label_masks.npy", r["label_masks"].astype(np.uint8))
        if r["box_masks"]:
            np.save(args.out / "box_masks.npy", np.stack(r["box_masks"]).astype(np.uint8))
        (args.out / "reference.json").write_text(json.dumps(report, indent=1))
    print(json.dumps({k: report[k] for k in report if k not in ("detections",)} | {"detections": len(report["detections"])}))


if __name__ == "__main__":
    main()
