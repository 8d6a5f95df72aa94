"""Offered QoS profiles as rosbag2 Jazzy stores them (metadata version 9).

rosbag2_storage/qos.cpp writes each profile as a map of policy names (``keep_last``,
``reliable``, ``transient_local``, ...) with durations as ``{sec, nsec}``; the MCAP channel
metadata ``offered_qos_profiles`` holds the YAML text of that list, metadata.yaml holds the list
itself. Pure: the nodes convert to and from rclpy's QoSProfile.
"""
import dataclasses

import yaml

# RMW_DURATION_INFINITE as rmw writes it.
INFINITE = {"sec": 9223372036, "nsec": 854775807}
HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
LIVELINESS = ("system_default", "automatic", "", "manual_by_topic", "unknown", "best_available")


@dataclasses.dataclass
class OfferedQoS:
    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: dict = dataclasses.field(default_factory=lambda: dict(INFINITE))
    lifespan: dict = dataclasses.field(default_factory=lambda: dict(INFINITE))
    liveliness: str = "automatic"
    liveliness_lease_duration: dict = dataclasses.field(default_factory=lambda: dict(INFINITE))
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self):
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d):
        """Read one profile; version-8 integer policies are mapped to their names."""
        def name(value, names):
            return names[value] if isinstance(value, int) and 0 <= value < len(names) else str(value)
        return cls(history=name(d.get("history", "unknown"), HISTORY), depth=int(d.get("depth", 0)),
                   reliability=name(d.get("reliability", "reliable"), RELIABILITY),
                   durability=name(d.get("durability", "volatile"), DURABILITY),
                   deadline=dict(d.get("deadline", INFINITE)), lifespan=dict(d.get("lifespan", INFINITE)),
                   liveliness=name(d.get("liveliness", "automatic"), LIVELINESS),
                   liveliness_lease_duration=dict(d.get("liveliness_lease_duration", INFINITE)),
                   avoid_ros_namespace_conventions=bool(d.get("avoid_ros_namespace_conventions", False)))


def qos_yaml(profiles):
    """The channel-metadata string: YAML of the list of profiles, in rosbag2's key order."""
    if not profiles:
        return ""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False, default_flow_style=False)


def profiles_from_yaml(text):
    """Inverse of qos_yaml (also reads metadata.yaml's list, already parsed)."""
    data = yaml.safe_load(text) if isinstance(text, str) else text
    return [OfferedQoS.from_dict(d) for d in (data or [])]
