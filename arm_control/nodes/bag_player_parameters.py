"""bag_player's parameter table (arm_control/nodes/bag_player.py): every ROS parameter with its
description, unit and range (`bag_player --help` prints it), and the checks of its values."""
from arm_ros.common import Parameter


def unplayable_line(missing, foreign, path):
    """One line: the topics that cannot be played, why, and how to get them played.
    missing: {type: [topics]} not installed; foreign: {topic: format} not in CDR."""
    parts = [f"{t} is not installed ({', '.join(topics)})" for t, topics in sorted(missing.items())]
    parts += [f"{t} is in serialization format {f!r} (only CDR is played)"
              for t, f in sorted(foreign.items())]
    how = f"; build the missing types from the bag's own definitions with `arm-bag types {path}`" \
        if missing else ""
    return f"{sum(map(len, missing.values())) + len(foreign)} topic(s) cannot be played: " \
        f"{'; '.join(parts)}{how}"


def parse_remaps(entries):
    remaps = {}
    for entry in entries:
        source, sep, target = entry.partition(":=")
        if not sep or not source.startswith("/") or not target.startswith("/"):
            raise ValueError(f"parameter 'remap': {entry!r} is not of the form '/from:=/to'")
        remaps[source] = target
    return remaps


PARAMETERS = (
    Parameter("bag", "", "Bag directory or .mcap file to play", read_only=True),
    Parameter("rate", 1.0, "Playback speed factor", "", 0.001, 1000.0, read_only=True),
    Parameter("loop", False, "Start again at the end", read_only=True),
    Parameter("clock", False, "Publish /clock with the bag time", read_only=True),
    Parameter("clock_rate", 100.0, "Rate of /clock", "Hz", 1.0, 1000.0, read_only=True),
    Parameter("topics", [""], "Topics to play; [''] = all", read_only=True),
    Parameter("remap", [""], "Topic renames '/from:=/to'", read_only=True),
    Parameter("start_offset", 0.0, "Start this far into the bag", "s", 0.0, 1e9, read_only=True),
    Parameter("delay", 0.0,
              "Wait this long after start-up before playing (lets subscribers match)",
              "s", 0.0, 3600.0, read_only=True),
    Parameter("start_paused", False, "Start paused (use ~/resume or ~/step)", read_only=True),
    Parameter("progress_period", 1.0, "Progress line period; 0 = none", "s", 0.0, 3600.0, read_only=True),
    Parameter("realtime_priority", 0,
              "SCHED_FIFO priority of the publishing thread (needs CAP_SYS_NICE); 0 = normal "
              "scheduling",
              "", 0, 99, read_only=True),
    Parameter("type_prefix", "",
              "Where `arm-bag types` built the bag's types that are not installed ('' = "
              "$ARM_BAG_TYPES or ~/.cache/arm_suite/bag_types)",
              read_only=True),
    Parameter("skip_missing_types", False,
              "Play the topics whose type is installed and skip the others (default: refuse "
              "to start, naming them)",
              read_only=True),
    Parameter("timing_report", "",
              "Write publish-time errors (JSON) to this file at the end; '' = no file",
              read_only=True),
)
