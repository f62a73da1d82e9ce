#!/usr/bin/env python3
"""Print the interaction (world states, actions, agents' context beliefs, outcomes) with rclpy.

  python3 launch_scripts/observe.py            # start it before the world, or pass -p observers:=1
                                               # to world_node and agent_node so they wait for it
Needs ROS 2 (rclpy) and the colcon-built interactive_inference_msgs package. Not runnable in this
repository's CI (no ROS 2 there): tests/peers/cyclone_peer.py `observe` is the tested stand-in.
"""
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from interactive_inference_msgs.msg import AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState

MOVES = {0: "-", 1: "up", 2: "down", 3: "left", 4: "right", 5: "wait"}


class Observer(Node):
    def __init__(self):
        super().__init__("interaction_observer")
        qos = QoSProfile(depth=100)
        latched = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(MazeLayout, "maze/layout", self.on_layout, latched)
        self.create_subscription(WorldState, "world/state", self.on_state, qos)
        self.create_subscription(AgentAction, "agents/action", self.on_action, qos)
        self.create_subscription(TrialOutcome, "world/outcome", self.on_outcome, qos)
        for seat in ("white", "grey"):
            self.create_subscription(AgentDiagnostics, f"agents/{seat}/diagnostics", self.on_diag, qos)

    def on_layout(self, m):
        print(f"maze {m.experiment}: red L{m.red_goal}, blue L{m.blue_goal}, agents {list(m.agent_names)} at {list(m.agent_starts)}")
        for row in m.rows:
            print("   " + row)

    def on_state(self, s):
        moves = ", ".join(MOVES.get(m, "?") for m in s.last_moves)
        print(f"run {s.run} trial {s.trial} step {s.step}: cells {list(s.cells)} after {moves}")

    def on_action(self, a):
        print(f"    {a.agent}: {MOVES.get(a.move, '?')} (expects partner {MOVES.get(a.predicted_other_move, '?')})")

    def on_diag(self, d):
        bb, br, rb, rr = d.context_belief
        print(f"    {d.agent} belief BB {bb:.2f} BR {br:.2f} RB {rb:.2f} RR {rr:.2f}  precision {d.precision:.3f}")

    def on_outcome(self, o):
        print(f"trial {o.trial}: {o.outcome} after {o.steps} steps {o.reason}".rstrip())


def main():
    rclpy.init()
    node = Observer()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
