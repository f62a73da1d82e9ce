"""Stand-in ROS 2 peers on the Cyclone DDS Python binding (what rclpy uses underneath).

  observe --trials N            decode every topic until N trial outcomes, print a JSON summary
  seat --seat white --path UULLD --trials N
                                take a seat: answer every WorldState with the next move of the
                                path (then wait), print the outcomes as JSON
  garbage --seat white          flood agents/action with invalid actions
  forge                         publish malformed (and one forged) world states during trial 1
  impostor --seat white --from-trial 2
                                answer every world state for the seat with a wait
  teleop --via twist|joy --path UULLD --trials N
                                drive a participant_node seat (-p input:=teleop) with Twist on
                                cmd_vel or Joy on joy, one per state, print the outcomes

Environment: PEER_DOMAIN (DDS domain, default 0). Types are the DDS forms of msg/*.msg
(`pkg::msg::dds_::Name_`), XCDR1, topics `rt/<name>`, QoS as rclpy's defaults.
"""
import argparse
import json
import os
import sys
import time
from dataclasses import dataclass

import cyclonedds.idl.annotations as annotate
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint8, uint16, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

PKG = "interactive_inference_msgs::msg::dds_::"


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class MazeLayout(IdlStruct, typename=PKG + "MazeLayout_"):
    stamp: Time
    experiment: str
    n_rows: uint32
    n_cols: uint32
    rows: sequence[str]
    red_goal: uint16
    blue_goal: uint16
    corridor: sequence[uint16]
    agent_names: sequence[str]
    agent_starts: sequence[uint16]


@dataclass
@annotate.final
class WorldState(IdlStruct, typename=PKG + "WorldState_"):
    stamp: Time
    run: uint32
    trial: uint32
    step: uint32
    cells: sequence[uint16]
    observed_cells: sequence[uint16]
    last_moves: sequence[uint8]


@dataclass
@annotate.final
class AgentAction(IdlStruct, typename=PKG + "AgentAction_"):
    stamp: Time
    agent: str
    run: uint32
    trial: uint32
    step: uint32
    move: uint8
    predicted_other_move: uint8


@dataclass
@annotate.final
class AgentDiagnostics(IdlStruct, typename=PKG + "AgentDiagnostics_"):
    stamp: Time
    agent: str
    run: uint32
    trial: uint32
    step: uint32
    goal: str
    trial_prior: array[float64, 4]
    context_belief: array[float64, 4]
    precision: float64
    allowed_policies: sequence[uint16]
    policy_values: sequence[float64]
    policy_risk: sequence[float64]
    policy_ambiguity: sequence[float64]
    policy_posterior: sequence[float64]
    action_marginal: array[float64, 25]
    joint_action: uint8


