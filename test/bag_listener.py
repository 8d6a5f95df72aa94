"""A raw reliable subscriber in a process of its own, for types built by `arm-bag types` (the
test process must not load them: other tests expect them missing). Run as:

    python test/bag_listener.py --prefix DIR --type pkg/msg/Type --topic /t --count N --out got.json

It writes {"ready": true} to OUT once its subscription has matched a publisher, then, after N
messages (or --timeout s), the hex of every message received, and exits 0 (1 on a timeout).
"""
import argparse
import json
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy

from arm_control.bag.type_build import use_prefix
from arm_control.ros.bag_qos import message_class


def main():
    p = argparse.ArgumentParser()
    for name in ("--prefix", "--type", "--topic", "--out"):
        p.add_argument(name, required=True)
    p.add_argument("--count", type=int, required=True)
    p.add_argument("--timeout", type=float, default=120.0)
    args = p.parse_args()
    assert use_prefix(args.prefix), f"no types built into {args.prefix}"
    rclpy.init()
    node = rclpy.create_node("bag_listener")
    got = []
    sub = node.create_subscription(message_class(args.type), args.topic, got.append,
                                   QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE), raw=True)
    deadline = time.monotonic() + args.timeout
    while sub.get_publisher_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    with open(args.out, "w") as f:
        json.dump({"ready": True}, f)
    while len(got) < args.count and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    with open(args.out, "w") as f:
        json.dump({"ready": True, "messages": [bytes(m).hex() for m in got]}, f)
    node.destroy_node()
    rclpy.try_shutdown()
    raise SystemExit(0 if len(got) >= args.count else 1)


if __name__ == "__main__":
    main()
