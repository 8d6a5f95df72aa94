"""Test and benchmark traffic for the bag recorder: suite topics at set rates, every message
numbered, the counts written to a JSON file at the end. Run as its own process:

    python test/bag_traffic.py --duration 3 --report sent.json [--joint-rate 1000] [--scale 1]

Each message carries its sequence number (header.stamp.sec = 0, nanosec = seq, or the data of
a String), so a reader can check count, order and duplicates. /robot_description is published
once, reliable + transient local (a late recorder must still get it), before the timed part.
"""
import argparse
import json
import struct
import time

import rclpy
from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped, WrenchStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Header, String

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# /flood: 0.5 s of history at 20 kHz, so retransmissions after a stall still find the sample
RELIABLE_DEEP = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
JOINTS = [f"joint_{i}" for i in range(1, 7)]


def joint_state(seq):
    m = JointState(name=JOINTS, position=[0.001 * seq + i for i in range(6)], velocity=[0.0] * 6,
                   effort=[0.0] * 6)
    m.header.stamp.nanosec = seq
    return m


def stamped(cls):
    def make(seq):
        m = cls()
        m.header.stamp.nanosec = seq
        m.header.frame_id = "base_link"
        return m
    return make


def flood_cdr(seq):
    """std_msgs/Header with stamp.nanosec = seq, serialized by hand (20 bytes of CDR): the
    cheapest publish rclpy has, so the publisher is not what limits a throughput test."""
    return b"\x00\x01\x00\x00" + struct.pack("<iII", 0, seq, 1) + b"\x00\x00\x00\x00"


# topic: (type, factory, rate relative to the joint rate, QoS)
TOPICS = {
    "/flood": (Header, flood_cdr, 1.0, RELIABLE_DEEP),
    "/joint_states": (JointState, joint_state, 1.0, RELIABLE),
    "/ft_sensor/wrench": (WrenchStamped, stamped(WrenchStamped), 0.5, RELIABLE),
    "/joint_commands": (JointState, joint_state, 0.25, RELIABLE),
    "/tool_pose": (PoseStamped, stamped(PoseStamped), 0.1, RELIABLE),
    "/tool_twist": (TwistStamped, stamped(TwistStamped), 0.1, BEST_EFFORT),
    "/link_poses": (PoseArray, stamped(PoseArray), 0.05, RELIABLE),
}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--duration", type=float, default=3.0, help="s of timed traffic")
    p.add_argument("--joint-rate", type=float, default=1000.0, help="Hz of /joint_states")
    p.add_argument("--topics", default=",".join(t for t in TOPICS if t != "/flood"),
                   help="comma-separated subset (/flood: small messages at the joint rate)")
    p.add_argument("--wait", type=float, default=0.0, help="s to wait for a subscriber per topic")
    p.add_argument("--report", required=True, help="JSON file for the counts sent")
    p.add_argument("--times", action="store_true",
                   help="also report each message's publish time (ns since the epoch) per topic")
    a = p.parse_args()
    rclpy.init()
    node = rclpy.create_node("bag_traffic")
    latched = node.create_publisher(String, "/robot_description", LATCHED)
    latched.publish(String(data="<robot name='test'/>"))
    chosen = [t for t in a.topics.split(",") if t]
    pubs = {t: node.create_publisher(TOPICS[t][0], t, TOPICS[t][3]) for t in chosen}
    deadline = time.monotonic() + a.wait
    while a.wait and time.monotonic() < deadline and any(
            p.get_subscription_count() == 0 for p in pubs.values()):
        time.sleep(0.05)
    sent = {t: 0 for t in chosen}
    sent_at = {t: [] for t in chosen}
    # A message of topic t is due when its share of the joint rate reaches the next integer.
    # Every tick due by now is published in one go, then the loop sleeps: the rate holds even
    # when a tick is shorter than a sleep (20 kHz), and a stall is caught up, not skipped.
    start = time.monotonic()
    tick = 0
    total_ticks = int(a.duration * a.joint_rate)
    while tick < total_ticks:
        due_ticks = min(total_ticks, int((time.monotonic() - start) * a.joint_rate) + 1)
        while tick < due_ticks:
            for t in chosen:
                share = TOPICS[t][2]
                if int((tick + 1) * share) > int(tick * share):
                    pubs[t].publish(TOPICS[t][1](sent[t]))
                    sent[t] += 1
                    if a.times:
                        sent_at[t].append(time.time_ns())
            tick += 1
        time.sleep(max(0.0005, start + tick / a.joint_rate - time.monotonic()))
    elapsed = time.monotonic() - start
    sent["/robot_description"] = 1
    time.sleep(1.0)     # reliable delivery of the tail before the writers go away
    with open(a.report, "w") as f:
        json.dump({"sent": sent, "elapsed_s": elapsed, **({"sent_at": sent_at} if a.times else {})}, f)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
