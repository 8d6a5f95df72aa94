"""Helpers of the bag tests: messages serialized with rosbags (an independent CDR writer), and
bags read back with rosbags' AnyReader (an independent reader of rosbag2 directories)."""
import json
import pathlib
import signal

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

TRAFFIC = str(pathlib.Path(__file__).resolve().parent / "bag_traffic.py")
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
JOINT_STATE = "sensor_msgs/msg/JointState"


def joint_state_cdr(seq, n=6):
    T = TYPESTORE.types
    msg = T[JOINT_STATE](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=0, nanosec=seq),
                                        frame_id="base_link"),
        name=[f"joint_{i}" for i in range(1, n + 1)], position=np.arange(n, dtype=float) + seq,
        velocity=np.zeros(n), effort=np.zeros(n))
    return TYPESTORE.serialize_cdr(msg, JOINT_STATE)


def read_with_rosbags(path):
    """{topic: [(log_time_ns, decoded message, raw bytes), ...]} and the connections, by rosbags."""
    out = {}
    with AnyReader([pathlib.Path(path)]) as reader:
        connections = {c.topic: c for c in reader.connections}
        for conn, log_time, raw in reader.messages():
            decoded = reader.deserialize(raw, conn.msgtype)
            out.setdefault(conn.topic, []).append((log_time, decoded, bytes(raw)))
    return out, connections


def decode_each_channel_alone(mcap_path):
    """Decode every message with a fresh decoder built from its own channel's schema text only
    (no ROS, no type store): how Foxglove or a reader without ROS does it. Returns counts."""
    counts, decoders = {}, {}
    with open(mcap_path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.id not in decoders:    # a new factory per channel: nothing shared
                decoders[channel.id] = DecoderFactory().decoder_for(channel.message_encoding, schema)
            decoders[channel.id](message.data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def seqs(messages):
    """Sequence numbers bag_traffic.py put into header.stamp.nanosec (a Header's own stamp)."""
    return [(m.header.stamp if hasattr(m, "header") else m.stamp).nanosec for _, m, _ in messages]


def start_recorder(ros, output, **params):
    return ros.start("bag_recorder", {"output": str(output), "discovery_period": 0.2, **params})


def run_traffic(ros, tmp_path, duration, joint_rate=1000.0, topics=None, timeout=90.0, wait=30.0,
                full_report=False):
    """Start the traffic process (it waits for the recorder's subscriptions), wait for its end,
    return what it sent."""
    report = tmp_path / f"sent-{len(ros.processes)}.json"
    args = [TRAFFIC, "--duration", str(duration), "--joint-rate", str(joint_rate), "--wait", str(wait),
            "--report", str(report)] + (["--topics", ",".join(topics)] if topics else [])
    proc = ros.start("python", args=args)
    assert proc.popen.wait(timeout=timeout) == 0, proc.log()
    ros.processes.remove(proc)     # it ended as planned: the harness must not count it as died
    result = json.loads(report.read_text())
    return result if full_report else result["sent"]


def stop(proc, sig=signal.SIGINT, timeout=30.0):
    proc.popen.send_signal(sig)
    return proc.popen.wait(timeout=timeout)
