"""What bag_recorder and bag_player share: message classes by name, QoS <-> OfferedQoS."""
import importlib

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from arm_control.bag.definitions import UnknownTypeError, split_type_name
from arm_control.bag.qos import OfferedQoS

# Subscriber/publisher history of the recorder and player: deep enough to absorb a burst (the
# recorder's callbacks can fall seconds behind the DDS thread without losing a message).
BAG_DEPTH = 10000


def message_class(type_name):
    """The Python class of 'pkg/msg/Type'; UnknownTypeError naming it when not installed."""
    package, name = split_type_name(type_name)
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise UnknownTypeError(f"message type {type_name!r} is not installed (no Python module "
                               f"{package}.msg with {name})") from None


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


def compatible_qos(offered, depth=BAG_DEPTH):
    """A QoS that matches every offer (rosbag2's adapt_request_to_offers): reliable only if all
    offers are reliable, transient local only if all are; deadlines and lifespans left default."""
    reliable = bool(offered) and all(q.reliability == "reliable" for q in offered)
    transient = bool(offered) and all(q.durability == "transient_local" for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)

