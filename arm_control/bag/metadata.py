"""metadata.yaml of a bag directory, version 9, as rosbag2 Jazzy writes and reads it.

Field names and nesting follow rosbag2_storage/yaml.hpp (jazzy): ``rosbag2_bagfile_information``
with version, storage_identifier, duration.nanoseconds, starting_time.nanoseconds_since_epoch,
message_count, topics_with_message_count (topic_metadata: name, type, serialization_format,
offered_qos_profiles, type_description_hash; message_count), compression_format,
compression_mode, relative_file_paths, files, custom_data, ros_distro. The same map, without the
top-level key, is the ``serialized_metadata`` of the MCAP metadata record named ``rosbag2``.
"""
import dataclasses
import os

import yaml

from arm_control.bag.qos import profiles_from_yaml

VERSION = 9
STORAGE = "mcap"
ROS_DISTRO = "jazzy"
METADATA_FILE = "metadata.yaml"
METADATA_RECORD = "rosbag2"


class BagError(Exception):
    """A bag that cannot be written or read as asked; the message names the path or topic."""


@dataclasses.dataclass
class TopicInfo:
    name: str
    type: str
    offered_qos_profiles: list = dataclasses.field(default_factory=list)   # of OfferedQoS
    type_description_hash: str = ""
    serialization_format: str = "cdr"
    message_count: int = 0


@dataclasses.dataclass
class FileInfo:
    path: str                 # relative to the bag directory
    starting_time_ns: int = 0
    duration_ns: int = 0
    message_count: int = 0


def bag_metadata(topics, files):
    """The BagMetadata map (rosbag2's key order) of the given topics and files."""
    counted = [f for f in files if f.message_count]
    start = min((f.starting_time_ns for f in counted), default=0)
    end = max((f.starting_time_ns + f.duration_ns for f in counted), default=0)
    return {
        "version": VERSION,
        "storage_identifier": STORAGE,
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.message_count for f in files),
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.type,
                                "serialization_format": t.serialization_format,
                                "offered_qos_profiles": [q.to_dict() for q in t.offered_qos_profiles],
                                "type_description_hash": t.type_description_hash},
             "message_count": t.message_count} for t in topics],
        # MCAP compresses chunks inside the file (storage config), which rosbag2 records as no
        # file/message compression: ros2 bag play must not try to decompress the files.
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [{"path": f.path, "starting_time": {"nanoseconds_since_epoch": f.starting_time_ns},
                   "duration": {"nanoseconds": f.duration_ns}, "message_count": f.message_count}
                  for f in files],
        "custom_data": None,
        "ros_distro": ROS_DISTRO,
    }


class _RosbagDumper(yaml.SafeDumper):
    """Block style with indented sequences and `~` for null, as yaml-cpp emits them."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)


_RosbagDumper.add_representer(type(None), lambda d, _: d.represent_scalar("tag:yaml.org,2002:null", "~"))


def dump_yaml(data):
    return yaml.dump(data, Dumper=_RosbagDumper, sort_keys=False, default_flow_style=False,
                     allow_unicode=True)


def write_metadata_file(directory, metadata):
    """Write metadata.yaml atomically (a crash leaves the old file or the new one, never half)."""
    path = os.path.join(directory, METADATA_FILE)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(dump_yaml({"rosbag2_bagfile_information": metadata}))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_metadata_file(directory):
    """Parse metadata.yaml; BagError naming the file and the key when it is not rosbag2's."""
    path = os.path.join(directory, METADATA_FILE)
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise BagError(f"{path}: cannot read ({e.strerror})") from None
    except yaml.YAMLError as e:
        raise BagError(f"{path}: not YAML ({e})") from None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(f"{path}: no 'rosbag2_bagfile_information' map")
    for key in ("version", "storage_identifier", "relative_file_paths", "topics_with_message_count"):
        if key not in info:
            raise BagError(f"{path}: missing key 'rosbag2_bagfile_information.{key}'")
    if info["storage_identifier"] != STORAGE:
        raise BagError(f"{path}: storage_identifier is {info['storage_identifier']!r}; only 'mcap' is read")
    return info


def topics_from_metadata(info):
    """TopicInfo list of a parsed metadata map (QoS as a v9 list or a v<9 YAML string)."""
    topics = []
    for entry in info.get("topics_with_message_count") or []:
        t = entry["topic_metadata"]
        topics.append(TopicInfo(t["name"], t["type"], profiles_from_yaml(t.get("offered_qos_profiles")),
                                t.get("type_description_hash", ""), t.get("serialization_format", "cdr"),
                                int(entry.get("message_count", 0))))
    return topics