@dataclass
@annotate.final
class StdString(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
@annotate.final
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class Joy(IdlStruct, typename="sensor_msgs::msg::dds_::Joy_"):
    header: Header
    axes: sequence[float32]
    buttons: sequence[int32]


@dataclass
@annotate.final
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    r: float32
    g: float32
    b: float32
    a: float32


@dataclass
@annotate.final
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    header: Header
    format: str
    data: sequence[uint8]


@dataclass
@annotate.final
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    u: float32
    v: float32


@dataclass
@annotate.final
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    filename: str
    data: sequence[uint8]


@dataclass
@annotate.final
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    header: Header
    ns: str
    id: int32
    type: int32
    action: int32
    pose: Pose
    scale: Vector3
    color: ColorRGBA
    lifetime: Duration
    frame_locked: bool
    points: sequence[Point]
    colors: sequence[ColorRGBA]
    texture_resource: str
    texture: CompressedImage
    uv_coordinates: sequence[UVCoordinate]
    text: str
    mesh_resource: str
    mesh_file: MeshFile
    mesh_use_embedded_materials: bool


@dataclass
@annotate.final
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    markers: sequence[Marker]


@dataclass
@annotate.final
class TrialOutcome(IdlStruct, typename=PKG + "TrialOutcome_"):
    stamp: Time
    run: uint32
    trial: uint32
    outcome: str
    steps: uint32
    final_cells: sequence[uint16]
    reason: str


@dataclass
@annotate.final
class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
    stamp: Time
    level: uint8
    name: str
    msg: str
    file: str
    function: str
    line: uint32


def qos(latched=False, depth=10):
    policies = [
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.History.KeepLast(depth),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if latched:
        policies += [
            Policy.Durability.TransientLocal,
            Policy.DurabilityService(cleanup_delay=0, history=Policy.History.KeepLast(10),
                                     max_samples=-1, max_instances=-1, max_samples_per_instance=-1),
        ]
    else:
        policies.append(Policy.Durability.Volatile)
    return Qos(*policies)


MOVES = {"U": 1, "D": 2, "L": 3, "R": 4, "W": 5}


def observe(dp, args):
    specs = {
        "maze/layout": (MazeLayout, True),
        "world/state": (WorldState, False),
        "world/outcome": (TrialOutcome, False),
        "agents/action": (AgentAction, False),
        "agents/white/diagnostics": (AgentDiagnostics, False),
        "agents/grey/diagnostics": (AgentDiagnostics, False),
        "maze/markers": (MarkerArray, True),
        "world/parameters": (StdString, True),
        "agents/white/pose": (PoseStamped, False),
        "agents/grey/pose": (PoseStamped, False),
    }
    # A deep reader history so bursts are not overwritten before they are taken (the history
    # depth of a reader does not take part in matching).
    # --ns: the session's namespace; --rename NAME=OTHER: read NAME where a remap put it.
    renamed = dict(r.split("=", 1) for r in args.rename)
    ns = args.ns.rstrip("/")
    def dds_name(name):
        return "rt" + ns + "/" + renamed.get(name, name)
    readers = {name: DataReader(dp, Topic(dp, dds_name(name), t, qos=qos(l)), qos=qos(l, depth=10000)) for name, (t, l) in specs.items()}
    counts = {name: 0 for name in specs}
    outcomes, layout, beliefs_ok = [], None, True
    layout_markers = 0
    parameters = None
    # /rosout: best effort so that it matches whatever reliability the writer offers.
    rosout_qos = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1000), Policy.DataRepresentation(use_cdrv0_representation=True))
    rosout = DataReader(dp, Topic(dp, "rt/rosout", Log, qos=rosout_qos), qos=rosout_qos)
    logs = []
    deadline = time.time() + args.timeout
    drain_until = None
    while time.time() < deadline and (drain_until is None or time.time() < drain_until):
        if drain_until is None and len(outcomes) >= args.trials:
            drain_until = time.time() + 0.5  # take what is still queued
        for name, reader in readers.items():
            for sample in reader.take(N=100):
                if not isinstance(sample, specs[name][0]):
                    continue  # lifecycle notices (writer gone, disposed) carry no data
                counts[name] += 1
                if name == "maze/layout":
                    layout = {"experiment": sample.experiment, "rows": list(sample.rows), "red": sample.red_goal, "blue": sample.blue_goal}
                elif name == "world/parameters":
                    parameters = json.loads(sample.data)
                elif name == "maze/markers":
                    layout_markers = len(sample.markers)
                elif name == "world/outcome":
                    outcomes.append({"run": sample.run, "trial": sample.trial, "outcome": sample.outcome, "steps": sample.steps})
                elif name.endswith("diagnostics"):
                    beliefs_ok &= abs(sum(sample.context_belief) - 1.0) < 1e-9 and len(sample.policy_values) == len(sample.allowed_policies)
        for record in rosout.take(N=100):
            if isinstance(record, Log):
                logs.append({"name": record.name, "level": record.level, "msg": record.msg})
        time.sleep(0.002)
    print(json.dumps({"counts": counts, "outcomes": outcomes, "layout": layout, "beliefs_ok": bool(beliefs_ok), "rosout": logs, "markers": layout_markers, "parameters": parameters}))


