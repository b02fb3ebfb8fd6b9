"""Reads an MCAP file with the independent Python `mcap` reader and decodes one message of
every CDR channel with `rosbags`, using only the ros2msg schema text the file embeds.
Prints one JSON object: channels (topic, schema, encodings, count), the summary's
statistics, metadata, attachments and the decoded fields the Rust test checks."""

import json
import sys

from mcap.reader import make_reader
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

SEPARATOR = "=" * 80


def register_schema(store, name, text):
    """Registers the root type and every `MSG:` dependency of a ros2msg schema."""
    parts = [p.strip("\n") for p in text.split(SEPARATOR + "\n")]
    types = {}
    types.update(get_types_from_msg(parts[0], name))
    for part in parts[1:]:
        head, _, body = part.partition("\n")
        assert head.startswith("MSG: "), head
        dep = head[5:].strip()
        pkg, typ = dep.split("/")[0], dep.split("/")[-1]
        types.update(get_types_from_msg(body, f"{pkg}/msg/{typ}"))
    store.register(types)


def fields(topic, msg):
    if topic.endswith("/compressed"):
        return {"format": msg.format, "bytes": len(msg.data), "jpeg_soi": bytes(msg.data[:2]).hex()}
    name = type(msg).__name__
    if "OccupancyGrid" in name:
        return {"width": msg.info.width, "height": msg.info.height,
                "resolution": float(msg.info.resolution), "cells": len(msg.data),
                "frame_id": msg.header.frame_id, "max": int(max(msg.data)), "min": int(min(msg.data))}
    if name.endswith("Image"):
        return {"encoding": msg.encoding, "width": msg.width, "height": msg.height,
                "step": msg.step, "bytes": len(msg.data)}
    if "CameraInfo" in name:
        return {"k": [float(v) for v in msg.k], "width": msg.width, "height": msg.height}
    if "TFMessage" in name:
        return {"frames": [[t.header.frame_id, t.child_frame_id] for t in msg.transforms]}
    if "Twist" in name:
        return {"linear_x": msg.linear.x, "angular_z": msg.angular.z}
    if name.endswith("Path"):
        return {"poses": len(msg.poses), "frame_id": msg.header.frame_id}
    if "MarkerArray" in name:
        return {"markers": len(msg.markers), "texts": [m.text for m in msg.markers if m.text]}
    if "PoseStamped" in name:
        return {"x": msg.pose.position.x, "y": msg.pose.position.y}
    if name.endswith("String"):
        return {"json": json.loads(msg.data)}
    return {"type": name}


def main(path):
    store = get_typestore(Stores.EMPTY)
    out = {"channels": {}, "summary_counts": {}, "metadata": {}, "attachments": [], "decoded": {},
           "decoded_counts": {}}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for cid, n in summary.statistics.channel_message_counts.items():
            out["summary_counts"][summary.channels[cid].topic] = n
        out["chunks"] = len(summary.chunk_indexes)
        out["compression"] = sorted({c.compression for c in summary.chunk_indexes})
        for m in reader.iter_metadata():
            out["metadata"][m.name] = dict(m.metadata)
        for a in reader.iter_attachments():
            out["attachments"].append({"name": a.name, "media_type": a.media_type, "bytes": len(a.data)})
        registered = set()
        for schema, channel, message in reader.iter_messages():
            c = out["channels"].setdefault(channel.topic, {
                "schema": schema.name if schema else None,
                "schema_encoding": schema.encoding if schema else None,
                "message_encoding": channel.message_encoding, "count": 0})
            c["count"] += 1
            if channel.message_encoding != "cdr":
                continue
            if schema.name not in registered:
                register_schema(store, schema.name, schema.data.decode())
                registered.add(schema.name)
            msg = store.deserialize_cdr(message.data, schema.name)
            out["decoded_counts"][channel.topic] = out["decoded_counts"].get(channel.topic, 0) + 1
            if channel.topic not in out["decoded"]:
                out["decoded"][channel.topic] = fields(channel.topic, msg)
            elif channel.topic in ("/lac/hazards", "/lac/hazard_reports"):
                # Keep the richest: the last marker array, the first real report.
                f2 = fields(channel.topic, msg)
                if channel.topic == "/lac/hazards" and f2["texts"]:
                    out["decoded"][channel.topic] = f2
                if channel.topic == "/lac/hazard_reports" and f2["json"].get("status") == "received" \
                        and out["decoded"][channel.topic]["json"].get("status") != "received":
                    out["decoded"][channel.topic] = f2
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
