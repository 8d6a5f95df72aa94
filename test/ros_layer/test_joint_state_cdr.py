"""arm_ros.joint_state_cdr against rclpy's own (de)serialisation, and positions_from_joint_state
on what it reads: the hot path's reading and writing of JointState bytes (issue 19)."""
import random

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from arm_kinematics import RobotModel
from arm_kinematics.robot_files import SOURCE_ROOT
from arm_ros.common import JointStateError, positions_from_joint_state
from arm_ros.joint_state_cdr import FIELDS, JointStateReader, JointStateWriter, view_of_message


def random_state(rng):
    n = rng.randrange(0, 9)
    names = ["".join(rng.choice("abcdefgh_/é") for _ in range(rng.randrange(0, 12))) for _ in range(n)]
    sizes = [rng.choice((0, n)) for _ in FIELDS]
    msg = JointState(name=names, **{f: [rng.uniform(-5.0, 5.0) for _ in range(s)]
                                    for f, s in zip(FIELDS, sizes, strict=True)})
    msg.header.stamp.sec, msg.header.stamp.nanosec = rng.randrange(-2**31, 2**31), rng.randrange(2**32)
    msg.header.frame_id = "".join(rng.choice("xyz/") for _ in range(rng.randrange(0, 6)))
    return msg, sizes


def assert_view_is(view, msg):
    assert (view.sec, view.nanosec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert view.frame_id == msg.header.frame_id and view.name == tuple(msg.name)
    for field in FIELDS:
        assert getattr(view, field).tolist() == getattr(msg, field).tolist(), field


def test_reads_what_rclpy_writes_and_writes_what_rclpy_reads():
    """300 seeded messages of every size, field combination, name and frame length (padding on
    every boundary): the reader sees rclpy's fields, rclpy deserialises the writer's bytes into
    the same message; one reader for all (its names cache must not leak between layouts)."""
    rng, reader = random.Random(19), JointStateReader()
    for _ in range(300):
        msg, sizes = random_state(rng)
        assert_view_is(reader.read(serialize_message(msg)), msg)
        writer = JointStateWriter(msg.name, sizes, msg.header.frame_id)
        values = {f: np.array(getattr(msg, f)) for f, s in zip(FIELDS, sizes, strict=True) if s}
        data = writer.write(msg.header.stamp.sec, msg.header.stamp.nanosec, **values)
        assert deserialize_message(data, JointState) == msg
        assert_view_is(reader.read(data), msg)


def test_the_names_cache_follows_the_stream():
    """Same names: the cached names; other names of the same byte length: read anew."""
    reader = JointStateReader()
    a = JointStateWriter(["j1", "j2"], (2, 0, 0)).write(1, 2, position=np.array([1.0, 2.0]))
    b = JointStateWriter(["k1", "k2"], (2, 0, 0)).write(1, 3, position=np.array([3.0, 4.0]))
    assert reader.read(a).name == ("j1", "j2")
    assert reader.read(a).position.tolist() == [1.0, 2.0]
    view = reader.read(b)
    assert view.name == ("k1", "k2") and view.position.tolist() == [3.0, 4.0] and view.nanosec == 3


def test_a_message_object_reads_as_its_bytes():
    msg, _ = random_state(random.Random(3))
    assert_view_is(JointStateReader().read(msg), msg)
    assert_view_is(view_of_message(msg), msg)


def test_bytes_that_are_not_a_joint_state_are_a_value_error():
    reader = JointStateReader()
    good = serialize_message(JointState(name=["a", "b"], position=[1.0, 2.0]))
    for bad in (good[:20], good[:12] + b"\xff\xff\xff\x7f" + good[16:], b"\x00\x01\x00\x00",
                b"\x00\x00\x00\x00" + b"\x01" * 20):     # the last: big endian, rclpy's to read
        with pytest.raises(ValueError, match="not a serialized sensor_msgs/JointState"):
            reader.read(bad)


def test_the_writer_keeps_values_not_given_and_writes_in_place():
    writer = JointStateWriter(["a", "b"], (2, 2, 0))
    writer.velocity[:] = [5.0, 6.0]
    msg = deserialize_message(writer.write(0, 7, position=np.array([1.0, 2.0])), JointState)
    assert msg.position.tolist() == [1.0, 2.0] and msg.velocity.tolist() == [5.0, 6.0]
    assert msg.effort.tolist() == [] and msg.header.stamp.nanosec == 7


@pytest.fixture(scope="module")
def puma():
    return RobotModel.from_yaml(SOURCE_ROOT / "config" / "robots" / "puma560.yaml")


def test_positions_in_any_order_from_bytes_and_messages(puma):
    """positions_from_joint_state reads a view as a message: model order, another order, a
    subset (require_all=False: NaN where missing), each layout's mapping reused."""
    rng = np.random.default_rng(5)
    reader = JointStateReader()
    names = list(puma.joint_names)
    for order in (list(range(6)), [5, 0, 3, 1, 4, 2], [2, 4], [2, 4]):
        values = rng.uniform(-1.0, 1.0, len(order))
        msg = JointState(name=[names[i] for i in order], position=values.tolist())
        expected = np.full(6, np.nan)
        expected[order] = values
        for source in (msg, reader.read(serialize_message(msg))):
            np.testing.assert_array_equal(
                positions_from_joint_state(puma, source, "position", require_all=False), expected)
            if len(order) < 6:
                with pytest.raises(JointStateError, match="missing joint"):
                    positions_from_joint_state(puma, source, "position")


@pytest.mark.parametrize("names, position, message", [
    (["joint_1", "joint_1"], [1.0, 2.0], "appears twice"),
    (["joint_1", "elbow"], [1.0, 2.0], "unknown joint 'elbow'"),
    (["joint_2", "joint_1"], [1.0, float("nan")], "position of 'joint_1' is not finite"),
    ([f"joint_{i}" for i in range(1, 7)], [0.0] * 5 + [float("inf")], "position of 'joint_6' is not finite"),
    (["joint_1"], [1.0, 2.0], "position has 2 entries for 1 names"),
])
def test_bad_states_are_refused_naming_the_field(puma, names, position, message):
    msg = JointState(name=names, position=position)
    for source in (msg, JointStateReader().read(serialize_message(msg))):
        with pytest.raises(JointStateError, match=message):
            positions_from_joint_state(puma, source, "position", require_all=False)
