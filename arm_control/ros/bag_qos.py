"""What bag_recorder and bag_player share: message classes by name, QoS <-> OfferedQoS."""
import importlib

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from arm_control.bag.definitions import UnknownTypeError, interface_kind, split_type_name
from arm_control.bag.qos import OfferedQoS

# Publisher history of the player: deep enough for a burst to reliable subscribers.
BAG_DEPTH = 10000
# Subscriber history of the recorder: DDS acknowledges a sample once it is in this history, so
# its depth is how far the recorder's callbacks may fall behind before a sample is dropped: 5 s
# at 20,000 msg/s, where a recorder starved of CPU on a busy machine fell 0.5 s behind (10,000).
# Fast DDS allocates it as it fills (7 topics of depth 100,000: +1 MB resident when empty).
RECORDER_DEPTH = 100_000


def message_class(type_name):
    """The Python class of 'pkg/msg/Type', 'pkg/srv/Type_Event' (a service event) or
    'pkg/action/Type_FeedbackMessage' (rosidl's generated types live in the interface's own
    module, pkg.srv._type / pkg.action._type); UnknownTypeError naming it when not installed."""
    package, name = split_type_name(type_name)
    kind = interface_kind(type_name)
    try:
        module = importlib.import_module(f"{package}.{kind}")
        if hasattr(module, name):
            return getattr(module, name)
        for interface in (n for n in dir(module) if name.startswith(n + "_")):
            generated = importlib.import_module(getattr(module, interface).__module__)
            if hasattr(generated, name):
                return getattr(generated, name)
        raise AttributeError(name)
    except (ImportError, AttributeError):
        raise UnknownTypeError(f"message type {type_name!r} is not installed (no Python module "
                               f"{package}.{kind} with {name})") from None


def _time(duration):
    sec, nsec = divmod(duration.nanoseconds, 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def offered_qos(profile):
    """OfferedQoS record of an rclpy QoSProfile (as get_publishers_info_by_topic reports it)."""
    return OfferedQoS(history=profile.history.name.lower(), depth=profile.depth,
                      reliability=profile.reliability.name.lower(),
                      durability=profile.durability.name.lower(),
                      deadline=_time(profile.deadline), lifespan=_time(profile.lifespan),
                      liveliness=profile.liveliness.name.lower(),
                      liveliness_lease_duration=_time(profile.liveliness_lease_duration),
                      avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


def _duration(d):
    return Duration(seconds=int(d.get("sec", 0)), nanoseconds=int(d.get("nsec", 0)))


def _policy(enum, name, default):
    return getattr(enum, str(name).upper(), default) if name not in ("", "unknown") else default


def playback_qos(offered, depth=BAG_DEPTH):
    """The QoS a player offers for a recorded topic, as rosbag2's player chooses it: the recorded
    profile in full (reliability, durability, deadline, lifespan, liveliness and its lease) when
    every recorded publisher offered the same; rosbag2's default (reliable, volatile) when the
    bag recorded none or the offers differ. History: keep last `depth`."""
    first = offered[0] if offered else None
    if first is None or any(q.to_dict() | {"depth": 0} != first.to_dict() | {"depth": 0} for q in offered):
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                          reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=_policy(ReliabilityPolicy, first.reliability, ReliabilityPolicy.RELIABLE),
        durability=_policy(DurabilityPolicy, first.durability, DurabilityPolicy.VOLATILE),
        deadline=_duration(first.deadline), lifespan=_duration(first.lifespan),
        liveliness=_policy(LivelinessPolicy, first.liveliness, LivelinessPolicy.AUTOMATIC),
        liveliness_lease_duration=_duration(first.liveliness_lease_duration))


def compatible_qos(offered, depth=RECORDER_DEPTH):
    """A QoS that matches every offer (rosbag2's adapt_request_to_offers): reliable only if all
    offers are reliable, transient local only if all are; deadlines and lifespans left default."""
    reliable = bool(offered) and all(q.reliability == "reliable" for q in offered)
    transient = bool(offered) and all(q.durability == "transient_local" for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)

