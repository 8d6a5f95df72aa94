"""BagReader: a bag directory (metadata.yaml + .mcap files) or a single .mcap, read in log-time
order, no ROS inside. Foreign, truncated and unindexed files are refused with a BagError that
names the file and says what to do (`arm-bag recover` for a recorder that was killed).
"""
import dataclasses
import glob
import heapq
import os

from mcap.exceptions import McapError
from mcap.reader import SeekingReader

from arm_control.bag.metadata import METADATA_FILE, METADATA_RECORD, BagError, read_metadata_file
from arm_control.bag.qos import profiles_from_yaml

MAGIC = b"\x89MCAP0\r\n"


@dataclasses.dataclass
class Channel:
    topic: str
    type: str
    schema_encoding: str
    schema_text: bytes
    message_encoding: str
    offered_qos_profiles: list
    type_description_hash: str
    message_count: int = 0


def check_mcap_file(path):
    """BagError unless `path` starts and ends with the MCAP magic (i.e. is complete)."""
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as f:
            head = f.read(len(MAGIC))
            f.seek(max(0, size - len(MAGIC)))
            tail = f.read(len(MAGIC))
    except OSError as e:
        raise BagError(f"{path}: cannot read ({e.strerror})") from None
    if head != MAGIC:
        raise BagError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
    if tail != MAGIC or size < 2 * len(MAGIC) + 16:
        raise BagError(f"{path}: truncated MCAP file (no footer; the recorder was probably killed): "
                       f"run `arm-bag recover {os.path.dirname(path) or '.'}`")


def bag_files(path):
    """The .mcap files of a bag: a single file, metadata.yaml's list, or the directory's files."""
    if os.path.isfile(path):
        return [path]
    if not os.path.isdir(path):
        raise BagError(f"{path}: no such bag (neither a directory nor an .mcap file)")
    if os.path.exists(os.path.join(path, METADATA_FILE)):
        info = read_metadata_file(path)
        return [os.path.join(path, p) for p in info["relative_file_paths"]]
    files = sorted(glob.glob(os.path.join(path, "*.mcap")), key=split_index)
    if not files:
        raise BagError(f"{path}: no metadata.yaml and no .mcap file in this directory")
    return files


def split_index(path):
    stem = os.path.basename(path)[:-len(".mcap")]
    tail = stem.rsplit("_", 1)[-1]
    return (int(tail) if tail.isdigit() else 0, stem)


def _keyed(file_index, messages):
    for k, (_, channel, m) in enumerate(messages):
        yield m.log_time, file_index, k, channel.topic, m.data, m.publish_time


class BagReader:
    def __init__(self, path):
        self.path = path
        self.files = bag_files(path)
        self._handles = []
        self.channels = {}      # topic -> Channel
        self.summaries = []
        self.compression = set()
        for file in self.files:
            check_mcap_file(file)
            handle = open(file, "rb")
            self._handles.append(handle)
            try:
                reader = SeekingReader(handle)
                summary = reader.get_summary()
                profile = reader.get_header().profile
            except (McapError, ValueError, EOFError, KeyError) as e:
                raise BagError(f"{file}: unreadable MCAP file ({e})") from None
            if summary is None or summary.statistics is None:
                raise BagError(f"{file}: MCAP file without a summary: run `arm-bag recover`")
            if profile != "ros2":
                raise BagError(f"{file}: MCAP profile is {profile!r}, not 'ros2': not a ROS 2 bag")
            self.summaries.append(summary)
            self._add_channels(file, summary)
            self.compression |= {c.compression for c in summary.chunk_indexes}

    def _add_channels(self, file, summary):
        counts = summary.statistics.channel_message_counts
        for cid, ch in summary.channels.items():
            schema = summary.schemas.get(ch.schema_id)
            if schema is None:
                raise BagError(f"{file}: topic {ch.topic} has no schema")
            known = self.channels.get(ch.topic)
            if known is None:
                known = self.channels[ch.topic] = Channel(
                    ch.topic, schema.name, schema.encoding, schema.data, ch.message_encoding,
                    profiles_from_yaml(ch.metadata.get("offered_qos_profiles", "")),
                    ch.metadata.get("topic_type_hash", ""))
            known.message_count += counts.get(cid, 0)

    @property
    def start_ns(self):
        return min((s.statistics.message_start_time for s in self.summaries
                    if s.statistics.message_count), default=0)

    @property
    def end_ns(self):
        return max((s.statistics.message_end_time for s in self.summaries
                    if s.statistics.message_count), default=0)

    @property
    def message_count(self):
        return sum(s.statistics.message_count for s in self.summaries)

    def rosbag2_record(self):
        """The serialized_metadata of the first file's ``rosbag2`` metadata record ('' if none)."""
        handle = self._handles[0]
        handle.seek(0)
        try:
            for record in SeekingReader(handle).iter_metadata():
                if record.name == METADATA_RECORD:
                    return record.metadata.get("serialized_metadata", "")
        except (McapError, ValueError, EOFError, KeyError):
            return ""
        return ""

    def size_bytes(self):
        return sum(os.path.getsize(f) for f in self.files)

    def messages(self, topics=None, start_ns=None):
        """(topic, data, log_time_ns, publish_time_ns) in log-time order over every file."""
        streams = []
        # equal log times: the earlier file first, then the file's own order (as rosbag2 reads)
        for i, handle in enumerate(self._handles):
            handle.seek(0)
            reader = SeekingReader(handle)
            streams.append(_keyed(i, reader.iter_messages(topics=topics, start_time=start_ns,
                                                          log_time_order=True)))
        for log_time, _, _, topic, data, publish_time in heapq.merge(*streams):
            yield topic, data, log_time, publish_time

    def close(self):
        for handle in self._handles:
            handle.close()
        self._handles = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
