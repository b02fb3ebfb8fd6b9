"""Serialises ROS 2 Jazzy messages with rosbags (CDR) for the frame assembler tests.

    write_ros2_messages.py  -> JSON on stdout: [{"topic", "type", "hex"}, ...] in order

A 4x3 bgr8 colour image with padded rows (step 16), a big-endian 32FC1 depth image at a
stamp 5 ms later, its CameraInfo, a static base_link -> camera transform, and odom ->
base_link at 10.0 s and 10.2 s (yaw 0 and 90 degrees about z, x from 0 to 2 m) with
map -> odom a fixed (1, 2, 0) shift; the images are stamped 10.05 s.
"""

import json
import math

import numpy as np
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def stamp(t):
    sec = int(math.floor(t))
    return T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9)))


def header(t, frame):
    return T["std_msgs/msg/Header"](stamp=stamp(t), frame_id=frame)


def tf(parent, child, t, xyz, wxyz):
    w, x, y, z = wxyz
    return T["geometry_msgs/msg/TransformStamped"](
        header=header(t, parent), child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)))


def main():
    out = []

    def add(topic, msg):
        out.append({"topic": topic, "type": msg.__msgtype__,
                    "hex": bytes(STORE.serialize_cdr(msg, msg.__msgtype__)).hex()})

    w, h, step = 4, 3, 16
    rows = []
    for y in range(h):
        row = []
        for x in range(w):
            row += [10 * x + y, 100 + x, 200 - y]  # b, g, r
        rows.append(row + [0xEE] * (step - 3 * w))
    colour = np.array(sum(rows, []), dtype=np.uint8)
    depth = np.array([0.5 + 0.25 * i for i in range(w * h)], dtype=">f4")
    depth[5] = np.nan
    cam = "camera_optical"
    add("/tf_static", T["tf2_msgs/msg/TFMessage"](transforms=[
        tf("base_link", cam, 0.0, [0.2, 0.0, 0.5], [0.5, -0.5, 0.5, -0.5])]))
    for t, x, yaw in [(10.0, 0.0, 0.0), (10.2, 2.0, math.pi / 2)]:
        add("/tf", T["tf2_msgs/msg/TFMessage"](transforms=[
            tf("map", "odom", t, [1.0, 2.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
            tf("odom", "base_link", t, [x, 0.0, 0.0], [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])]))
    add("/camera/color/image_raw", T["sensor_msgs/msg/Image"](
        header=header(10.05, cam), height=h, width=w, encoding="bgr8", is_bigendian=0,
        step=step, data=colour))
    add("/camera/aligned_depth_to_color/image_raw", T["sensor_msgs/msg/Image"](
        header=header(10.055, cam), height=h, width=w, encoding="32FC1", is_bigendian=1,
        step=4 * w, data=np.frombuffer(depth.tobytes(), dtype=np.uint8)))
    add("/camera/color/camera_info", T["sensor_msgs/msg/CameraInfo"](
        header=header(10.05, cam), height=h, width=w, distortion_model="plumb_bob",
        d=np.zeros(5), k=np.array([3.0, 0, 1.5, 0, 3.5, 1.0, 0, 0, 1]),
        r=np.eye(3).reshape(-1), p=np.zeros(12), binning_x=0, binning_y=0,
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0,
                                                 do_rectify=False)))
    print(json.dumps({"messages": out, "colour_rgb": [
        [row[3 * x + 2], row[3 * x + 1], row[3 * x]] for row in rows for x in range(w)],
        "depth": [None if np.isnan(v) else float(v) for v in depth]}))


if __name__ == "__main__":
    main()
