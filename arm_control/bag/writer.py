"""BagWriter: owns a bag directory (rosbag2 Jazzy layout, MCAP storage), no ROS inside.

    w = BagWriter("run1", compression="zstd", max_bag_size=0, max_bag_duration=0.0)
    w.add_topic("/joint_states", "sensor_msgs/msg/JointState", [OfferedQoS(...)])
    w.write("/joint_states", cdr_bytes, log_time_ns, publish_time_ns)
    w.close()          # indexed files, rosbag2 metadata record, metadata.yaml

Crash safety: the MCAP stream is an unbuffered file, chunks are small and at most
`flush_period` old, so after SIGKILL the file holds every chunk completed so far (`recover`
turns it into a readable bag). Splitting starts `<name>_<i+1>.mcap` once the file passes
max_bag_size bytes or max_bag_duration seconds, like rosbag2.
"""
import os
import time

from mcap.writer import CompressionType, Writer

from arm_control.bag.definitions import schema, type_hash
from arm_control.bag.metadata import (
    METADATA_RECORD,
    BagError,
    FileInfo,
    TopicInfo,
    bag_metadata,
    dump_yaml,
    write_metadata_file,
)
from arm_control.bag.qos import qos_yaml

COMPRESSION = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
PROFILE = "ros2"
LIBRARY = "arm_suite bag writer (python mcap)"
CHUNK_SIZE = 256 * 1024      # bytes of messages per chunk: what a crash can lose at most
FLUSH_PERIOD = 0.02          # s: an open chunk older than this is written out (a SIGKILL loses at most that)


def remove_empty_bag(directory):
    """Remove a bag directory this suite created that holds no message (a recording stopped
    during start-up): its metadata.yaml and .mcap files, then the directory if nothing else is
    in it. Anything else is left where it is."""
    try:
        names = os.listdir(directory)
    except OSError:
        return
    for name in names:
        if name == "metadata.yaml" or name.endswith((".mcap", ".tmp")):
            os.remove(os.path.join(directory, name))
    try:
        os.rmdir(directory)
    except OSError:
        pass


class DirectFile:
    """A write-only file without a user-space buffer: what write() returned is in the kernel."""

    def __init__(self, path):
        self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self.position = 0

    def write(self, data):
        view = memoryview(data)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        self.position += len(data)
        return len(data)

    def tell(self):
        return self.position

    def flush(self):
        pass

    def close(self):
        os.close(self.fd)


class _OpenFile:
    def __init__(self, directory, relative_path, compression, chunk_size):
        self.info = FileInfo(relative_path)
        self.stream = DirectFile(os.path.join(directory, relative_path))
        self.mcap = Writer(self.stream, chunk_size=chunk_size, compression=COMPRESSION[compression],
                           enable_crcs=True)
        self.mcap.start(profile=PROFILE, library=LIBRARY)
        self.schema_ids = {}
        self.channel_ids = {}
        self.end_ns = 0


