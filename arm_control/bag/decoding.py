"""Decoders of a bag's messages from each channel's own schema, as a reader without ROS does.

mcap_ros2 decodes ``ros2msg`` schemas of message types. What rosbag2 writes beside them is
made decodable here: a service event's schema is the ``.srv`` text (request ``---`` response,
Jazzy also puts a ``SRV: pkg/srv/Type`` line first), turned into the ``Type_Event`` message rosidl
generates (info, request[<=1], response[<=1]); an empty schema (rosbag2 writes one for action
types) is taken from the installed definitions when there are any. A channel in another
serialization format than CDR is refused with one line naming the topic and the format.
"""
import re

from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory

from arm_control.bag.definitions import DELIMITER, SCHEMA_ENCODING, UnknownTypeError, schema, split_type_name
from arm_control.bag.metadata import BagError

# service_msgs/msg/ServiceEventInfo and builtin_interfaces/msg/Time of Jazzy, fields only, so a
# service event decodes where no ROS is installed.
SERVICE_EVENT_INFO = ("uint8 event_type\nbuiltin_interfaces/Time stamp\nchar[16] client_gid\n"
                      "int64 sequence_number\n")
TIME = "int32 sec\nuint32 nanosec\n"
SRV_LINE = re.compile(r"^=+\nSRV: \S+\n")
# rosidl's generated names (Type_Request, Type_FeedbackMessage) break mcap_ros2's name rule
# (^[A-Z][A-Za-z0-9]*$) and its two-part names: decoded as pkg/NameWithoutUnderscores.
GENERATED_NAME = re.compile(
    r"\b([a-zA-Z0-9_]+/)(?:(?:msg|srv|action)/)?([A-Z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)+)\b")


# ROS 2's `char` and `byte` are unsigned octets (uint8); mcap_ros2 would read them signed.
CHAR_FIELD = re.compile(r"^([ \t]*)(?:char|byte)(?=[\[ \t])", flags=re.MULTILINE)


def _decodable_names(text):
    text = CHAR_FIELD.sub(r"\1uint8", text)
    return GENERATED_NAME.sub(lambda m: m.group(1) + m.group(2).replace("_", ""), text)


def _block(name, text):
    return "\n" + DELIMITER + f"MSG: {name}\n" + text


def service_event_schema(type_name, text):
    """The ros2msg text of `pkg/srv/Type_Event` from rosbag2's service schema (.srv text first,
    then its dependencies as MSG blocks)."""
    package, name = split_type_name(type_name)
    base = f"{package}/{name[:-len('_Event')]}"
    text = SRV_LINE.sub("", text, count=1)
    srv, _, deps = text.partition("\n" + DELIMITER)
    parts = re.split(r"^---[ \t]*$", srv, maxsplit=1, flags=re.MULTILINE)
    request, response = (parts + [""])[:2]
    return ("service_msgs/ServiceEventInfo info\n"
            f"{base}_Request[<=1] request\n{base}_Response[<=1] response\n"
            + _block("service_msgs/ServiceEventInfo", SERVICE_EVENT_INFO)
            + _block("builtin_interfaces/Time", TIME)
            + _block(f"{base}_Request", request.strip("\n") + "\n")
            + _block(f"{base}_Response", response.strip("\n") + "\n")
            + ("\n" + DELIMITER + deps if deps else ""))


def is_service_event(type_name):
    return "/srv/" in type_name and type_name.endswith("_Event")


def decodable_schema(topic, type_name, encoding, text):
    """(encoding, text) a decoder can read for this channel; BagError saying why not."""
    if encoding not in (SCHEMA_ENCODING, "ros2idl"):       # rosbag2's "unknown": no definition
        try:
            encoding, text = schema(type_name)         # rosbag2 left it empty: use the installed one
        except UnknownTypeError:
            raise BagError(f"topic {topic}: the bag holds no definition of {type_name} and it is "
                           "not installed here") from None
    if encoding != SCHEMA_ENCODING:
        raise BagError(f"topic {topic}: schema encoding {encoding!r} of {type_name} cannot be "
                       "decoded here (only ros2msg)")
    if is_service_event(type_name) and re.search(r"^---[ \t]*$", text, flags=re.MULTILINE):
        text = service_event_schema(type_name, text)
    return encoding, text


def decoder(topic, type_name, message_encoding, schema_encoding, schema_text):
    """A function bytes -> decoded message for one channel; BagError (one line) when the
    serialization format or the schema cannot be decoded."""
    if message_encoding != "cdr":
        raise BagError(f"topic {topic}: serialization format {message_encoding!r} is not supported "
                       "(only 'cdr' can be decoded)")
    text = schema_text.decode() if isinstance(schema_text, bytes) else schema_text
    encoding, text = decodable_schema(topic, type_name, schema_encoding, text)
    try:
        decode = DecoderFactory().decoder_for(message_encoding, Schema(
            id=1, name=_decodable_names(type_name), encoding=encoding, data=_decodable_names(text).encode()))
    except Exception as e:  # noqa: BLE001 - mcap_ros2 raises its own parser errors
        raise BagError(f"topic {topic}: the schema of {type_name} cannot be parsed ({e})") from None
    if decode is None:
        raise BagError(f"topic {topic}: no decoder for {message_encoding!r} / {encoding!r}")
    return decode
