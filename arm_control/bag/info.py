"""`bag info` (what `ros2 bag info` prints) and `bag export` (chosen fields to CSV), no ROS.

Messages are decoded from each channel's own ros2msg schema (mcap_ros2), as a reader without
ROS installed would.
"""
import csv
import os
import re
import time

from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory

from arm_control.bag.metadata import BagError
from arm_control.bag.reader import BagReader


def _human_size(n):
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024.0


def _stamp(ns):
    s, rem = divmod(ns, 1_000_000_000)
    return f"{time.strftime('%b %d %Y %H:%M:%S', time.localtime(s))}.{rem:09d} ({s}.{rem:09d})"


def bag_info(path):
    """The facts of a bag as a dict (the --json output)."""
    with BagReader(path) as r:
        return {
            "path": path, "files": [f for f in r.files], "size_bytes": r.size_bytes(),
            "storage_id": "mcap", "ros_distro": "jazzy",
            "duration_s": (r.end_ns - r.start_ns) * 1e-9, "start_ns": r.start_ns, "end_ns": r.end_ns,
            "message_count": r.message_count,
            "compression": sorted(c or "none" for c in r.compression) or ["none"],
            "topics": [{"name": c.topic, "type": c.type, "count": c.message_count,
                        "serialization_format": c.message_encoding,
                        "type_description_hash": c.type_description_hash}
                       for c in sorted(r.channels.values(), key=lambda c: c.topic)],
        }


def format_info(info):
    """The text of `ros2 bag info` (Jazzy), plus the chunk compression MCAP used."""
    label = "{:<19}".format
    lines = [label("Files:") + ("\n" + " " * 19).join(os.path.basename(f) for f in info["files"]),
             label("Bag size:") + _human_size(info["size_bytes"]),
             label("Storage id:") + info["storage_id"],
             label("ROS Distro:") + info["ros_distro"],
             label("Duration:") + f"{info['duration_s']:.9f}s",
             label("Start:") + _stamp(info["start_ns"]),
             label("End:") + _stamp(info["end_ns"]),
             label("Messages:") + str(info["message_count"]),
             label("Compression:") + ", ".join(info["compression"]) + " (MCAP chunks)"]
    topics = [f"Topic: {t['name']} | Type: {t['type']} | Count: {t['count']} | "
              f"Serialization Format: {t['serialization_format']}" for t in info["topics"]]
    lines.append(label("Topic information:") + ("\n" + " " * 19).join(topics))
    lines += [label("Service:") + "0", label("Service information:")]
    return "\n".join(lines)


FIELD = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?)*$")


def field_value(msg, path):
    """msg.a.b[2] by the path 'a.b[2]'; BagError naming the path when a part does not exist."""
    value = msg
    for part in path.split("."):
        name, _, index = part.partition("[")
        if not hasattr(value, name):
            raise BagError(f"field {path!r}: no field {name!r} in this message")
        value = getattr(value, name)
        if index:
            i = int(index[:-1])
            if i >= len(value):
                raise BagError(f"field {path!r}: index {i} out of range ({len(value)} entries)")
            value = value[i]
    return value


def _columns(path, value):
    if isinstance(value, (list, tuple)):
        return [(f"{path}[{i}]", v) for i, v in enumerate(value)]
    if hasattr(value, "__slots__") or hasattr(value, "__dict__"):
        raise BagError(f"field {path!r} is a message, not a value: name one of its fields")
    return [(path, value)]


def export_csv(path, topic, fields, output):
    """Write time (s, log time) and the fields of every message on `topic` to `output`.

    A sequence field becomes one column per entry (its length taken from the first message).
    Returns the number of rows written."""
    for f in fields:
        if not FIELD.match(f):
            raise BagError(f"field {f!r} is not a path like 'position[0]' or 'header.stamp.sec'")
    with BagReader(path) as r:
        channel = r.channels.get(topic)
        if channel is None:
            raise BagError(f"{path}: no topic {topic!r} (topics: {', '.join(sorted(r.channels))})")
        decode = DecoderFactory().decoder_for(
            channel.message_encoding, Schema(id=1, name=channel.type, encoding=channel.schema_encoding,
                                             data=channel.schema_text))
        rows, header = 0, None
        with open(output, "w", newline="") as out:
            writer = csv.writer(out)
            for _, data, log_ns, _ in r.messages(topics=[topic]):
                msg = decode(data)
                cols = [c for f in fields for c in _columns(f, field_value(msg, f))]
                if header is None:
                    header = ["time"] + [name for name, _ in cols]
                    writer.writerow(header)
                writer.writerow([f"{log_ns * 1e-9:.9f}"] + [v for _, v in cols][:len(header) - 1])
                rows += 1
    return rows