class BagWriter:
    def __init__(self, directory, compression="none", max_bag_size=0, max_bag_duration=0.0,
                 chunk_size=CHUNK_SIZE, flush_period=FLUSH_PERIOD):
        if compression not in COMPRESSION:
            raise BagError(f"compression {compression!r} is not one of {', '.join(COMPRESSION)}")
        if max_bag_size < 0 or max_bag_duration < 0:
            raise BagError("max_bag_size and max_bag_duration must be >= 0 (0 = no splitting)")
        self.directory = os.path.abspath(directory)
        if os.path.exists(self.directory):
            raise BagError(f"{self.directory}: output bag directory already exists (nothing was "
                           "overwritten; choose another name)")
        try:
            os.makedirs(self.directory)
        except OSError as e:
            raise BagError(f"{self.directory}: cannot create the bag directory ({e.strerror})") from None
        self.name = os.path.basename(self.directory)
        self.compression = compression
        self.max_bag_size = int(max_bag_size)
        self.max_bag_duration_ns = int(max_bag_duration * 1e9)
        self.chunk_size = chunk_size
        self.flush_period = flush_period
        self.topics = {}          # name -> TopicInfo
        self.payload_bytes = 0    # serialized message bytes written (progress figure)
        self.files = []           # FileInfo of closed files
        self.file = None
        self.last_flush = time.monotonic()
        self._open_next_file()

    # ---- topics and messages ----------------------------------------------------------------
    def add_topic(self, name, type_name, offered_qos_profiles=(), type_description_hash=None):
        """Register a topic (once); its ros2msg schema comes from the installed .msg files.

        UnknownTypeError (a LookupError naming topic and type) when the type is not installed."""
        if name in self.topics:
            return
        try:
            schema(type_name)
        except LookupError as e:
            raise type(e)(f"topic {name}: {e}") from None
        topic = TopicInfo(name, type_name, list(offered_qos_profiles),
                          type_description_hash or type_hash(type_name))
        self.topics[name] = topic
        self._register(self.file, topic)

    def _register(self, f, topic):
        if topic.type not in f.schema_ids:
            encoding, text = schema(topic.type)
            f.schema_ids[topic.type] = f.mcap.register_schema(topic.type, encoding, text.encode())
        f.channel_ids[topic.name] = f.mcap.register_channel(
            topic.name, topic.serialization_format, f.schema_ids[topic.type],
            {"offered_qos_profiles": qos_yaml(topic.offered_qos_profiles),
             "topic_type_hash": topic.type_description_hash})

    def write(self, topic, data, log_time_ns, publish_time_ns=None):
        """Append one serialized message; log time = receive time (ns since the epoch)."""
        f = self.file
        info = f.info
        if info.message_count == 0:
            info.starting_time_ns = log_time_ns
        elif self._split_due(f, log_time_ns):
            self._split()
            f, info = self.file, self.file.info
            info.starting_time_ns = log_time_ns
        f.mcap.add_message(f.channel_ids[topic], log_time_ns, data,
                           log_time_ns if publish_time_ns is None else publish_time_ns)
        info.message_count += 1
        self.payload_bytes += len(data)
        self.topics[topic].message_count += 1
        f.end_ns = max(f.end_ns, log_time_ns)
        self.flush_if_due()

    def _split_due(self, f, log_time_ns):
        too_big = self.max_bag_size and f.stream.tell() >= self.max_bag_size
        age_ns = log_time_ns - f.info.starting_time_ns
        too_long = self.max_bag_duration_ns and age_ns >= self.max_bag_duration_ns
        return too_big or too_long

    def flush_if_due(self):
        """Write out the open chunk if it is older than flush_period (a no-op once closed)."""
        now = time.monotonic()
        if self.file is not None and now - self.last_flush >= self.flush_period:
            self.last_flush = now
            self.file.mcap.flush()

    # ---- files ------------------------------------------------------------------------------
    def _open_next_file(self):
        relative = f"{self.name}_{len(self.files)}.mcap"
        self.file = _OpenFile(self.directory, relative, self.compression, self.chunk_size)
        for topic in self.topics.values():
            self._register(self.file, topic)

    def _close_file(self):
        f = self.file
        f.info.duration_ns = max(0, f.end_ns - f.info.starting_time_ns) if f.info.message_count else 0
        self.files.append(f.info)
        self.file = None
        metadata = self.metadata()
        f.mcap.add_metadata(METADATA_RECORD, {"serialized_metadata": dump_yaml(metadata)})
        f.mcap.finish()
        f.stream.close()
        return metadata

    def _split(self):
        write_metadata_file(self.directory, self._close_file())
        self._open_next_file()

    def metadata(self):
        files = self.files + ([self.file.info] if self.file is not None else [])
        return bag_metadata(list(self.topics.values()), files)

    @property
    def message_count(self):
        return sum(t.message_count for t in self.topics.values())

    def topic_message_counts(self):
        """{topic: messages written}, every topic added."""
        return {name: t.message_count for name, t in self.topics.items()}

    def bytes_written(self):
        done = sum(os.path.getsize(os.path.join(self.directory, f.path)) for f in self.files)
        return done + (self.file.stream.tell() if self.file else 0)

    def close(self):
        """Finish the open file (indexes, summary) and write metadata.yaml. Idempotent."""
        if self.file is None:
            return
        write_metadata_file(self.directory, self._close_file())

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
