"""Writes a genuine rosbag2 MCAP (ROS 2 Jazzy types, CDR) with rosbags from frames the
simulator rendered (`lac-sim render` folders: rgb.png, depth.png, frame.json).

    write_rosbag2.py BAG_DIR FRAME_DIR [FRAME_DIR ...]

Topics (the RealSense wrapper's names): /camera/color/image_raw (sensor_msgs/Image rgb8),
/camera/aligned_depth_to_color/image_raw (16UC1 millimetres), /camera/color/camera_info,
/tf (map -> odom identity, odom -> base_link) and /tf_static (base_link ->
camera_color_optical_frame). The base's TF samples are taken 13 ms before and 21 ms after
each frame's stamp on the straight line through consecutive frame poses, so a reader must
interpolate to recover the pose at the image stamp. Frames are 0.1 s apart from 100 s.
Prints JSON: the bag file, the stamps and the poses a reader must recover.
"""

import json
import math
import os
import sys

import numpy as np
from PIL import Image
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
Time = T["builtin_interfaces/msg/Time"]
Header = T["std_msgs/msg/Header"]
ImageMsg = T["sensor_msgs/msg/Image"]
CameraInfo = T["sensor_msgs/msg/CameraInfo"]
RegionOfInterest = T["sensor_msgs/msg/RegionOfInterest"]
TFMessage = T["tf2_msgs/msg/TFMessage"]
TransformStamped = T["geometry_msgs/msg/TransformStamped"]
Transform = T["geometry_msgs/msg/Transform"]
Vector3 = T["geometry_msgs/msg/Vector3"]
Quaternion = T["geometry_msgs/msg/Quaternion"]

START = 100.0
PERIOD = 0.1
OPTICAL = "camera_color_optical_frame"


def stamp(t):
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def ns(t):
    return int(round(t * 1e9))


def transform(parent, child, t, translation, rotation_wxyz):
    w, x, y, z = rotation_wxyz
    return TransformStamped(
        header=Header(stamp=stamp(t), frame_id=parent),
        child_frame_id=child,
        transform=Transform(
            translation=Vector3(x=translation[0], y=translation[1], z=translation[2]),
            rotation=Quaternion(x=x, y=y, z=z, w=w),
        ),
    )


def xyz(pose):
    t = pose["translation"]
    return [t["x"], t["y"], t["z"]]


def wxyz(pose):
    r = pose["rotation"]
    return [r["w"], r["x"], r["y"], r["z"]]


def planar(pose):
    """(x, y, z, yaw) of a frame.json pose {translation {x, y, z}, rotation {w, x, y, z}}."""
    t = xyz(pose)
    w, x, y, z = wxyz(pose)
    return t[0], t[1], t[2], math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def yaw_quaternion(yaw):
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def main():
    bag_dir = sys.argv[1]
    frame_dirs = sys.argv[2:]
    metas = []
    for d in frame_dirs:
        with open(os.path.join(d, "frame.json")) as f:
            metas.append(json.load(f))
    poses = [planar(m["base_in_world"]) for m in metas]
    stamps = [START + PERIOD * i for i in range(len(metas))]

    messages = []  # (log time s, topic, message)
    extrinsics = metas[0]["camera_to_base"]
    messages.append((START - 0.5, "/tf_static", TFMessage(transforms=[
        transform("base_link", OPTICAL, START - 0.5, xyz(extrinsics), wxyz(extrinsics)),
    ])))
    for i, (d, meta) in enumerate(zip(frame_dirs, metas)):
        t = stamps[i]
        # Base TF samples on the line through this frame's pose and its neighbour's.
        j = i + 1 if i + 1 < len(poses) else i - 1
        if j < 0:
            j = i
        dt = stamps[j] - t if j != i else 1.0
        velocity = [(poses[j][k] - poses[i][k]) / dt if j != i else 0.0 for k in range(4)]
        for offset in (-0.013, 0.021):
            p = [poses[i][k] + velocity[k] * offset for k in range(4)]
            ts = t + offset
            messages.append((ts, "/tf", TFMessage(transforms=[
                transform("map", "odom", ts, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
                transform("odom", "base_link", ts, p[:3], yaw_quaternion(p[3])),
            ])))
        rgb = np.asarray(Image.open(os.path.join(d, "rgb.png")).convert("RGB"), dtype=np.uint8)
        depth = np.asarray(Image.open(os.path.join(d, "depth.png")), dtype=np.uint16)
        h, w = rgb.shape[:2]
        header = Header(stamp=stamp(t), frame_id=OPTICAL)
        messages.append((t + 0.002, "/camera/color/image_raw", ImageMsg(
            header=header, height=h, width=w, encoding="rgb8", is_bigendian=0, step=w * 3,
            data=rgb.reshape(-1))))
        messages.append((t + 0.003, "/camera/aligned_depth_to_color/image_raw", ImageMsg(
            header=header, height=h, width=w, encoding="16UC1", is_bigendian=0, step=w * 2,
            data=np.frombuffer(depth.astype("<u2").tobytes(), dtype=np.uint8))))
        k = meta["intrinsics"]
        messages.append((t + 0.001, "/camera/color/camera_info", CameraInfo(
            header=header, height=h, width=w, distortion_model="plumb_bob",
            d=np.zeros(5), k=np.array([k["fx"], 0, k["cx"], 0, k["fy"], k["cy"], 0, 0, 1.0]),
            r=np.array([1.0, 0, 0, 0, 1, 0, 0, 0, 1]),
            p=np.array([k["fx"], 0, k["cx"], 0, 0, k["fy"], k["cy"], 0, 0, 0, 1, 0.0]),
            binning_x=0, binning_y=0,
            roi=RegionOfInterest(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))))
    messages.sort(key=lambda m: m[0])

    with Writer(bag_dir, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for topic, msgtype in [
            ("/tf_static", "tf2_msgs/msg/TFMessage"),
            ("/tf", "tf2_msgs/msg/TFMessage"),
            ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo"),
            ("/camera/color/image_raw", "sensor_msgs/msg/Image"),
            ("/camera/aligned_depth_to_color/image_raw", "sensor_msgs/msg/Image"),
        ]:
            connections[topic] = writer.add_connection(topic, msgtype, typestore=STORE)
        for t, topic, msg in messages:
            writer.write(connections[topic], ns(t), STORE.serialize_cdr(msg, msg.__msgtype__))

    files = [f for f in os.listdir(bag_dir) if f.endswith(".mcap")]
    print(json.dumps({
        "bag": os.path.join(bag_dir, files[0]),
        "stamps": stamps,
        "poses": [list(p) for p in poses],
        "camera_to_base": extrinsics,
        "messages": len(messages),
    }))


if __name__ == "__main__":
    main()
