"""Helpers of the bag tests: messages serialized with rosbags (an independent CDR writer), and
bags read back with rosbags' AnyReader (an independent reader of rosbag2 directories)."""
import dataclasses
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


# What a test subscriber of played messages uses: reliable, deep enough for a whole bag burst.
RELIABLE_DEPTH = 10000


def reliable_qos():
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE)


def same_cdr(sent, recorded):
    """Byte-identical but for the 0-3 zero bytes Fast DDS pads a serialized payload with to a
    multiple of 4 (rosbag2's writer stored it unpadded)."""
    return (len(sent) == len(recorded) or (len(sent) % 4 == 0 and 0 < len(sent) - len(recorded) < 4)) \
        and sent[:len(recorded)] == recorded and not any(sent[len(recorded):])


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


ROSBAG2_DATA = pathlib.Path(__file__).resolve().parent / "data" / "rosbag2"


def rosbag2_test_bags():
    """rosbag2's own Jazzy test bags (test/data/rosbag2/README.md): directories and single files."""
    return sorted([p for p in ROSBAG2_DATA.iterdir() if p.is_dir()] + list(ROSBAG2_DATA.glob("*.mcap")))


def _rosbags_types(schema_name, text):
    """rosbags' own parse of a channel's ros2msg schema; a service event's .srv text is split at
    its `---` into request and response, wrapped as rosidl wraps them (rosbags cannot read it)."""
    from rosbags.typesys import get_types_from_msg
    blocks = text.split("\n" + "=" * 80 + "\n")
    head, types = blocks[0], {}
    if head.startswith("=" * 80 + "\nSRV: "):
        head = head.split("\n", 2)[2]
    for block in blocks[1:]:
        kind_name, _, body = block.partition("\n")
        types.update(get_types_from_msg(body, kind_name.split(": ", 1)[1]))
    if "/srv/" in schema_name and schema_name.endswith("_Event"):
        package, name = schema_name.split("/")[0], schema_name.split("/")[-1][:-len("_Event")]
        request, _, response = head.partition("\n---\n") if "\n---\n" in head else head.partition("---\n")
        types.update(get_types_from_msg(request, f"{package}/msg/{name}_Request"))
        types.update(get_types_from_msg(response, f"{package}/msg/{name}_Response"))
        types.update(get_types_from_msg(
            f"service_msgs/msg/ServiceEventInfo info\n{package}/msg/{name}_Request[<=1] request\n"
            f"{package}/msg/{name}_Response[<=1] response\n", f"{package}/msg/{name}_Event"))
        return types, f"{package}/msg/{name}_Event"
    if schema_name.count("/") == 1:             # 'pkg/Type': rosbags files it under pkg/msg/Type
        schema_name = schema_name.replace("/", "/msg/")
    types.update(get_types_from_msg(head, schema_name))
    return types, schema_name


def read_mcap_files_with_rosbags(path):
    """{topic: [(log_time_ns, raw bytes, decoded or None)]} of every .mcap file of a bag, read by
    rosbags' own MCAP reader (file by file: it needs no metadata.yaml); decoded by rosbags from
    the channel's schema where the format is CDR."""
    from rosbags.rosbag2.storage_mcap import McapReader
    from rosbags.typesys import Stores, get_typestore
    path = pathlib.Path(path)
    files = [path] if path.is_file() else sorted(path.glob("*.mcap"))
    out = {}
    for file in files:
        reader = McapReader(file)
        reader.open()
        try:
            store = get_typestore(Stores.ROS2_JAZZY)
            names = {}
            for c in reader.connections:
                if c.ext.serialization_format == "cdr":
                    types, names[c.id] = _rosbags_types(c.msgtype, c.msgdef.data)
                    store.register({k: v for k, v in types.items() if k not in store.types})
            for c, stamp, raw in reader.messages(reader.connections):
                decoded = store.deserialize_cdr(bytes(raw), names[c.id]) if c.id in names else None
                out.setdefault(c.topic, []).append((stamp, bytes(raw), decoded))
        finally:
            reader.close()
    return out


def octets_alike(ours, theirs):
    """Equal, where a ROS `byte` (an octet: 255) that rosbags reads signed (-1) counts as equal."""
    if isinstance(ours, dict) and isinstance(theirs, dict):
        return ours.keys() == theirs.keys() and all(octets_alike(ours[k], theirs[k]) for k in ours)
    if isinstance(ours, list) and isinstance(theirs, list):
        return len(ours) == len(theirs) and all(octets_alike(a, b) for a, b in zip(ours, theirs, strict=True))
    if isinstance(ours, int) and isinstance(theirs, int) and not isinstance(ours, bool) and theirs < 0:
        return ours in (theirs, theirs + 256)
    return ours == theirs


def plain(value):
    """A decoded message (rosbags' dataclasses or mcap_ros2's classes) as nested dicts / lists."""
    if dataclasses.is_dataclass(value):   # rosbags lists constants and IDL's filler as fields
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if f.name not in ("__msgtype__", "structure_needs_at_least_one_member")
                and not f.name.isupper()}
    if hasattr(value, "__slots__") and not isinstance(value, (str, bytes, int, float)):
        return {k: plain(getattr(value, k)) for k in value.__slots__}
    if isinstance(value, (list, tuple, bytes)) or type(value).__name__ == "ndarray":
        return [plain(v) for v in value]
    if hasattr(value, "item"):
        return value.item()
    return value