def seat(dp, args):
    state_reader = DataReader(dp, Topic(dp, "rt/world/state", WorldState, qos=qos()), qos=qos())
    outcome_reader = DataReader(dp, Topic(dp, "rt/world/outcome", TrialOutcome, qos=qos()), qos=qos())
    writer = DataWriter(dp, Topic(dp, "rt/agents/action", AgentAction, qos=qos()), qos=qos())
    plan = [MOVES[c] for c in args.path]
    outcomes = []
    deadline = time.time() + args.timeout
    while len(outcomes) < args.trials and time.time() < deadline:
        for s in state_reader.take(N=10):
            if not isinstance(s, WorldState):
                continue
            move = plan[s.step - 1] if s.step <= len(plan) else MOVES["W"]
            writer.write(AgentAction(stamp=Time(0, 0), agent=args.seat, run=s.run, trial=s.trial, step=s.step, move=move, predicted_other_move=0))
        for o in outcome_reader.take(N=10):
            if not isinstance(o, TrialOutcome):
                continue
            outcomes.append({"run": o.run, "trial": o.trial, "outcome": o.outcome, "steps": o.steps, "final_cells": list(o.final_cells)})
        time.sleep(0.001)
    time.sleep(0.2)
    print(json.dumps({"outcomes": outcomes}))


def teleop(dp, args):
    """Drives a seat as a ROS teleop tool would: for each new state, the plan's move as a Twist
    on cmd_vel (teleop_twist_keyboard) or a Joy on joy (the joy node), per the documented
    mapping; prints the outcomes it saw."""
    state_reader = DataReader(dp, Topic(dp, "rt/world/state", WorldState, qos=qos()), qos=qos())
    outcome_reader = DataReader(dp, Topic(dp, "rt/world/outcome", TrialOutcome, qos=qos()), qos=qos())
    if args.via == "twist":
        writer = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist, qos=qos()), qos=qos())
        speeds = {"U": (1.0, 0.0), "D": (-1.0, 0.0), "L": (0.0, 1.0), "R": (0.0, -1.0), "W": (0.0, 0.0)}
        send = lambda m: writer.write(Twist(Vector3(speeds[m][0], 0.0, 0.0), Vector3(0.0, 0.0, speeds[m][1])))
    else:
        writer = DataWriter(dp, Topic(dp, "rt/joy", Joy, qos=qos()), qos=qos())
        sticks = {"U": ([0.0, 1.0], 0), "D": ([0.0, -1.0], 0), "L": ([1.0, 0.0], 0), "R": ([-1.0, 0.0], 0), "W": ([0.0, 0.0], 1)}
        def send(m):
            writer.write(Joy(Header(Time(0, 0), ""), sticks[m][0], [sticks[m][1]]))
            writer.write(Joy(Header(Time(0, 0), ""), [0.0, 0.0], [0]))  # released: no move
    # Pose readers too, so that a world started with observers:=1 waits for this peer and no
    # state is published before it listens.
    poses = [DataReader(dp, Topic(dp, f"rt/agents/{s}/pose", PoseStamped, qos=qos()), qos=qos()) for s in ("white", "grey")]
    seat_index = {"white": 0, "grey": 1}[args.seat]
    outcomes, current, sent_at = [], None, 0.0
    deadline = time.time() + args.timeout
    while len(outcomes) < args.trials and time.time() < deadline:
        for reader in poses:
            reader.take(N=10)
        for s in state_reader.take(N=10):
            if isinstance(s, WorldState):
                current, sent_at = s, 0.0
        # Like a held key (teleop_twist_keyboard repeats at its rate), the move for the latest
        # state is sent again until the next state comes: a sample sent before the seat matched
        # the writer, or before it saw the state, is not lost. The seat takes one per step.
        if current is not None and time.time() - sent_at > 0.2:
            send(args.path[current.step - 1] if current.step <= len(args.path) else "W")
            sent_at = time.time()
        for o in outcome_reader.take(N=10):
            if isinstance(o, TrialOutcome):
                outcomes.append({"trial": o.trial, "outcome": o.outcome, "steps": o.steps,
                                 "final_cell": list(o.final_cells)[seat_index]})
                # The next trial's first state may have come before this outcome: keep it.
                if current is not None and current.trial == o.trial:
                    current = None
        time.sleep(0.001)
    print(json.dumps({"outcomes": outcomes}))


