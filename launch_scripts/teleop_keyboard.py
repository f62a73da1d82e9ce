#!/usr/bin/env python3
"""Drive one agent's seat from the keyboard with rclpy, while the other seat is an
active-inference agent node.

  # terminal 1 (world paced for a person, with a long step timeout):
  target/release/world_node --ros-args --params-file config/sim1_leaderless.yaml -p runs:=1 -p step_timeout:=120.0 -p out:=out/human
  # terminal 2 (the machine partner re-plans, since a person matches none of its plans):
  target/release/agent_node --ros-args --params-file config/sim1_leaderless.yaml -p runs:=1 -p seat:=grey -p partner:=external
  # terminal 3 (you, as the white agent):
  python3 launch_scripts/teleop_keyboard.py --seat white

Keys: w up, s down, a left, d right, space wait, q quit. Needs ROS 2 (rclpy) and the colcon-built
interactive_inference_msgs package (see README). Not runnable in this repository's CI, which has
no ROS 2: tests/peers/cyclone_peer.py `seat` is the tested stand-in with the same protocol.
"""
import argparse
import select
import sys
import termios
import tty

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile

from interactive_inference_msgs.msg import AgentAction, TrialOutcome, WorldState

KEYS = {"w": 1, "s": 2, "a": 3, "d": 4, " ": 5}
NAMES = {1: "up", 2: "down", 3: "left", 4: "right", 5: "wait"}


class Teleop(Node):
    def __init__(self, seat):
        super().__init__(f"{seat}_teleop")
        self.seat = seat
        self.index = 0 if seat == "white" else 1
        qos = QoSProfile(depth=10)
        self.pub = self.create_publisher(AgentAction, "agents/action", qos)
        self.create_subscription(WorldState, "world/state", self.on_state, qos)
        self.create_subscription(TrialOutcome, "world/outcome", self.on_outcome, qos)
        self.pending = None

    def on_state(self, s):
        self.pending = s
        print(f"\r\nrun {s.run} trial {s.trial} step {s.step}: you are at L{s.cells[self.index]}, "
              f"partner at L{s.cells[1 - self.index]}; move (w/a/s/d/space)? ", end="", flush=True)

    def on_outcome(self, o):
        print(f"\r\ntrial {o.trial}: {o.outcome} {o.reason}".rstrip(), flush=True)

    def send(self, move):
        s = self.pending
        if s is None:
            return
        msg = AgentAction(agent=self.seat, run=s.run, trial=s.trial, step=s.step, move=move, predicted_other_move=0)
        msg.stamp = self.get_clock().now().to_msg()
        self.pub.publish(msg)
        print(NAMES[move], end="", flush=True)
        self.pending = None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seat", choices=["white", "grey"], default="white")
    args = ap.parse_args()
    rclpy.init()
    node = Teleop(args.seat)
    old = termios.tcgetattr(sys.stdin)
    tty.setcbreak(sys.stdin.fileno())
    try:
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.05)
            if select.select([sys.stdin], [], [], 0)[0]:
                key = sys.stdin.read(1)
                if key == "q":
                    break
                if key in KEYS:
                    node.send(KEYS[key])
    finally:
        termios.tcsetattr(sys.stdin, termios.TCSADRAIN, old)
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
