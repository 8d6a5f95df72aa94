"""The player's read-ahead (arm_control.bag.playback.ReadAhead, no ROS): the same messages in
the same order, no more held than its bounds, the reader's error raised to the consumer, and a
stop that ends its thread."""
import threading

import pytest

from arm_control.bag.playback import ReadAhead


def numbered(n, size=10, held=None):
    for i in range(n):
        if held is not None:
            held.append(i)
        yield f"/t{i % 3}", bytes(size), 10**18 + i, 10**18 + i


def test_same_messages_same_order_and_all_of_a_small_bag_read_before_playing():
    source = list(numbered(500))
    read = []
    ahead = ReadAhead(numbered(500, held=read))
    assert len(read) == 500                     # under both bounds: read before the first is due
    assert list(ahead) == source
    ahead.stop()


def test_a_large_bag_is_held_within_the_bounds_while_it_plays():
    read = []
    ahead = ReadAhead(numbered(10_000, held=read), max_bytes=10**9, max_messages=100)
    assert len(read) == 100
    most_ahead = 0
    for taken, message in enumerate(ahead, start=1):
        assert message[2] == 10**18 + taken - 1
        most_ahead = max(most_ahead, len(read) - taken)
    assert taken == 10_000 and most_ahead <= 101
    ahead = ReadAhead(numbered(10_000, size=1000), max_bytes=50_000)
    assert len(ahead.buffer) == 50 and sum(1 for _ in ahead) == 10_000


def test_a_reader_error_reaches_the_consumer_after_the_messages_before_it():
    def failing():
        yield from numbered(5)
        raise ValueError("chunk 2: CRC mismatch")
    ahead = ReadAhead(failing())
    got = []
    with pytest.raises(ValueError, match="CRC mismatch"):
        for message in ahead:
            got.append(message)
    assert len(got) == 5


def test_stop_ends_the_reader_thread_of_a_bag_not_played_to_its_end():
    ahead = ReadAhead(numbered(1_000_000), max_messages=1000)
    next(ahead)
    ahead.stop()
    assert not ahead.thread.is_alive()
    assert "bag_read_ahead" not in {t.name for t in threading.enumerate()}