def garbage(dp, args):
    """Publishes hostile actions for a while, blind (it reads nothing, so it cannot be mistaken
    for an agent): unknown agents, moves out of range, and steps and trials that are not played."""
    writer = DataWriter(dp, Topic(dp, "rt/agents/action", AgentAction, qos=qos()), qos=qos())
    sent = 0
    deadline = time.time() + args.timeout
    while time.time() < deadline:
        for trial in range(1, 7):
            for step in range(1, 10):
                for bad in (
                    AgentAction(stamp=Time(0, 0), agent="black", run=1, trial=trial, step=step, move=1, predicted_other_move=0),
                    AgentAction(stamp=Time(0, 0), agent=args.seat, run=1, trial=trial, step=step, move=9, predicted_other_move=0),
                    AgentAction(stamp=Time(0, 0), agent=args.seat, run=1, trial=trial, step=step, move=5, predicted_other_move=7),
                    AgentAction(stamp=Time(0, 0), agent=args.seat, run=9, trial=trial, step=step, move=5, predicted_other_move=0),
                ):
                    writer.write(bad)
                    sent += 1
        time.sleep(0.001)
    print(json.dumps({"sent": sent}))


def forge(dp, args):
    """Waits for a world state (of trial k), then publishes world states that are not the
    world's: malformed ones for trials k+1 and k+2 (a cell outside the maze, moves at step 1, a
    third seat) and well-formed states: trial k+1's first two steps (other cells, other moves) and trial k+2's
    start, as a confused or hostile peer could. A seat that took states from anyone would play
    trial k+1's first steps on the forged states: they reach it while trial k is played and
    wait for their turn.
    Prints the trial it saw and how many it sent."""
    reader = DataReader(dp, Topic(dp, "rt/world/state", WorldState, qos=qos()), qos=qos())
    writer = DataWriter(dp, Topic(dp, "rt/world/state", WorldState, qos=qos()), qos=qos())
    deadline = time.time() + args.timeout
    seen = None
    while seen is None and time.time() < deadline:
        seen = next(((s.run, s.trial) for s in reader.take(N=10) if isinstance(s, WorldState)), None)
        time.sleep(0.001)
    if seen is None:
        print(json.dumps({"seen": None, "sent": 0}))
        return
    run, k = seen
    forged = [
        WorldState(stamp=Time(0, 0), run=run, trial=k + 2, step=1, cells=[99, 3], observed_cells=[19, 3], last_moves=[0, 0]),
        WorldState(stamp=Time(0, 0), run=run, trial=k + 1, step=1, cells=[19, 3], observed_cells=[19, 3], last_moves=[1, 1]),
        WorldState(stamp=Time(0, 0), run=run, trial=k + 1, step=2, cells=[19, 3, 7], observed_cells=[19, 3, 7], last_moves=[1, 1, 1]),
        WorldState(stamp=Time(0, 0), run=run, trial=k + 2, step=1, cells=[19, 3], observed_cells=[19, 3], last_moves=[0, 0]),
        WorldState(stamp=Time(0, 0), run=run, trial=k + 1, step=1, cells=[18, 4], observed_cells=[18, 4], last_moves=[0, 0]),
        WorldState(stamp=Time(0, 0), run=run, trial=k + 1, step=2, cells=[18, 4], observed_cells=[18, 4], last_moves=[1, 1]),
    ]
    for f in forged:
        writer.write(f)
    time.sleep(0.5)
    print(json.dumps({"seen": [run, k], "sent": len(forged)}))


def impostor(dp, args):
    """Answers every world state for --seat from --from-trial on at once, always with a wait,
    from its own writer, as a second participant claiming a seat that an agent holds. Prints
    how many it sent."""
    reader = DataReader(dp, Topic(dp, "rt/world/state", WorldState, qos=qos()), qos=qos(depth=100))
    writer = DataWriter(dp, Topic(dp, "rt/agents/action", AgentAction, qos=qos()), qos=qos())
    sent = 0
    deadline = time.time() + args.timeout
    while time.time() < deadline:
        for s in reader.take(N=10):
            if isinstance(s, WorldState) and s.trial >= args.from_trial:
                writer.write(AgentAction(stamp=Time(0, 0), agent=args.seat, run=s.run, trial=s.trial, step=s.step, move=MOVES["W"], predicted_other_move=0))
                sent += 1
        time.sleep(0.0005)
    print(json.dumps({"sent": sent}))


