"""Serialise messages with the `rosbags` package from the .msg text of msg/.

Reads a JSON list of {"type": "interactive_inference_msgs/msg/X", "value": {...}} on stdin,
prints one hex string of CDR bytes (with the 4-byte header) per message. Used by
tests/interface.rs to check that the Rust types produce the same bytes.

With `--hashes TYPE...` after the msg directory: prints `TYPE RIHS01_...` per type, the hash
rosbags computes (Jazzy's standard types and the project's own).
"""
import json
import sys
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

BASE, NAME, ARRAY, SEQUENCE = 1, 2, 3, 4
DTYPES = {
    "bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8, "uint8": np.uint8,
    "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
    "int64": np.int64, "uint64": np.uint64, "float32": np.float32, "float64": np.float64,
}


def typestore(msg_dir):
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(Path(msg_dir).glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"interactive_inference_msgs/msg/{f.stem}"))
    ts.register(types)
    return ts


def convert(ts, node, value):
    kind, desc = node
    kind = int(kind)
    if kind == BASE:
        return value
    if kind == NAME:
        return build(ts, desc, value)
    (sub_kind, sub_desc), _length = desc
    if int(sub_kind) == BASE and sub_desc[0] in DTYPES:
        return np.array(value, dtype=DTYPES[sub_desc[0]])
    return [convert(ts, (sub_kind, sub_desc), v) for v in value]


def build(ts, name, value):
    _consts, fields = ts.fielddefs[name]
    return ts.types[name](**{f: convert(ts, node, value[f]) for f, node in fields})


def main():
    ts = typestore(sys.argv[1])
    if len(sys.argv) > 2 and sys.argv[2] == "--hashes":
        for name in sys.argv[3:]:
            print(name, ts.hash_rihs01(name))
        return
    for item in json.load(sys.stdin):
        msg = build(ts, item["type"], item["value"])
        print(bytes(ts.serialize_cdr(msg, item["type"])).hex())


if __name__ == "__main__":
    main()
