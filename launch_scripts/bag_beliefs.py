#!/usr/bin/env python3
"""Load an interaction bag with rosbags into pandas and plot both agents' beliefs per trial.

  .venv/bin/python launch_scripts/bag_beliefs.py out/sim2/bag beliefs.png

Works on any bag with the project's topics: one from `simulate --bag`, or one recorded from a
DDS run. The types come from msg/*.msg, so no ROS installation is needed. Prints the table it
plots: the mean trial-start belief in each joint-goal context, per agent and trial, over runs.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.typesys import Stores, get_typestore, get_types_from_msg  # noqa: E402

CONTEXTS = ["BB", "BR", "RB", "RR"]


def load(bag: Path) -> pd.DataFrame:
    msg_dir = Path(__file__).resolve().parent.parent / "msg"
    ts = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(msg_dir.glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"interactive_inference_msgs/msg/{f.stem}"))
    ts.register(types)
    rows = []
    with AnyReader([bag], default_typestore=ts) as reader:
        conns = [c for c in reader.connections if c.topic.endswith("/diagnostics")]
        for conn, t, raw in reader.messages(connections=conns):
            d = reader.deserialize(raw, conn.msgtype)
            if d.step != 1:
                continue  # the trial's prior is reported with every step; take it once
            row = {"agent": d.agent, "run": int(d.run), "trial": int(d.trial), "goal": d.goal, "time_ns": t}
            row.update({f"prior_{c}": float(v) for c, v in zip(CONTEXTS, d.trial_prior)})
            row.update({f"step1_{c}": float(v) for c, v in zip(CONTEXTS, d.context_belief)})
            rows.append(row)
    return pd.DataFrame(rows)


def main():
    bag, png = Path(sys.argv[1]), Path(sys.argv[2])
    df = load(bag)
    means = df.groupby(["agent", "trial"])[[f"prior_{c}" for c in CONTEXTS]].mean()
    print(means.round(3).to_string())
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    colours = {"BB": "tab:blue", "BR": "tab:purple", "RB": "tab:orange", "RR": "tab:red"}
    for ax, agent in zip(axes, ["white", "grey"]):
        m = means.loc[agent]
        for c in CONTEXTS:
            ax.plot(m.index, m[f"prior_{c}"], label=c, color=colours[c])
        ax.set_ylabel(f"{agent} belief")
        ax.set_ylim(0, 1)
        ax.legend(loc="right")
    axes[-1].set_xlabel("trial")
    fig.suptitle(f"Trial-start context beliefs ({df['run'].nunique()} runs) from {bag.name}")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
