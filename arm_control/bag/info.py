"""`bag info` (what `ros2 bag info` prints) and `bag export` (chosen fields to CSV), no ROS.

The facts come from the bag's metadata as rosbag2 reads it: metadata.yaml, else the
``rosbag2`` metadata record of the single .mcap, else the MCAP summaries. Service event
topics (``.../_service_event``, ``pkg/srv/Type_Event``) are listed as services, apart from the
topics, as rosbag2_py's format_bag_metadata.cpp (Jazzy) does. Messages are decoded from each
channel's own schema (arm_control.bag.decoding), as a reader without ROS installed would.
"""
import csv
import os
import re
import time

import yaml

from arm_control.bag.decoding import decoder
from arm_control.bag.metadata import METADATA_FILE, BagError, read_metadata_file
from arm_control.bag.reader import BagReader

SERVICE_EVENT_TOPIC = "/_service_event"


def is_service_event_topic(name, type_name):
    """rosbag2_cpp::is_service_event_topic."""
    return (len(name) > len(SERVICE_EVENT_TOPIC) and name.endswith(SERVICE_EVENT_TOPIC)
            and "/srv/" in type_name and type_name.endswith("_Event") and len(type_name) > len("_Event"))


def _human_size(n):
    """rosbag2's format_file_size: B without decimals, then one decimal."""
    units = ("B", "KiB", "MiB", "GiB", "TiB")
    index = 0
    size = float(n)
    while size >= 1024 and index < 4:
        size /= 1024
        index += 1
    return f"{size:.0f} {units[index]}" if index == 0 else f"{size:.1f} {units[index]}"


def _seconds(ns):
    s, rem = divmod(ns, 1_000_000_000)
    return f"{s}.{rem:09d}"


def _stamp(ns):
    """'%b %e %Y %H:%M:%S.nnnnnnnnn (s.nnnnnnnnn)' in local time, as format_time_point."""
    s = ns // 1_000_000_000
    t = time.localtime(s)
    return f"{time.strftime('%b', t)} {t.tm_mday:2d} {t.tm_year} {time.strftime('%H:%M:%S', t)}." \
           f"{ns % 1_000_000_000:09d} ({_seconds(ns)})"


def _recorded_metadata(path, reader):
    """The bag's metadata.yaml map; for a file without one, what rosbag2's MCAP storage reports:
    times and counts from the summary, the distro from the file's rosbag2 record."""
    if os.path.isdir(path) and os.path.exists(os.path.join(path, METADATA_FILE)):
        return read_metadata_file(path)
    try:
        record = yaml.safe_load(reader.rosbag2_record() or "{}")
    except yaml.YAMLError:
        record = None
    return {"ros_distro": record.get("ros_distro", "")} if isinstance(record, dict) else {}


def bag_info(path):
    """The facts of a bag as a dict (the --json output)."""
    with BagReader(path) as r:
        meta = _recorded_metadata(path, r) or {}
        start = (meta.get("starting_time") or {}).get("nanoseconds_since_epoch", r.start_ns)
        duration = (meta.get("duration") or {}).get("nanoseconds", r.end_ns - r.start_ns)
        counts = {}
        for entry in meta.get("topics_with_message_count") or []:
            counts[entry["topic_metadata"]["name"]] = int(entry.get("message_count", 0))
        channels = list(r.channels.values())
        order = [e["topic_metadata"]["name"] for e in meta.get("topics_with_message_count") or []]
        channels.sort(key=lambda c: (order.index(c.topic) if c.topic in order else len(order), c.topic))
        entries = [{"name": c.topic, "type": c.type, "count": counts.get(c.topic, c.message_count),
                    "serialization_format": c.message_encoding,
                    "type_description_hash": c.type_description_hash} for c in channels]
        topics = [t for t in entries if not is_service_event_topic(t["name"], t["type"])]
        services = [{"name": t["name"][:-len(SERVICE_EVENT_TOPIC)], "type": t["type"][:-len("_Event")],
                     "event_count": t["count"], "serialization_format": t["serialization_format"]}
                    for t in entries if is_service_event_topic(t["name"], t["type"])]
        return {
            "path": path, "files": list(r.files), "size_bytes": r.size_bytes(),
            "storage_id": meta.get("storage_identifier", "mcap"),
            "ros_distro": meta.get("ros_distro") or "unknown",
            "duration_ns": int(duration), "start_ns": int(start), "end_ns": int(start) + int(duration),
            "message_count": int(meta.get("message_count", r.message_count)),
            "compression": sorted(c or "none" for c in r.compression) or ["none"],
            "topics": topics, "services": services,
        }


