"""Read a bag directory with two independent readers and print what each decoded, as JSON.

  read_bag.py BAG_DIR MSG_DIR

rosbags: the bag directory with the types registered from msg/*.msg.
mcap + mcap-ros2-support: the .mcap file, decoding with the ros2msg schemas stored in it.
"""
import json
import sys
from pathlib import Path

from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore, get_types_from_msg


def summarize(topic, msg, out):
    out["counts"][topic] = out["counts"].get(topic, 0) + 1
    if topic == "/world/outcome":
        out["outcomes"].append([int(msg.run), int(msg.trial), msg.outcome, int(msg.steps), [int(x) for x in msg.final_cells]])
    elif topic == "/world/state":
        out["states"].append([int(msg.run), int(msg.trial), int(msg.step), [int(x) for x in msg.cells], [int(x) for x in msg.last_moves]])
    elif topic.endswith("/diagnostics") and msg.step == 1:
        out["first_steps"].append([msg.agent, int(msg.run), int(msg.trial), msg.goal, [float(x) for x in msg.trial_prior],
                                   [float(x) for x in msg.context_belief], [int(x) for x in msg.allowed_policies],
                                   [float(x) for x in msg.policy_values], float(msg.precision)])
    elif topic.endswith("/pose"):
        out["poses"].append([topic.split("/")[-2], float(msg.pose.position.x), float(msg.pose.position.y)])
    elif topic == "/maze/markers":
        out["markers"] = [[m.ns, int(m.id), int(m.type), m.text, len(m.points)] for m in msg.markers]
    elif topic == "/world/parameters":
        p = json.loads(msg.data)
        out["parameters"] = {"seed": p["seed"], "runs": p["runs"], "experiment": p["config"]["experiment"]}
    elif topic == "/maze/layout":
        out["layout"] = {"experiment": msg.experiment, "rows": list(msg.rows), "red": int(msg.red_goal)}


def empty():
    return {"counts": {}, "outcomes": [], "states": [], "first_steps": [], "layout": None, "poses": [], "markers": None,
            "parameters": None}


def with_rosbags(bag, msg_dir):
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(Path(msg_dir).glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"interactive_inference_msgs/msg/{f.stem}"))
    ts.register(types)
    out = empty()
    with AnyReader([Path(bag)], default_typestore=ts) as reader:
        for conn, _t, raw in reader.messages():
            summarize(conn.topic, reader.deserialize(raw, conn.msgtype), out)
    return out


def with_mcap(bag, stream=False):
    """stream=True reads sequentially, which also works on a file without its summary and
    footer (a killed recorder's)."""
    out = empty()
    mcap_file = next(Path(bag).glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        if not stream:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _schema, channel, _message, msg in reader.iter_decoded_messages():
                summarize(channel.topic, msg, out)
            return out
        factory, schemas, channels, decoders = DecoderFactory(), {}, {}, {}
        try:
            for rec in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    ch = channels[rec.channel_id]
                    if ch.id not in decoders:
                        decoders[ch.id] = factory.decoder_for(ch.message_encoding, schemas[ch.schema_id])
                    summarize(ch.topic, decoders[ch.id](rec.data), out)
        except EndOfFile:
            out["truncated"] = True  # a killed writer's last, partial record
    return out


def with_mcap_in_time_order(bag):
    """The summary's chunk indexes, read in log-time order (what a player does), and what the
    file says about itself: chunks, message indexes, the rosbag2 metadata record."""
    out = empty()
    mcap_file = next(Path(bag).glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        last = 0
        for _schema, channel, message, msg in reader.iter_decoded_messages(log_time_order=True):
            if message.log_time < last:
                raise ValueError(f"log time went back: {message.log_time} after {last}")
            last = message.log_time
            summarize(channel.topic, msg, out)
        summary = reader.get_summary()
        out["chunks"] = summary.statistics.chunk_count
        out["chunk_indexes"] = len(summary.chunk_indexes)
        out["indexed_channels"] = sorted({c for ci in summary.chunk_indexes for c in ci.message_index_offsets})
        out["metadata"] = {m.name: m.metadata for m in reader.iter_metadata()}
    return out


def guarded(read, *args):
    try:
        return read(*args)
    except Exception as e:
        return {"error": f"{type(e).__name__}: {e}"}


def main():
    bag, msg_dir = sys.argv[1], sys.argv[2]
    print(json.dumps({
        "rosbags": guarded(with_rosbags, bag, msg_dir),
        "mcap": guarded(with_mcap, bag),
        "mcap_stream": guarded(with_mcap, bag, True),
        "mcap_time_order": guarded(with_mcap_in_time_order, bag),
    }))


if __name__ == "__main__":
    main()
