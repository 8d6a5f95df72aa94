"""The issue's figures on real processes: realtime effort, at rest then a small goal.

    python test/stability_measure.py PANDA --suite --busy 3 [--hold 20] [--goal 0.2]
        [--driver publish_rate=25] [--controller computed_torque.kv=[60.0]]

Prints one JSON line: overspeed trips, max |qd| (rad/s), drift (rad) and the longest state
interval (s) at rest, then the goal's code, trips and final error, with the load average.
--suite starts every node (arm_bringup); --busy N runs N busy-looping processes beside it.
(arm_controller passes each state's latency to the law's schedule itself.)
ROS_DOMAIN_ID: $ARM_TEST_DOMAIN_ID (default 33).
"""
import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

import numpy as np  # noqa: E402
import stability_rig  # noqa: E402
from ros_harness import RosGraph  # noqa: E402
from stability_rig import BusyProcesses, RealtimeRig, load_average, load_model  # noqa: E402


def parameters(items):
    out = {}
    for item in items or []:
        key, value = item.split("=", 1)
        try:
            value = json.loads(value)
        except ValueError:
            pass
        out[key] = value
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("robot", choices=("PANDA", "PANDA_FINGER", "UR5", "UR5_THIRD_PARTY", "KINOVA"))
    ap.add_argument("--suite", action="store_true")
    ap.add_argument("--busy", type=int, default=0)
    ap.add_argument("--hold", type=float, default=20.0, help="s at rest (driver time)")
    ap.add_argument("--goal", type=float, default=0.2, help="rad on joints 2 and 4 in 1 s (0: none)")
    ap.add_argument("--driver", nargs="*")
    ap.add_argument("--controller", nargs="*")
    a = ap.parse_args()
    path, tip_link = getattr(stability_rig, a.robot)
    ros = RosGraph(int(os.environ.get("ARM_TEST_DOMAIN_ID", "33")), tempfile.mkdtemp(prefix="stability"))
    out = {"robot": a.robot, "suite": a.suite, "busy": a.busy}
    try:
        with BusyProcesses(a.busy):
            rig = RealtimeRig(ros, path, tip_link, parameters(a.driver), parameters(a.controller),
                              suite=a.suite)
            out["load_start"] = round(load_average(), 2)
            out.update({k: v for k, v in rig.hold_figures(a.hold).items() if k != "states"})
            if a.goal:
                model = load_model(a.robot)
                offset = np.zeros(model.n)
                offset[[1, 3]] = a.goal, -a.goal
                code, message, trips, error = rig.small_goal(model.joint_names, offset, 1.0)
                out.update(goal_code=code, goal_message=message, goal_trips=trips, goal_error=error)
            out["load_end"] = round(load_average(), 2)
    finally:
        ros.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
