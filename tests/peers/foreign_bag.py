"""Write a bare MCAP file as another ROS 2 tool would: no metadata.yaml, no experiment, a
standard type (std_msgs/msg/String on /chatter) and a type this package does not know
(my_pkg/msg/Odd on /odd), each message little-endian CDR as rmw writes it, each channel with
the QoS its publishers offered (/odd latched).

  foreign_bag.py OUT.mcap COUNT
"""
import struct
import sys

from mcap.writer import Writer


def cdr_string(text):
    data = text.encode() + b"\0"
    return struct.pack("<I", len(data)) + data


def profile(history, depth, reliability, durability):
    infinite = "\n    sec: 9223372036\n    nsec: 854775807"
    return (f"- history: {history}\n  depth: {depth}\n  reliability: {reliability}\n  durability: {durability}\n"
            f"  deadline:{infinite}\n  lifespan:{infinite}\n  liveliness: 1\n"
            f"  liveliness_lease_duration:{infinite}\n  avoid_ros_namespace_conventions: false")


def main():
    out, count = sys.argv[1], int(sys.argv[2])
    header = b"\x00\x01\x00\x00"
    with open(out, "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="foreign_bag.py")
        string = w.register_schema("std_msgs/msg/String", "ros2msg", b"string data\n")
        odd = w.register_schema("my_pkg/msg/Odd", "ros2msg", b"int32 a\nfloat64 b\nstring c\n")
        # The QoS its publishers offered, as rosbag2 records it in the channel metadata: a
        # volatile /chatter in Jazzy's policy names, a latched /odd in Humble's rmw numbers.
        chatter_id = w.register_channel("/chatter", "cdr", string,
                                        metadata={"offered_qos_profiles": profile("keep_last", 10, "reliable", "volatile")})
        odd_id = w.register_channel("/odd", "cdr", odd, metadata={"offered_qos_profiles": profile(1, 1, 1, 1)})
        t0 = 1_700_000_000_000_000_000
        for i in range(count):
            t = t0 + i * 10_000_000
            w.add_message(chatter_id, t, header + cdr_string(f"hello {i}"), t)
            # int32 at 0, float64 aligned to 8, then the string.
            odd_payload = struct.pack("<i4xd", i, i / 4) + cdr_string(f"odd {i}")
            w.add_message(odd_id, t + 1, header + odd_payload, t + 1)
        w.finish()


if __name__ == "__main__":
    main()
