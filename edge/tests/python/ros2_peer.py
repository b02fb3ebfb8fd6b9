#!/usr/bin/env python3
"""A ROS 2 robot on zenoh for the lac-edge ROS 2 tests, built only on PyPI packages:
eclipse-zenoh (the session, zenoh-ext serialization of rmw_zenoh attachments) and
rosbags (CDR encoding and decoding, RIHS01 type hashes from the Jazzy type store).

It connects to the edge, publishes a camera looking at a wall (colour rgb8, depth 16UC1
millimetres, camera info), the pose on /tf and /tf_static, one goal on /goal_pose and
one undecodable depth sample, and records what comes back on /lac/costmap, /lac/hazards,
/lac/path and /cmd_vel, decoded with rosbags. Under rmw_zenoh it also reads the edge's
liveliness tokens and the attachments of its samples, and publishes with attachments.
A `get` on the cost map's key afterwards plays a late joiner; under rmw_zenoh a second
late joiner is a zenoh-ext advanced subscriber with history, as rmw_zenoh_cpp declares
transient-local subscriptions, which must get the last cost map from the edge's cache.

    ros2_peer.py CONFIG.json  ->  one JSON report on stdout

CONFIG: {"connect": "tcp/127.0.0.1:PORT", "convention": "rmw_zenoh" | "bridge",
         "domain_id": 0, "namespace": "/", "frames": 30, "period_s": 0.1,
         "base": [x, y], "goal": [x, y], "camera_height": 0.5, "wall_x": 2.01,
         "width": 64, "height": 48}
"""

import json
import os
import sys
import threading
import time

import numpy as np
import zenoh
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types

IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
TF = "tf2_msgs/msg/TFMessage"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
GRID = "nav_msgs/msg/OccupancyGrid"
MARKERS = "visualization_msgs/msg/MarkerArray"
PATH = "nav_msgs/msg/Path"
TWIST = "geometry_msgs/msg/Twist"

INPUTS = {
    "/camera/color/image_raw": IMAGE,
    "/camera/aligned_depth_to_color/image_raw": IMAGE,
    "/camera/color/camera_info": CAMERA_INFO,
    "/tf": TF,
    "/tf_static": TF,
    "/goal_pose": POSE_STAMPED,
}
OUTPUTS = {"/lac/costmap": GRID, "/lac/hazards": MARKERS, "/lac/path": PATH, "/cmd_vel": TWIST}


def dds_name(typename):
    package, _, name = typename.split("/")
    return f"{package}::msg::dds_::{name}_"


def data_key(config, topic, typename):
    if config["convention"] == "bridge":
        ns = config["namespace"].strip("/")
        return f"{ns}/{topic.lstrip('/')}" if ns else topic.lstrip("/")
    return f"{config['domain_id']}/{topic.strip('/')}/{dds_name(typename)}/{STORE.hash_rihs01(typename)}"


def stamp(t):
    sec = int(np.floor(t))
    return T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9)))


def header(t, frame):
    return T["std_msgs/msg/Header"](stamp=stamp(t), frame_id=frame)


def seconds(time_msg):
    return time_msg.sec + time_msg.nanosec * 1e-9


def transform(t, parent, child, xyz, quat_xyzw):
    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    return T["geometry_msgs/msg/TransformStamped"](
        header=header(t, parent),
        child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=V3(x=xyz[0], y=xyz[1], z=xyz[2]),
            rotation=Q(x=quat_xyzw[0], y=quat_xyzw[1], z=quat_xyzw[2], w=quat_xyzw[3]),
        ),
    )


def scene(config):
    """Colour (rgb8) and depth (mm) of a floor and a wall `wall_x` ahead, as the Rust
    scene_frame draws it: focal 40 px per 64 px of width, principal point at the centre."""
    w, h = config["width"], config["height"]
    f = 40.0 * w / 64.0
    cx, cy = w / 2.0, h / 2.0
    cam_h, wall_x, wall_top = config["camera_height"], config["wall_x"], 1.2
    v = np.arange(h, dtype=np.float64)[:, None].repeat(w, axis=1)
    down = (v - cy) / f
    with np.errstate(divide="ignore"):
        floor = np.where(down > 0, cam_h / np.where(down > 0, down, 1), np.inf)
    wall_height = cam_h - down * wall_x
    depth = np.where(floor < wall_x, floor, np.where((wall_height >= 0) & (wall_height <= wall_top), wall_x, 0.0))
    depth_mm = np.round(depth * 1000.0).astype(np.uint16)
    rgb = np.zeros((h, w, 3), dtype=np.uint8)
    rgb[..., 0] = np.where(depth_mm > 0, 150, 200)
    rgb[..., 1] = 110
    rgb[..., 2] = 120
    k = [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0]
    return rgb, depth_mm, k


