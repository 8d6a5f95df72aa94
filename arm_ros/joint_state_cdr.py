"""sensor_msgs/JointState read from and written to its serialized form (CDR) directly.

On the 1 kHz loop the Python message is the dearest part of a JointState: rclpy builds one per
take by calling every field's checking setter (measured on this 2-core machine at load 19:
deserialising a 6-joint state 13 µs, filling a kept message's three arrays and serialising it
9-11 µs, against 5-8 µs to read stamp, names and arrays here and 1.5 µs to fill a kept
buffer). A subscription created with ``raw=True`` hands over the bytes, and a publisher
publishes ``bytes`` as they are, so the hot path reads the arrays straight out of the CDR and
writes its messages into a preallocated buffer.

The layout (XCDR1, as Fast DDS and Cyclone DDS write it; OMG DDS-XTypes 7.4.3): a 4-byte
encapsulation header (00 01 = little endian), then the fields, each aligned to its own size
from the end of the header: header.stamp.sec (int32), .nanosec (uint32), header.frame_id
(uint32 length with the NUL, the bytes, the NUL), name (uint32 count, then each string so),
position, velocity, effort (uint32 count, then float64 on an 8-byte boundary). Anything else
(big endian, another encapsulation) is read by rclpy's own deserialisation: never guessed at.
"""
import struct

import numpy as np
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

LITTLE_ENDIAN_CDR = b"\x00\x01"
HEADER = 4                       # bytes of the encapsulation header; offsets below are after it
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
FIELDS = ("position", "velocity", "effort")


class JointStateView:
    """The fields of one JointState the loop reads, named as the message's: sec, nanosec (the
    header's stamp), frame_id, name (a tuple of str) and position, velocity, effort (float64
    ndarrays, read-only views of the bytes, possibly empty)."""

    __slots__ = ("sec", "nanosec", "frame_id", "name", "position", "velocity", "effort")

    @property
    def stamp(self):
        return self.sec, self.nanosec


def _string(data, offset):
    """(str, offset after it) of the CDR string at `offset` (after the header), aligned first."""
    offset += -offset % 4
    length = _U32.unpack_from(data, HEADER + offset)[0]
    start = HEADER + offset + 4
    if length == 0 or start + length > len(data):
        raise ValueError("a string runs past the end of the message")
    return data[start:start + length - 1].decode(), offset + 4 + length


class JointStateReader:
    """Reads JointState CDR. The names of a stream repeat message after message: the bytes of
    the last name block are kept, and a message whose bytes there are the same reuses its names
    (one comparison instead of a string per joint)."""

    def __init__(self):
        self._names_bytes = b""          # frame_id and name block of the last message, as sent
        self._names = ((), "", 0)        # what those bytes decoded to: names, frame_id, end offset

    def read(self, data):
        """A JointStateView of `data` (bytes of a serialized JointState, or a JointState message).
        ValueError for bytes that are not one."""
        if not isinstance(data, (bytes, bytearray, memoryview)):
            return view_of_message(data)
        if data[:2] != LITTLE_ENDIAN_CDR:
            try:
                return view_of_message(deserialize_message(bytes(data), JointState))
            except RuntimeError as e:         # rclpy's RMWError: not a JointState either
                raise ValueError(f"not a serialized sensor_msgs/JointState: {e}") from None
        view = JointStateView()
        try:
            view.sec, view.nanosec = _STAMP.unpack_from(data, HEADER)
            end = self._names[2]
            if end and data[HEADER + 8:HEADER + end] == self._names_bytes:
                view.name, view.frame_id = self._names[:2]
            else:
                view.name, view.frame_id, end = self._read_names(data)
            offset = end
            for name in FIELDS:
                offset += -offset % 4
                count = _U32.unpack_from(data, HEADER + offset)[0]
                offset += 4
                if count:
                    offset += -offset % 8
                values = np.frombuffer(data, dtype="<f8", count=count, offset=HEADER + offset)
                setattr(view, name, values)
                offset += 8 * count
        except (struct.error, ValueError, UnicodeDecodeError) as e:
            raise ValueError(f"not a serialized sensor_msgs/JointState: {e}") from None
        return view

    def _read_names(self, data):
        frame_id, offset = _string(data, 8)
        offset += -offset % 4
        count = _U32.unpack_from(data, HEADER + offset)[0]
        offset += 4
        if count > len(data):
            raise ValueError(f"{count} names in {len(data)} bytes")
        names = []
        for _ in range(count):
            name, offset = _string(data, offset)
            names.append(name)
        names = tuple(names)
        self._names_bytes, self._names = bytes(data[HEADER + 8:HEADER + offset]), (names, frame_id, offset)
        return names, frame_id, offset


def view_of_message(msg):
    """A JointStateView of a JointState message (the arrays share its buffers)."""
    view = JointStateView()
    stamp = msg.header.stamp
    view.sec, view.nanosec, view.frame_id = stamp.sec, stamp.nanosec, msg.header.frame_id
    view.name = tuple(msg.name)
    for name in FIELDS:
        setattr(view, name, np.frombuffer(getattr(msg, name), dtype=float) if len(getattr(msg, name))
                else np.zeros(0))
    return view


class LazyJointState:
    """A JointState message of these bytes, deserialised by rclpy on the first read of a field:
    a callback handed one that only looks at the arrays already read (or skips the state) pays
    nothing for the message."""

    __slots__ = ("_data", "_message")

    def __init__(self, data):
        self._data, self._message = data, None

    def __getattr__(self, name):      # only for what the slots do not hold: the message's fields
        if self._message is None:
            self._message = deserialize_message(self._data, JointState)
        return getattr(self._message, name)


class JointStateWriter:
    """One JointState of fixed names and field sizes, kept serialized: ``write`` fills the stamp
    and the arrays in place and returns the bytes to publish (``publisher.publish(bytes)``).

    sizes: entries of (position, velocity, effort), each 0 or len(names)."""

    def __init__(self, names, sizes, frame_id=""):
        self.names = tuple(names)
        self.sizes = tuple(int(s) for s in sizes)
        parts, offset = bytearray(), 0

        def put(raw, align):
            nonlocal offset
            pad = -offset % align
            parts.extend(b"\x00" * pad + raw)
            offset += pad + len(raw)
            return offset - len(raw)

        stamp_at = put(b"\x00" * 8, 4)
        for text in (frame_id,):
            encoded = text.encode() + b"\x00"
            put(_U32.pack(len(encoded)) + encoded, 4)
        put(_U32.pack(len(self.names)), 4)
        for text in self.names:
            encoded = text.encode() + b"\x00"
            put(_U32.pack(len(encoded)) + encoded, 4)
        starts = []
        for size in self.sizes:
            put(_U32.pack(size), 4)
            starts.append(put(b"\x00" * (8 * size), 8) if size else offset)
        self.buffer = bytearray(LITTLE_ENDIAN_CDR + b"\x00\x00") + parts
        self._stamp_at = HEADER + stamp_at
        arrays = [np.frombuffer(self.buffer, dtype="<f8", count=size, offset=HEADER + start)
                  for size, start in zip(self.sizes, starts, strict=True)]
        # writable views into the buffer: assigning to them writes the message
        self.position, self.velocity, self.effort = arrays

    def write(self, sec, nanosec, position=None, velocity=None, effort=None):
        """The message's bytes with this stamp and these values (None: the values kept)."""
        _STAMP.pack_into(self.buffer, self._stamp_at, sec, nanosec)
        for target, values in ((self.position, position), (self.velocity, velocity), (self.effort, effort)):
            if values is not None:
                target[:] = values
        return bytes(self.buffer)
