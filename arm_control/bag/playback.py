"""The player's schedule, no ROS inside: when each recorded message is due on the wall clock.

A message logged at t (bag time, ns) is due at
    wall_start + (t - bag_start - start_offset) / rate
on a monotonic clock; pausing shifts wall_start by the time spent paused, so resuming goes on
where it stopped; a step while paused releases exactly one message. Looping starts the bag
again once the last message is out, so the loop period is the bag's duration over the rate.
"""
import collections
import threading
import time

# Messages read ahead of the schedule, at most this many bytes of them: an MCAP chunk is parsed
# whole (256 KB of messages: milliseconds of Python), which in the publishing loop made every
# message after a chunk boundary late. As much as this is read before the first message is due
# (a bag this small is then never read while it plays); the rest of a larger bag by a thread of
# its own, refilling once half of it has gone, so memory stays bounded on a bag of any size.
READ_AHEAD_BYTES = 32 * 1024 * 1024
READ_AHEAD_MESSAGES = 100_000       # and as many messages (a small one costs ~200 B of Python)
# s before a deadline that the player stops sleeping and spins on the clock: a Linux sleep
# overshoots by ~0.1 ms; a wider window buys nothing against preemption and costs a core at 1 kHz
SPIN_WINDOW = 0.0005


class PlaybackClock:
    def __init__(self, bag_start_ns, rate=1.0, start_offset=0.0, now=time.monotonic):
        if not rate > 0.0:
            raise ValueError(f"rate must be > 0, got {rate}")
        if start_offset < 0.0:
            raise ValueError(f"start_offset must be >= 0 s, got {start_offset}")
        self.now = now
        self.rate = rate
        self.origin_ns = bag_start_ns + int(start_offset * 1e9)
        self.wall_start = now()
        self.paused_at = None
        self.steps = 0

    def restart(self, bag_start_ns):
        """Next loop: the first message is due now."""
        self.origin_ns = bag_start_ns
        self.wall_start = self.now()

    def due(self, log_time_ns):
        """Monotonic time at which a message logged at log_time_ns is to be published."""
        return self.wall_start + (log_time_ns - self.origin_ns) * 1e-9 / self.rate

    def bag_time_ns(self):
        """The bag time being played (what /clock carries)."""
        now = self.paused_at if self.paused_at is not None else self.now()
        return self.origin_ns + int((now - self.wall_start) * self.rate * 1e9)

    @property
    def paused(self):
        return self.paused_at is not None

    def pause(self):
        if self.paused_at is None:
            self.paused_at = self.now()

    def resume(self):
        if self.paused_at is not None:
            self.wall_start += self.now() - self.paused_at
            self.paused_at = None

    def step(self):
        """While paused, allow one message out now (its time becomes the paused position)."""
        if self.paused_at is not None:
            self.steps += 1

    def take_step(self, log_time_ns):
        """Consume a step for the message at log_time_ns; the schedule moves to its time."""
        if self.steps <= 0:
            return False
        self.steps -= 1
        self.wall_start = self.paused_at - (log_time_ns - self.origin_ns) * 1e-9 / self.rate
        return True

    def wait_until(self, deadline, should_stop=lambda: False, max_sleep=0.05):
        """Sleep, then spin the last SPIN_WINDOW, until `deadline`; False if paused or stopped."""
        while True:
            if self.paused_at is not None or should_stop():
                return False
            remaining = deadline - self.now()
            if remaining <= 0.0:
                return True
            if remaining > SPIN_WINDOW:
                time.sleep(min(max_sleep, remaining - SPIN_WINDOW))


class ReadAhead:
    """Iterate `messages` ((topic, data, log_ns, publish_ns) tuples) with up to max_bytes of
    them read ahead (all of that before it returns; the rest by a reader thread). `stop()` ends
    the thread (also when the consumer stops early)."""

    def __init__(self, messages, max_bytes=READ_AHEAD_BYTES, max_messages=READ_AHEAD_MESSAGES):
        self.messages = iter(messages)
        self.buffer = collections.deque()
        self.buffered_bytes = 0
        self.max_bytes = max_bytes
        self.max_messages = max_messages
        self.done = False
        self.error = None
        self.stopping = False
        self.cond = threading.Condition()
        while not self._full() and self._read_one():
            pass
        self.thread = threading.Thread(target=self._fill, name="bag_read_ahead", daemon=True)
        self.thread.start()

    def _full(self, half=False):
        share = 2 if half else 1
        return self.buffered_bytes * share >= self.max_bytes or len(self.buffer) * share >= self.max_messages

    def _read_one(self):
        try:
            item = next(self.messages)
        except StopIteration:
            item = None
        except Exception as e:  # noqa: BLE001 - handed to the consumer, raised there
            self.error, item = e, None
        with self.cond:
            if item is None:
                self.done = True
            else:
                self.buffer.append(item)
                self.buffered_bytes += len(item[1])
            self.cond.notify_all()
        return item is not None

    def _fill(self):
        while not self.done:
            with self.cond:
                if self._full():                # wait until half has gone
                    while self._full(half=True) and not self.stopping:
                        self.cond.wait(0.1)
                if self.stopping:
                    return
            if not self._read_one():
                return

    def __iter__(self):
        return self

    def __next__(self):
        with self.cond:
            while not self.buffer and not self.done:
                self.cond.wait(0.1)
            if self.buffer:
                item = self.buffer.popleft()
                self.buffered_bytes -= len(item[1])
                self.cond.notify_all()
                return item
        if self.error is not None:
            raise self.error
        raise StopIteration

    def stop(self):
        with self.cond:
            self.stopping = True
            self.cond.notify_all()
        if self.thread is not threading.current_thread():
            self.thread.join(timeout=2.0)