class Peer:
    def __init__(self, config):
        self.config = config
        zconf = zenoh.Config()
        zconf.insert_json5("mode", '"peer"')
        zconf.insert_json5("connect/endpoints", json.dumps([config["connect"]]))
        zconf.insert_json5("listen/endpoints", "[]")
        zconf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(zconf)
        self.gid = bytes(range(1, 17))
        self.seq = 0
        self.lock = threading.Lock()
        self.received = {topic: [] for topic in OUTPUTS}
        self.attachments = {topic: [] for topic in OUTPUTS}
        self.errors = []
        self.subscribers = []
        for topic, typename in OUTPUTS.items():
            key = data_key(config, topic, typename)
            self.subscribers.append(self.session.declare_subscriber(key, self.collector(topic, typename)))

    def collector(self, topic, typename):
        def on_sample(sample):
            at = time.monotonic()
            payload = bytes(sample.payload.to_bytes())
            try:
                msg = STORE.deserialize_cdr(payload, typename)
            except Exception as e:  # noqa: BLE001 - recorded, the test fails on it
                with self.lock:
                    self.errors.append(f"{topic}: {e}")
                return
            att = sample.attachment
            with self.lock:
                self.received[topic].append((at, msg))
                if att is not None:
                    self.attachments[topic].append(bytes(att.to_bytes()))
        return on_sample

    def put(self, topic, typename, msg):
        key = data_key(self.config, topic, typename)
        payload = bytes(STORE.serialize_cdr(msg, typename))
        self.put_raw(key, payload)

    def put_raw(self, key, payload):
        if self.config["convention"] == "rmw_zenoh":
            from zenoh.ext import Int64, z_serialize

            self.seq += 1
            att = z_serialize((Int64(self.seq), Int64(time.time_ns()), self.gid))
            self.session.put(key, payload, attachment=att)
        else:
            self.session.put(key, payload)

    def tokens(self):
        replies = self.session.liveliness().get("@ros2_lv/**", timeout=3.0)
        out = []
        for reply in replies:
            if reply.ok is not None:
                out.append(str(reply.ok.key_expr))
        return out


def parse_token(key):
    """An rmw_zenoh liveliness token (liveliness_utils.cpp) as a dict; names demangled."""
    parts = key.split("/")
    assert parts[0] == "@ros2_lv", key
    entry = {
        "domain_id": int(parts[1]),
        "zid": parts[2],
        "node_id": int(parts[3]),
        "entity_id": int(parts[4]),
        "kind": parts[5],
        "enclave": parts[6].replace("%", "/"),
        "namespace": parts[7].replace("%", "/"),
        "node_name": parts[8],
    }
    if entry["kind"] in ("MP", "MS"):
        entry.update(
            topic=parts[9].replace("%", "/"),
            type=parts[10],
            hash=parts[11],
            qos=parts[12],
        )
    return entry


def parse_attachment(raw):
    """rmw_zenoh's attachment: int64 sequence number, int64 source timestamp, 16-byte gid
    (zenoh-ext serialization)."""
    from zenoh.ext import Int64, z_deserialize

    seq, ts, gid = z_deserialize(tuple[Int64, Int64, bytes], zenoh.ZBytes(raw))
    return {"sequence_number": int(seq), "source_timestamp": int(ts), "gid_len": len(gid)}


def grid_json(at, msg):
    o = msg.info.origin
    data = np.asarray(msg.data, dtype=np.int8)
    return {
        "at": at,
        "stamp": seconds(msg.header.stamp),
        "frame_id": msg.header.frame_id,
        "width": int(msg.info.width),
        "height": int(msg.info.height),
        "resolution": float(msg.info.resolution),
        "origin": [o.position.x, o.position.y, o.position.z, o.orientation.x, o.orientation.y, o.orientation.z, o.orientation.w],
        "data_len": int(data.size),
        "data": data.tolist(),
    }


def late_history(peer, config):
    """Cost maps an advanced subscriber declared now gets from history alone (no frame is
    sent any more, so the edge publishes no new cost map)."""
    from zenoh.ext import HistoryConfig, declare_advanced_subscriber

    got = []

    def on_sample(sample):
        msg = STORE.deserialize_cdr(bytes(sample.payload.to_bytes()), GRID)
        got.append({"width": int(msg.info.width), "frame_id": msg.header.frame_id,
                    "stamp": seconds(msg.header.stamp)})

    sub = declare_advanced_subscriber(
        peer.session, data_key(config, "/lac/costmap", GRID), on_sample,
        history=HistoryConfig(detect_late_publishers=True, max_samples=1))
    time.sleep(2.0)
    sub.undeclare()
    return got