def format_info(info):
    """The text of `ros2 bag info` (Jazzy), plus the chunk compression MCAP used."""
    label = "{:<19}".format
    indent = "\n" + " " * 19
    service_messages = sum(s["event_count"] for s in info["services"])
    lines = ["",
             label("Files:") + indent.join(os.path.basename(f) for f in info["files"]),
             label("Bag size:") + _human_size(info["size_bytes"]),
             label("Storage id:") + info["storage_id"],
             label("ROS Distro:") + info["ros_distro"],
             label("Duration:") + _seconds(info["duration_ns"]) + "s",
             label("Start:") + _stamp(info["start_ns"]),
             label("End:") + _stamp(info["end_ns"]),
             label("Messages:") + str(info["message_count"] - service_messages)]
    topics = [f"Topic: {t['name']} | Type: {t['type']} | Count: {t['count']} | "
              f"Serialization Format: {t['serialization_format']}" for t in info["topics"]]
    lines.append(label("Topic information:") + indent.join(topics))
    lines.append(label("Service:") + str(len(info["services"])))
    services = [f"Service: {s['name']} | Type: {s['type']} | Event Count: {s['event_count']} | "
                f"Serialization Format: {s['serialization_format']}" for s in info["services"]]
    lines.append("Service information: " + ("\n" + " " * 21).join(services))
    lines.append(label("Compression:") + ", ".join(info["compression"]) + " (MCAP chunks)")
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
                raise IndexMissing(f"field {path!r}: index {i} out of range ({len(value)} entries)")
            value = value[i]
    return value


class IndexMissing(BagError):
    """An indexed entry a message does not have (its row gets a blank cell in an export)."""


def _value_or_blank(msg, path, found):
    try:
        value = field_value(msg, path)
    except IndexMissing:
        return ""
    found.add(path)
    return value


def _check_value(path, value):
    if isinstance(value, (list, tuple)):
        for v in value:
            _check_value(path, v)
    elif hasattr(value, "__slots__") or hasattr(value, "__dict__"):
        raise BagError(f"field {path!r} is a message, not a value: name one of its fields")


def _cells(value, width):
    """A field's cells: a value, or a sequence spread over `width` columns (blank past its end)."""
    if width is None:
        return [value]
    if value == "":
        value = []
    return list(value) + [""] * (width - len(value))


def _names(field, width):
    return [field] if width is None else [f"{field}[{i}]" for i in range(width)]


def export_csv(path, topic, fields, output):
    """Write log_time_ns (integer nanoseconds: a float of seconds loses up to hundreds of ns) and
    the fields of every message on `topic` to `output`.

    A sequence field becomes one column per entry, as many as its longest row has (a first pass
    measures them); a shorter row leaves its last cells blank. Returns the rows written."""
    for f in fields:
        if not FIELD.match(f):
            raise BagError(f"field {f!r} is not a path like 'position[0]' or 'header.stamp.sec'")
    with BagReader(path) as r:
        channel = r.channels.get(topic)
        if channel is None:
            raise BagError(f"{path}: no topic {topic!r} (topics: {', '.join(sorted(r.channels))})")
        decode = decoder(topic, channel.type, channel.message_encoding, channel.schema_encoding,
                         channel.schema_text)
        widths, found = {f: None for f in fields}, set()
        for _, data, _, _ in r.messages(topics=[topic]):
            msg = decode(data)
            for f in fields:
                value = _value_or_blank(msg, f, found)
                _check_value(f, value)
                if isinstance(value, (list, tuple)):
                    widths[f] = max(widths[f] or 0, len(value))
        for f in fields:
            if f not in found and channel.message_count:
                field_value(decode(next(r.messages(topics=[topic]))[1]), f)    # raises, naming it
        header = ["log_time_ns"] + [name for f in fields for name in _names(f, widths[f])]
        rows = 0
        with open(output, "w", newline="") as out:
            writer = csv.writer(out)
            writer.writerow(header)
            for _, data, log_ns, _ in r.messages(topics=[topic]):
                msg = decode(data)
                writer.writerow([log_ns] + [c for f in fields
                                            for c in _cells(_value_or_blank(msg, f, found), widths[f])])
                rows += 1
    return rows
