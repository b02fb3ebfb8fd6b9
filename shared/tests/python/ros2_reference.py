#!/usr/bin/env python3
"""Independent ROS 2 reference for the lac-shared ROS 2 tests, built on rosbags (CDR and
RIHS01 type hashes, ROS 2 Jazzy type store) and eclipse-zenoh (zenoh-ext serialization).

Reads one JSON request on stdin and writes one JSON reply on stdout:

    {"hashes": ["sensor_msgs/msg/Image", ...],
     "serialize": [{"type": T, "value": {...}, "little_endian": true}, ...],
     "deserialize": [{"type": T, "hex": "00010000..."}, ...],
     "attachments": [{"sequence_number": 1, "source_timestamp": 2, "gid": [16 ints]}],
     "custom_hashes": [{"types": {T: msg text, ...}, "hash": T}]}
 -> {"hashes": {T: "RIHS01_..."}, "serialize": [hex, ...], "deserialize": [{...}, ...],
     "attachments": [hex, ...], "custom_hashes": ["RIHS01_...", ...]}

Message values are JSON objects with the ROS field names; arrays of numbers are lists.
"""

import json
import sys

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_JAZZY)

DTYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


def build(typename, value):
    """A rosbags message of `typename` from its JSON value."""
    _, fields = STORE.fielddefs[typename]
    args = {}
    for name, desc in fields:
        args[name] = build_field(desc, value[name])
    return STORE.types[typename](**args)


def build_field(desc, value):
    kind = desc[0]
    if kind == Nodetype.NAME:
        return build(desc[1], value)
    if kind == Nodetype.BASE:
        return value
    (elem_kind, elem), _count = desc[1]
    if elem_kind == Nodetype.NAME:
        return [build(elem, v) for v in value]
    if elem[0] == "string":
        return list(value)
    return np.array(value, dtype=DTYPES[elem[0]])


def to_json(msg):
    """The JSON value of a rosbags message (inverse of `build`)."""
    out = {}
    for name, desc in STORE.fielddefs[msg.__msgtype__][1]:
        out[name] = field_json(desc, getattr(msg, name))
    return out


def field_json(desc, value):
    kind = desc[0]
    if kind == Nodetype.NAME:
        return to_json(value)
    if kind == Nodetype.BASE:
        return value.item() if isinstance(value, np.generic) else value
    (elem_kind, elem), _count = desc[1]
    if elem_kind == Nodetype.NAME:
        return [to_json(v) for v in value]
    if elem[0] == "string":
        return list(value)
    return np.asarray(value).tolist()


def attachment(entry):
    from zenoh.ext import Int64, z_serialize

    gid = bytes(entry["gid"])
    payload = z_serialize((Int64(entry["sequence_number"]), Int64(entry["source_timestamp"]), gid))
    return payload.to_bytes().hex()


def custom_hash(entry):
    """The hash of a type from definitions given as .msg text, in a fresh Jazzy store."""
    from rosbags.typesys import get_types_from_msg

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name, text in entry["types"].items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store.hash_rihs01(entry["hash"])


def main():
    request = json.load(sys.stdin)
    reply = {
        "hashes": {t: STORE.hash_rihs01(t) for t in request.get("hashes", [])},
        "serialize": [
            bytes(
                STORE.serialize_cdr(
                    build(e["type"], e["value"]), e["type"], little_endian=e.get("little_endian", True)
                )
            ).hex()
            for e in request.get("serialize", [])
        ],
        "deserialize": [
            to_json(STORE.deserialize_cdr(bytes.fromhex(e["hex"]), e["type"]))
            for e in request.get("deserialize", [])
        ],
        "attachments": [attachment(e) for e in request.get("attachments", [])],
        "custom_hashes": [custom_hash(e) for e in request.get("custom_hashes", [])],
    }
    json.dump(reply, sys.stdout)


if __name__ == "__main__":
    main()
