"""A small rclpy probe meant to run inside one network namespace (``ip netns exec NS python
netns_probe.py``): it subscribes the driver's topics and prints JSON lines on stdout, stamped
with time.monotonic() (CLOCK_MONOTONIC is not namespaced: the test process compares them with
its own clock).

Lines ("ev" field):
  ready                   the node is up
  status  name, message, level, braked, brake   every ~/status message (/sim_driver/status and
                          /arm_controller/status, transient local)
  state   stamp, q, qd, effort    /joint_states, at most every --state-every s, and always the
                          first one after a silence longer than GAP s
  cmd     n, gap, stamp   every /joint_commands (n = messages so far; stamp = the command's
                          header stamp = that of the state it answers, the driver's wall clock)
  gap     topic, since    a topic silent for GAP s (emitted once per silence)
"""
import argparse
import json
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

GAP = 0.1
STATUS_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def out(**fields):
    fields["w"] = time.time()      # wall clock (CLOCK_REALTIME, shared too): compare with stamps
    sys.stdout.write(json.dumps(fields) + "\n")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--state-every", type=float, default=0.02)
    ap.add_argument("--no-commands", action="store_true")
    args = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("netns_probe")
    last = {"state": None, "cmd": None}
    printed = {"state": 0.0, "cmd": 0.0}
    silent = {"state": False, "cmd": False}
    count = {"cmd": 0}

    def on_status(msg):
        values = {kv.key: kv.value for kv in msg.values}
        out(ev="status", t=time.monotonic(), name=msg.name, level=int.from_bytes(msg.level, "little")
            if isinstance(msg.level, bytes) else int(msg.level), message=msg.message,
            braked=values.get("braked"), brake=values.get("brake"))

    def on_state(msg):
        now = time.monotonic()
        gap = now - last["state"] if last["state"] is not None else None
        last["state"], silent["state"] = now, False
        if gap is None or gap > GAP or now - printed["state"] >= args.state_every:
            printed["state"] = now
            out(ev="state", t=now, gap=gap, stamp=msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                q=list(msg.position), qd=list(msg.velocity), effort=list(msg.effort))

    def on_cmd(msg):
        now = time.monotonic()
        count["cmd"] += 1
        gap = now - last["cmd"] if last["cmd"] is not None else None
        last["cmd"], silent["cmd"] = now, False
        out(ev="cmd", t=now, gap=gap, n=count["cmd"],
            stamp=msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)

    def watchdog():
        now = time.monotonic()
        for topic in ("state", "cmd"):
            if last[topic] is not None and not silent[topic] and now - last[topic] > GAP:
                silent[topic] = True
                out(ev="gap", t=now, topic=topic, since=last[topic])

    node.create_subscription(DiagnosticStatus, "/sim_driver/status", on_status, STATUS_QOS)
    node.create_subscription(DiagnosticStatus, "/arm_controller/status", on_status, STATUS_QOS)
    node.create_subscription(JointState, "/joint_states", on_state, RELIABLE)
    if not args.no_commands:
        node.create_subscription(JointState, "/joint_commands", on_cmd, RELIABLE)
    node.create_timer(0.02, watchdog)
    out(ev="ready", t=time.monotonic())
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
