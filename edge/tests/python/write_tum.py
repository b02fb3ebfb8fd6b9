"""Writes a small TUM RGB-D sequence folder and the values a reader must recover from it.

    write_tum.py OUT_DIR

OUT_DIR receives rgb.txt, depth.txt, groundtruth.txt, rgb/*.png (8-bit RGB), depth/*.png
(16-bit, 5000 units per metre, 0 = no reading) and expected.json: the frames a reader must
yield, in order, with their stamps, raw pixel values and the ground-truth pose at the
colour stamp (position interpolated linearly, rotation about one fixed axis so that slerp
is the linear interpolation of the angle).
"""

import json
import math
import os
import sys

import numpy as np
from PIL import Image

WIDTH, HEIGHT = 8, 6
START = 1305031102.175304
AXIS = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)

# Ground truth every 0.05 s from START to START + 0.5 s.
GT_STAMPS = [float(f"{START + 0.05 * k:.6f}") for k in range(11)]
GT_POSITIONS = [np.array([math.cos(k), math.sin(k), 0.1 * k * k]) for k in range(11)]
GT_ANGLES = [0.3 * k - 0.04 * k * k for k in range(11)]


def quaternion(angle, flip):
    """(qx, qy, qz, qw) of a rotation by angle about AXIS; flip gives the same rotation as -q."""
    s = -1.0 if flip else 1.0
    v = AXIS * math.sin(angle / 2.0)
    return [s * v[0], s * v[1], s * v[2], s * math.cos(angle / 2.0)]


def pose_at(stamp):
    for k in range(len(GT_STAMPS) - 1):
        a, b = GT_STAMPS[k], GT_STAMPS[k + 1]
        if a <= stamp <= b:
            t = (stamp - a) / (b - a)
            position = (1 - t) * GT_POSITIONS[k] + t * GT_POSITIONS[k + 1]
            angle = (1 - t) * GT_ANGLES[k] + t * GT_ANGLES[k + 1]
            return list(position), quaternion(angle, False)
    return None


def colour_pixels(frame):
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH]
    rgb = np.stack([(xs * 31 + frame * 7) % 256, (ys * 41 + 3) % 256, (xs * ys + 50 * frame) % 256], axis=-1)
    return rgb.astype(np.uint8)


def depth_pixels(frame):
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH]
    depth = (1000 + 37 * xs + 101 * ys + 500 * frame).astype(np.uint16)
    depth[0, 0] = 0
    depth[HEIGHT - 1, WIDTH - 1] = 65535
    depth[2, 3 + frame % 3] = 0
    return depth


def main():
    out = sys.argv[1]
    os.makedirs(os.path.join(out, "rgb"), exist_ok=True)
    os.makedirs(os.path.join(out, "depth"), exist_ok=True)

    # Colour every ~1/30 s from 0.01 s before the ground truth to past its end; depth
    # slightly off each colour stamp, one colour image without depth, one stray depth image.
    colour_stamps = [START - 0.01 + k * 0.0333 for k in range(18)]
    depth_offsets = [0.004, -0.006, 0.011, -0.019, 0.0, 0.015, -0.002, None, 0.007, -0.013,
                     0.009, 0.001, -0.008, 0.018, 0.003, -0.004, 0.012, 0.005]
    depth_stamps = [c + d for c, d in zip(colour_stamps, depth_offsets) if d is not None]
    depth_stamps.append(colour_stamps[7] + 0.025)  # too far from any colour stamp

    colour_lines, depth_lines, expected = [], [], []
    colour_of = {}
    for k, stamp in enumerate(colour_stamps):
        name = f"rgb/{stamp:.6f}.png"
        Image.fromarray(colour_pixels(k), mode="RGB").save(os.path.join(out, name))
        colour_lines.append(f"{stamp:.6f} {name}")
        colour_of[k] = stamp
    for k, stamp in enumerate(depth_stamps):
        name = f"depth/{stamp:.6f}.png"
        Image.fromarray(depth_pixels(k)).save(os.path.join(out, name))
        depth_lines.append(f"{stamp:.6f} {name}")

    # Expected pairs, computed from the construction rather than by association.
    depth_index = 0
    unmatched = 0
    outside = 0
    for k, offset in enumerate(depth_offsets):
        if offset is None:
            unmatched += 1
            continue
        colour_stamp = float(f"{colour_stamps[k]:.6f}")
        depth_stamp = float(f"{depth_stamps[depth_index]:.6f}")
        frame_depth = depth_index
        depth_index += 1
        pose = pose_at(colour_stamp)
        if pose is None:
            outside += 1
            continue
        position, rotation = pose
        expected.append({
            "stamp": colour_stamp,
            "depth_stamp": depth_stamp,
            "rgb": colour_pixels(k).reshape(-1).tolist(),
            "depth_raw": depth_pixels(frame_depth).reshape(-1).tolist(),
            "position": position,
            "rotation_xyzw": rotation,
        })

    with open(os.path.join(out, "rgb.txt"), "w") as f:
        f.write("# color images\n# file: 'written by write_tum.py'\n# timestamp filename\n")
        f.write("\n".join(colour_lines) + "\n")
    with open(os.path.join(out, "depth.txt"), "w") as f:
        f.write("# depth maps\n# file: 'written by write_tum.py'\n# timestamp filename\n")
        f.write("\n".join(depth_lines) + "\n")
    with open(os.path.join(out, "groundtruth.txt"), "w") as f:
        f.write("# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n")
        for k, stamp in enumerate(GT_STAMPS):
            p = GT_POSITIONS[k]
            q = quaternion(GT_ANGLES[k], flip=k % 3 == 1)
            values = [p[0], p[1], p[2], *q]
            f.write(f"{stamp:.6f} " + " ".join(repr(float(v)) for v in values) + "\n")

    with open(os.path.join(out, "expected.json"), "w") as f:
        json.dump({"width": WIDTH, "height": HEIGHT, "frames": expected,
                   "unmatched_colour": unmatched, "outside_groundtruth": outside}, f)


if __name__ == "__main__":
    main()
