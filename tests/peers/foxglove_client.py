"""A Foxglove WebSocket protocol client for the live view test: it offers the protocol by
both its names (`foxglove.websocket.v1`, and `foxglove.sdk.v1` as the official SDK and
foxglove_bridge 3 call the same protocol), connects as the Foxglove app does, subscribes to every advertised channel, and decodes every
message with the channel's ros2msg schema (mcap-ros2-support's CDR decoder), until it has seen
--outcomes trial outcomes or --timeout seconds pass.

  foxglove_client.py ws://127.0.0.1:PORT --outcomes N [--timeout S]

Prints one JSON line: {"subprotocol": negotiated, "channels": {topic: {"schema": name, "encoding": e, "messages": n}},
"outcomes": [[run, trial, outcome, steps], ...], "context_beliefs": {agent: [last belief]}}.
"""
import argparse
import json
import struct
import sys
import time

import websocket
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory

MESSAGE_DATA = 0x01


def main():
    p = argparse.ArgumentParser()
    p.add_argument("url")
    p.add_argument("--outcomes", type=int, required=True)
    p.add_argument("--timeout", type=float, default=120)
    a = p.parse_args()
    end = time.time() + a.timeout
    while True:
        try:
            ws = websocket.create_connection(a.url, subprotocols=["foxglove.websocket.v1", "foxglove.sdk.v1"], timeout=5)
            break
        except OSError:
            if time.time() > end:
                raise
            time.sleep(0.2)
    subprotocol = ws.getsubprotocol()
    factory = DecoderFactory()
    channels, decoders, by_subscription = {}, {}, {}
    outcomes, beliefs, tail_until = [], {}, None
    ws.settimeout(1)
    while time.time() < end and (tail_until is None or time.time() < tail_until):
        try:
            frame = ws.recv()
        except websocket.WebSocketTimeoutException:
            continue
        if not frame:
            break  # the server closed the connection
        if isinstance(frame, str):
            op = json.loads(frame)
            if op.get("op") == "advertise":
                subscriptions = []
                for ch in op["channels"]:
                    sub = len(by_subscription) + len(subscriptions) + 1
                    schema = Schema(id=ch["id"], name=ch["schemaName"], encoding=ch["schemaEncoding"],
                                    data=ch["schema"].encode())
                    decoders[sub] = factory.decoder_for(ch["encoding"], schema)
                    by_subscription[sub] = ch["topic"]
                    channels[ch["topic"]] = {"schema": ch["schemaName"], "schema_encoding": ch["schemaEncoding"],
                                             "encoding": ch["encoding"], "messages": 0}
                    subscriptions.append({"id": sub, "channelId": ch["id"]})
                ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            continue
        if frame[0] != MESSAGE_DATA:
            continue
        sub, _stamp = struct.unpack_from("<IQ", frame, 1)
        message = decoders[sub](frame[13:])
        topic = by_subscription[sub]
        channels[topic]["messages"] += 1
        if topic.endswith("/outcome"):
            outcomes.append([message.run, message.trial, message.outcome, message.steps])
            if len(outcomes) >= a.outcomes and tail_until is None:
                # The latched topics come again every second: wait for one round.
                tail_until = time.time() + 1.5
        elif topic.endswith("/diagnostics"):
            beliefs[message.agent] = list(message.context_belief)
    ws.close()
    print(json.dumps({"subprotocol": subprotocol, "channels": channels, "outcomes": outcomes, "context_beliefs": beliefs}))


if __name__ == "__main__":
    sys.exit(main())