def main():
    config = json.load(open(sys.argv[1]))
    peer = Peer(config)
    report = {}
    # Let the routes to the edge's subscriptions settle.
    time.sleep(1.0)
    if config["convention"] == "rmw_zenoh":
        report["tokens"] = [parse_token(k) for k in peer.tokens()]
        report["expected_types"] = {
            t: {"type": dds_name(n), "hash": STORE.hash_rihs01(n)} for t, n in {**INPUTS, **OUTPUTS}.items()
        }
    rgb, depth_mm, k = scene(config)
    w, h = config["width"], config["height"]
    bx, by = config["base"]
    optical = (-0.5, 0.5, -0.5, 0.5)
    start = 100.0
    static = T[TF](transforms=[transform(start, "base_link", "camera_color_optical_frame", (0.0, 0.0, config["camera_height"]), optical)])
    peer.put("/tf_static", TF, static)
    sent = {}
    goal_sent = False
    for i in range(config["frames"]):
        t = start + 0.1 * i
        peer.put("/tf", TF, T[TF](transforms=[transform(t, "map", "base_link", (bx, by, 0.0), (0.0, 0.0, 0.0, 1.0))]))
        info = T[CAMERA_INFO](
            header=header(t, "camera_color_optical_frame"), height=h, width=w, distortion_model="plumb_bob",
            d=np.zeros(5), k=np.array(k), r=np.eye(3).flatten(), p=np.array([k[0], 0, k[2], 0, 0, k[4], k[5], 0, 0, 0, 1, 0], dtype=np.float64),
            binning_x=0, binning_y=0,
            roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
        )
        peer.put("/camera/color/camera_info", CAMERA_INFO, info)
        color = T[IMAGE](header=header(t, "camera_color_optical_frame"), height=h, width=w, encoding="rgb8",
                         is_bigendian=0, step=w * 3, data=rgb.reshape(-1))
        depth = T[IMAGE](header=header(t, "camera_color_optical_frame"), height=h, width=w, encoding="16UC1",
                         is_bigendian=0, step=w * 2, data=depth_mm.view(np.uint8).reshape(-1))
        peer.put("/camera/color/image_raw", IMAGE, color)
        sent[round(t, 6)] = time.monotonic()
        peer.put("/camera/aligned_depth_to_color/image_raw", IMAGE, depth)
        if i == 3:
            # A sample that is not CDR of an Image: the edge must count it and go on.
            peer.put_raw(data_key(config, "/camera/aligned_depth_to_color/image_raw", IMAGE), b"\x00\x01\x00\x00\xff\xff\xff\xff")
        if i == 5 and not goal_sent:
            gx, gy = config["goal"]
            goal = T[POSE_STAMPED](header=header(t, "map"), pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=gx, y=gy, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
            peer.put("/goal_pose", POSE_STAMPED, goal)
            goal_sent = True
        time.sleep(config["period_s"])
    time.sleep(1.5)
    with peer.lock:
        received = {k: list(v) for k, v in peer.received.items()}
        attachments = {k: list(v) for k, v in peer.attachments.items()}
        report["decode_errors"] = list(peer.errors)
    grids = received["/lac/costmap"]
    latencies = []
    for at, msg in grids:
        s = round(seconds(msg.header.stamp), 6)
        if s in sent:
            latencies.append((at - sent[s]) * 1e3)
    report["latency_ms"] = latencies
    report["costmaps"] = len(grids)
    report["costmap_last"] = grid_json(*grids[-1]) if grids else None
    markers = received["/lac/hazards"]
    report["marker_arrays"] = [
        {"frame_ids": [m.header.frame_id for m in msg.markers], "types": [int(m.type) for m in msg.markers],
         "actions": [int(m.action) for m in msg.markers], "texts": [m.text for m in msg.markers]}
        for _, msg in markers[-3:]
    ]
    report["marker_array_count"] = len(markers)
    paths = received["/lac/path"]
    report["paths"] = [
        {"frame_id": msg.header.frame_id, "poses": [[p.pose.position.x, p.pose.position.y] for p in msg.poses],
         "pose_frames": sorted({p.header.frame_id for p in msg.poses})}
        for _, msg in paths[-3:]
    ]
    report["path_count"] = len(paths)
    report["cmd_vel"] = [[m.linear.x, m.linear.y, m.linear.z, m.angular.x, m.angular.y, m.angular.z] for _, m in received["/cmd_vel"]]
    if config["convention"] == "rmw_zenoh":
        report["attachments"] = {k: [parse_attachment(a) for a in v[-5:]] for k, v in attachments.items()}
        report["attachment_counts"] = {k: len(v) for k, v in attachments.items()}
    else:
        report["attachment_counts"] = {k: len(v) for k, v in attachments.items()}
    # A late joiner asks for the latched cost map.
    late = []
    for reply in peer.session.get(data_key(config, "/lac/costmap", GRID), timeout=3.0):
        if reply.ok is not None:
            msg = STORE.deserialize_cdr(bytes(reply.ok.payload.to_bytes()), GRID)
            late.append({"width": int(msg.info.width), "height": int(msg.info.height), "frame_id": msg.header.frame_id})
    report["late_joiner"] = late
    if config["convention"] == "rmw_zenoh":
        report["late_history"] = late_history(peer, config)
        report["costmap_last_stamp"] = seconds(grids[-1][1].header.stamp) if grids else None
    for s in peer.subscribers:
        s.undeclare()
    peer.session.close()
    json.dump(report, sys.stdout)


if __name__ == "__main__":
    try:
        main()
        sys.stdout.flush()
    except BaseException:  # noqa: BLE001 - report and exit; zenoh threads must not keep us alive
        import traceback

        traceback.print_exc()
        sys.stderr.flush()
        os._exit(1)
    os._exit(0)