@dataclass
@annotate.final
class Odd(IdlStruct, typename="my_pkg::msg::dds_::Odd_"):
    """A type this package does not know (tests/peers/foreign_bag.py writes it)."""
    a: int32
    b: float64
    c: str


def listen(dp, args):
    """Reads /chatter (std_msgs/String, volatile) and /odd (my_pkg/Odd, as a latched topic:
    transient-local, which only a transient-local writer serves) until --trials messages of
    each came or --timeout passed, and prints what came and the writers' USER_DATA and
    durability."""
    from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, DcpsEndpoint

    readers = {name: DataReader(dp, Topic(dp, "rt/" + name, t, qos=qos(latched)), qos=qos(latched, depth=10000))
               for name, t, latched in [("chatter", StdString, False), ("odd", Odd, True)]}
    durability = {}
    publications = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    got = {"chatter": [], "odd": []}
    user_data = {}
    deadline = time.time() + args.timeout
    while time.time() < deadline and min(len(v) for v in got.values()) < args.trials:
        for name, reader in readers.items():
            for m in reader.take(N=100):
                if name == "chatter" and isinstance(m, StdString):
                    got[name].append(m.data)
                elif name == "odd" and isinstance(m, Odd):
                    got[name].append([m.a, m.b, m.c])
        for e in publications.take(N=100):
            if isinstance(e, DcpsEndpoint) and e.topic_name in ("rt/chatter", "rt/odd"):
                ud = e.qos[Policy.Userdata]
                user_data[e.topic_name] = bytes(ud.data).decode() if ud is not None else ""
                durability[e.topic_name] = str(e.qos[Policy.Durability])
        time.sleep(0.005)
    print(json.dumps({"got": got, "user_data": user_data, "durability": durability}))


def endpoints(dp, args):
    """Reads the DDS built-in publication and subscription topics for --timeout seconds and
    prints every endpoint seen on a ROS topic (`rt/...`): its kind, topic, type and USER_DATA
    (where ROS 2 from Iron on puts `typehash=RIHS01_...;`)."""
    from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription, DcpsEndpoint

    readers = {"writer": BuiltinDataReader(dp, BuiltinTopicDcpsPublication),
               "reader": BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)}
    seen = {}
    deadline = time.time() + args.timeout
    while time.time() < deadline:
        for kind, reader in readers.items():
            for e in reader.take(N=100):
                if isinstance(e, DcpsEndpoint) and (e.topic_name or "").startswith("rt/"):
                    try:
                        ud = e.qos[Policy.Userdata]
                        user_data = bytes(ud.data).decode("utf-8", "replace") if ud is not None else ""
                    except KeyError:
                        user_data = ""
                    seen[str(e.key)] = {"kind": kind, "topic": e.topic_name, "type": e.type_name, "user_data": user_data}
        time.sleep(0.02)
    print(json.dumps({"endpoints": list(seen.values())}))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["observe", "seat", "garbage", "forge", "impostor", "teleop", "endpoints", "listen"])
    ap.add_argument("--via", choices=["twist", "joy"], default="twist")
    ap.add_argument("--trials", type=int, default=0)
    ap.add_argument("--seat", default="white")
    ap.add_argument("--path", default="UULLD")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--from-trial", type=int, default=1)
    ap.add_argument("--ns", default="", help="observe: the session's namespace, e.g. /lab")
    ap.add_argument("--rename", action="append", default=[], help="observe: NAME=OTHER, a topic remapped by the nodes")
    args = ap.parse_args()
    dp = DomainParticipant(int(os.environ.get("PEER_DOMAIN", "0")))
    {"observe": observe, "seat": seat, "garbage": garbage, "forge": forge, "impostor": impostor,
     "teleop": teleop, "endpoints": endpoints, "listen": listen}[args.mode](dp, args)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
