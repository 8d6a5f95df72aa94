"""recover: turn the files of a killed recorder into a readable bag.

A recorder killed by SIGKILL or a power cut leaves `<name>_<i>.mcap` without its footer and
summary (and metadata.yaml missing or stale). Every chunk that reached the disk is complete
and CRC-checked, so the records are read front to back until the first incomplete one, and the
schemas, channels and messages found are written to a new, indexed file in place of the
damaged one, which is kept as `<file>.damaged`. metadata.yaml is then rebuilt from all files
(the old one kept as `metadata.yaml.bak`). A complete bag is left as it is, byte for byte.
"""
import dataclasses
import os
import shutil

from mcap.reader import SeekingReader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from arm_control.bag.metadata import (
    METADATA_FILE,
    METADATA_RECORD,
    BagError,
    FileInfo,
    TopicInfo,
    bag_metadata,
    dump_yaml,
    read_metadata_file,
    write_metadata_file,
)
from arm_control.bag.qos import profiles_from_yaml
from arm_control.bag.reader import check_mcap_file, split_index
from arm_control.bag.writer import LIBRARY, PROFILE, DirectFile


@dataclasses.dataclass
class RecoveredFile:
    path: str
    messages_kept: int
    bytes_dropped: int        # the incomplete tail: at most one chunk plus a record header
    repaired: bool            # False: the file was already complete and is left as it is
    schemas: dict = dataclasses.field(default_factory=dict, repr=False)
    channels: dict = dataclasses.field(default_factory=dict, repr=False)
    messages: list = dataclasses.field(default_factory=list, repr=False)


def salvage(path):
    """Every complete record of a damaged file, up to the first incomplete or corrupt one."""
    result = RecoveredFile(path, 0, 0, True)
    good_end = 0
    with open(path, "rb") as f:
        records = StreamReader(f, validate_crcs=True).records
        while True:
            try:
                record = next(records)
            except StopIteration:
                break
            except Exception:  # noqa: BLE001 - whatever a cut or corrupt tail raises, it ends here
                break
            good_end = f.tell()
            if isinstance(record, Schema):
                result.schemas[record.id] = record
            elif isinstance(record, Channel):
                result.channels[record.id] = record
            elif isinstance(record, Message):
                result.messages.append(record)
    if good_end == 0:
        raise BagError(f"{path}: not an MCAP file; nothing to recover")
    result.messages.sort(key=lambda m: m.log_time)
    result.messages_kept = len(result.messages)
    result.bytes_dropped = os.path.getsize(path) - good_end
    return result


def _complete(path):
    with open(path, "rb") as f:
        summary = SeekingReader(f).get_summary()
    return RecoveredFile(path, summary.statistics.message_count, 0, False, summary.schemas,
                         summary.channels, summary.statistics)


def _file_and_topics(directory, r, topics):
    """FileInfo of one file, adding its topics and counts to `topics`."""
    if r.repaired:
        counts = {}
        for m in r.messages:
            counts[m.channel_id] = counts.get(m.channel_id, 0) + 1
        times = (r.messages[0].log_time, max(m.log_time for m in r.messages)) if r.messages else (0, 0)
    else:
        counts, times = r.messages.channel_message_counts, (r.messages.message_start_time,
                                                           r.messages.message_end_time)
    for cid, ch in r.channels.items():
        t = topics.setdefault(ch.topic, TopicInfo(
            ch.topic, r.schemas[ch.schema_id].name if ch.schema_id in r.schemas else "",
            profiles_from_yaml(ch.metadata.get("offered_qos_profiles", "")),
            ch.metadata.get("topic_type_hash", ""), ch.message_encoding))
        t.message_count += counts.get(cid, 0)
    return FileInfo(os.path.relpath(r.path, directory), times[0], times[1] - times[0], r.messages_kept)


def _rewrite(r, metadata):
    tmp = r.path + ".recovering"
    if os.path.exists(tmp):
        os.remove(tmp)
    stream = DirectFile(tmp)
    w = Writer(stream, compression=CompressionType.ZSTD)
    w.start(profile=PROFILE, library=LIBRARY + " (recovered)")
    schema_ids = {sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in r.schemas.items()}
    channel_ids = {cid: w.register_channel(c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0),
                                           dict(c.metadata)) for cid, c in r.channels.items()}
    for m in r.messages:
        w.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
    w.add_metadata(METADATA_RECORD, {"serialized_metadata": dump_yaml(metadata)})
    w.finish()
    stream.close()
    os.replace(r.path, r.path + ".damaged")
    os.replace(tmp, r.path)


def _metadata_is_current(directory, names):
    """metadata.yaml exists, parses, and lists exactly the bag's .mcap files."""
    try:
        info = read_metadata_file(directory)
    except BagError:
        return False
    return sorted(info.get("relative_file_paths") or []) == sorted(names)


def _backup(path):
    """Copy `path` to `path.bak` (then .bak1, ...) before it is rewritten; the backup's name."""
    target, n = path + ".bak", 0
    while os.path.exists(target):
        n += 1
        target = f"{path}.bak{n}"
    shutil.copy2(path, target)
    return target


def recover(directory):
    """Repair every damaged .mcap file of the bag in `directory`; rebuild metadata.yaml.

    A complete bag (every file with its footer, metadata.yaml listing them) is left untouched:
    every result says repaired=False and nothing is written. Otherwise each damaged file is
    kept as `<file>.damaged` and an existing metadata.yaml is copied to `metadata.yaml.bak`
    before a new one is written. Returns one RecoveredFile per file."""
    if not os.path.isdir(directory):
        raise BagError(f"{directory}: not a bag directory")
    names = sorted((n for n in os.listdir(directory) if n.endswith(".mcap")), key=split_index)
    if not names:
        raise BagError(f"{directory}: no .mcap file to recover")
    results = []
    for name in names:
        path = os.path.join(directory, name)
        try:
            check_mcap_file(path)
            results.append(_complete(path))
        except BagError:
            results.append(salvage(path))
    if not any(r.repaired for r in results) and _metadata_is_current(directory, names):
        return results, None
    for r in results:
        for m in r.messages if r.repaired else ():
            if m.channel_id not in r.channels:
                raise BagError(f"{r.path}: message on channel {m.channel_id} with no channel record")
    topics = {}
    files = [_file_and_topics(directory, r, topics) for r in results]
    metadata = bag_metadata(list(topics.values()), files)
    for r in results:
        if r.repaired:
            _rewrite(r, metadata)
    old = os.path.join(directory, METADATA_FILE)
    backup = _backup(old) if os.path.exists(old) else None
    write_metadata_file(directory, metadata)
    return results, backup or ""
