"""bag_recorder's parameter table (arm_control/nodes/bag_recorder.py): every ROS parameter
with its description, unit and range; `bag_recorder --help` prints it."""
from arm_control.bag.writer import COMPRESSION
from arm_ros.common import Parameter

# Never recorded: they describe the graph, not the robot (as rosbag2 excludes /rosout... by
# default only with --exclude; here they would double every run's size for nothing).
DEFAULT_EXCLUDE = r"^/(rosout|parameter_events)$"

PARAMETERS = (
    Parameter("output", "",
              "Bag directory to create (nothing may exist under that name; no '..'); empty = "
              "bag_<UTC date-time>; relative to output_root (or the working directory)",
              read_only=True),
    Parameter("output_root", "",
              "Existing directory the bag must lie in, symlinks resolved ('' = no bound beyond "
              "output itself)",
              read_only=True),
    Parameter("type_prefix", "",
              "Where `arm-bag types` built message types the install lacks, also recorded ('' = "
              "$ARM_BAG_TYPES or ~/.cache/arm_suite/bag_types)",
              read_only=True),
    Parameter("topics", [""],
              "Topics to record; [''] = every topic, also those appearing later",
              read_only=True),
    Parameter("exclude", DEFAULT_EXCLUDE,
              "Regular expression of topics not to record ('' = none)",
              read_only=True),
    Parameter("compression", "none",
              "Chunk compression of the MCAP file",
              choices=tuple(COMPRESSION), read_only=True),
    Parameter("max_bag_size", 0,
              "Start a new file after this size; 0 = never",
              "bytes", 0, 2**62, read_only=True),
    Parameter("max_bag_duration", 0.0,
              "Start a new file after this much recorded time; 0 = never",
              "s", 0.0, 1e9, read_only=True),
    Parameter("discovery_period", 0.5,
              "How often new topics are looked for",
              "s", 0.01, 60.0, read_only=True),
    Parameter("progress_period", 1.0, "Progress line period; 0 = none", "s", 0.0, 3600.0, read_only=True),
    Parameter("drain", True,
              "Take every queued message of a topic per wake-up (fewer executor round trips at "
              "high rates)",
              read_only=True),
    Parameter("writer_process", True,
              "Write the bag in a child process (the MCAP writer then runs on another core)",
              read_only=True),
    Parameter("realtime_priority", 0,
              "SCHED_FIFO priority of the recorder and its writer process (needs CAP_SYS_NICE);"
              " 0 = normal scheduling",
              "", 0, 99, read_only=True),
)
