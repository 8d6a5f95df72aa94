"""bag_player: play an MCAP bag (directory or single .mcap) back onto ROS (node ``bag_player``).

Publishes the recorded bytes with each topic's recorded QoS (reliable / transient local only if
every recorded publisher offered it), on the original timing scaled by `rate`, from
`start_offset` s into the bag, once or in a `loop`; `topics` selects, `remap` renames
('/from:=/to'); `clock` publishes /clock (rosgraph_msgs/Clock) at `clock_rate`. ``~/pause``,
``~/resume``, ``~/step`` (std_srvs/Trigger) control it; a progress line reports what was sent.
Scheduling is arm_control.bag.playback (pure); the publishing runs in its own thread so the
services stay responsive. `timing_report` writes publish-time errors for the benchmark.
"""
import gc
import json
import sys
import threading
import time

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from arm_control.bag.definitions import UnknownTypeError
from arm_control.bag.metadata import BagError
from arm_control.bag.playback import PlaybackClock, ReadAhead
from arm_control.bag.reader import BagReader
from arm_control.bag.type_build import use_prefix
from arm_control.bag.writer_process import set_realtime_priority
from arm_control.nodes.bag_player_parameters import PARAMETERS, parse_remaps, unplayable_line
from arm_control.ros.bag_qos import message_class, playback_qos
from arm_ros.common import declare_parameters, run_node

GIL_SWITCH_INTERVAL = 0.0002  # s
ACK_TIMEOUT = 10.0      # s: how long the end of a bag waits for reliable subscribers' acks


class BagPlayer(Node):
    def __init__(self):
        super().__init__("bag_player")
        p = declare_parameters(self, PARAMETERS)
        path = p.bag
        self.rate = p.rate
        self.loop = p.loop
        clock = p.clock
        clock_rate = p.clock_rate
        topics = p.topics
        remaps = p.remap
        self.start_offset = p.start_offset
        self.delay = p.delay
        start_paused = p.start_paused
        progress_period = p.progress_period
        self.realtime_priority = p.realtime_priority
        self.timing_report = p.timing_report
        if not path:
            raise ValueError("parameter 'bag' is required: a bag directory or an .mcap file")
        self.reader = BagReader(path)          # BagError names the file
        remap = parse_remaps([r for r in remaps if r])
        wanted = {t for t in topics if t}
        unknown = wanted - set(self.reader.channels)
        if unknown:
            raise ValueError(f"parameter 'topics': {', '.join(sorted(unknown))} not in the bag "
                             f"(it has {', '.join(sorted(self.reader.channels))})")
        use_prefix(p.type_prefix)       # types built from bags: after the installed ones
        self.publishers_by_topic = {}
        missing, foreign = {}, {}       # type -> its topics not installed; topic -> format
        for topic, channel in sorted(self.reader.channels.items()):
            if wanted and topic not in wanted:
                continue
            if channel.message_encoding != "cdr":
                foreign[topic] = channel.message_encoding
                continue
            try:
                msg_type = message_class(channel.type)
            except UnknownTypeError:
                missing.setdefault(channel.type, []).append(topic)
                continue
            qos = playback_qos(channel.offered_qos_profiles)
            self.publishers_by_topic[topic] = self.create_publisher(msg_type, remap.get(topic, topic), qos)
        if missing or foreign:
            what = unplayable_line(missing, foreign, path)
            if not self.publishers_by_topic:
                raise ValueError(f"nothing of {path} can be played: {what}")
            if not p.skip_missing_types:
                raise ValueError(f"{what}; or play the others with -p skip_missing_types:=true")
            self.get_logger().warn(f"skipping them: {what}")
        if not self.publishers_by_topic:
            raise ValueError(f"{path}: no topic of the bag can be played")
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if clock else None
        self.schedule = PlaybackClock(self.reader.start_ns, self.rate, self.start_offset)
        if start_paused:
            self.schedule.pause()
        self.sent = 0
        self.playing = False                     # /clock runs only while the bag plays
        self.errors_s = []              # lateness of each scheduled publish, s
        self.wake_errors_s = []         # the same, taken just before publish()
        self.stopping = threading.Event()
        for name, handler in (("pause", self.on_pause), ("resume", self.on_resume), ("step", self.on_step)):
            self.create_service(Trigger, f"~/{name}", handler)
        if clock:
            self.create_timer(1.0 / clock_rate, self.publish_clock)
        if progress_period > 0:
            self.create_timer(progress_period, self.progress)
        self.thread = threading.Thread(target=self.play, daemon=True)
        self.thread.start()

    # ---- playing -------------------------------------------------------------------------------
    def play(self):
        # only this thread: the OS wakes it on time even when the cores are busy
        refused = set_realtime_priority(self.realtime_priority)
        if refused:
            self.get_logger().warn(f"realtime_priority {self.realtime_priority} refused ({refused}); "
                                   "playing with normal scheduling")
        time.sleep(self.delay)
        # What made messages late besides a busy machine (bench/bench_bags.py): a full garbage
        # collection walks every object of rclpy and numpy (tens of ms on a loaded core): the
        # objects of the start-up are frozen out of it; a thread waking from its sleep waits
        # for the GIL up to the switch interval (5 ms by default) while the read-ahead thread
        # parses a chunk: 0.2 ms here.
        gc.freeze()
        sys.setswitchinterval(GIL_SWITCH_INTERVAL)
        topics = list(self.publishers_by_topic)
        start_ns = self.schedule.origin_ns
        first = True
        while not self.stopping.is_set():
            # from the start: every message, also one logged before the summary's start time
            # (rosbag2's convert_a has one; a start_time filter dropped it)
            skip_to = start_ns if start_ns > self.reader.start_ns else None
            messages = ReadAhead(self.reader.messages(topics=topics, start_ns=skip_to))
            try:
                if not (first and self.schedule.paused):
                    self.schedule.restart(start_ns)      # the delay and the priming are not late
                first = False
                self.playing = True         # /clock from now on: the schedule has started
                if not self._publish_all(messages):
                    return
            finally:
                messages.stop()
            if not self.loop:
                break
            start_ns = self.reader.start_ns
        self.finish()

    def _publish_all(self, messages):
        """Publish each message at its time; False when the player is stopping. Lateness of a
        message = when its publish() returned minus when it was due (a stepped one has none)."""
        now = time.monotonic
        for topic, data, log_ns, _ in messages:
            how = self._wait_for(log_ns)
            if how is None:
                return False
            woke = now()
            self.publishers_by_topic[topic].publish(data)    # the recorded bytes, not re-serialized
            if how == "scheduled":
                due = self.schedule.due(log_ns)
                self.errors_s.append(now() - due)
                self.wake_errors_s.append(woke - due)
            self.sent += 1
        return True

    def _wait_for(self, log_ns):
        """Block until the message is due ('scheduled') or stepped ('stepped'); None when the
        player is stopping."""
        while not self.stopping.is_set():
            if self.schedule.paused:
                if self.schedule.take_step(log_ns):
                    return "stepped"
                time.sleep(0.005)
                continue
            if self.schedule.wait_until(self.schedule.due(log_ns), self.stopping.is_set):
                return "scheduled"
        return None

    def finish(self):
        self.playing = False
        p50, p99 = self.timing()
        print(f"[bag_player] played {self.sent} messages; timing error p50 {p50 * 1e3:.3f} ms, "
              f"p99 {p99 * 1e3:.3f} ms", flush=True)
        if self.timing_report:
            with open(self.timing_report, "w") as f:
                json.dump({"sent": self.sent, "p50_s": p50, "p99_s": p99, "errors_s": self.errors_s,
                           "wake_errors_s": self.wake_errors_s}, f)
        # reliable subscribers get the last messages (a burst can be seconds behind) before the
        # publishers go: wait until each has acknowledged everything, at most ACK_TIMEOUT each
        deadline = time.monotonic() + ACK_TIMEOUT
        for publisher in self.publishers_by_topic.values():
            left = max(0.0, deadline - time.monotonic())
            try:
                publisher.wait_for_all_acked(Duration(seconds=left))
            except Exception:  # noqa: BLE001 - the context went down meanwhile (SIGINT): end anyway
                break
        time.sleep(0.2)
        rclpy.try_shutdown(context=self.context)

    def timing(self):
        if not self.errors_s:
            return 0.0, 0.0
        a = np.asarray(self.errors_s)
        return float(np.percentile(a, 50)), float(np.percentile(a, 99))

    def publish_clock(self):
        if not self.playing:
            return
        msg = Clock()
        sec, nsec = divmod(self.schedule.bag_time_ns(), 1_000_000_000)
        msg.clock.sec, msg.clock.nanosec = sec, nsec
        self.clock_pub.publish(msg)

    def progress(self):
        p50, p99 = self.timing()
        state = "paused" if self.schedule.paused else "playing"
        elapsed = (self.schedule.bag_time_ns() - self.reader.start_ns) * 1e-9
        self.get_logger().info(f"{state}: {self.sent} messages sent, bag time {elapsed:.2f} s of "
                               f"{(self.reader.end_ns - self.reader.start_ns) * 1e-9:.2f} s, timing "
                               f"error p50 {p50 * 1e3:.3f} ms p99 {p99 * 1e3:.3f} ms")

    # ---- services ------------------------------------------------------------------------------
    def on_pause(self, request, response):
        self.schedule.pause()
        response.success, response.message = True, f"paused after {self.sent} messages"
        return response

    def on_resume(self, request, response):
        self.schedule.resume()
        response.success, response.message = True, f"resumed after {self.sent} messages"
        return response

    def on_step(self, request, response):
        if not self.schedule.paused:
            response.success, response.message = False, "not paused: ~/pause first"
            return response
        before = self.sent
        self.schedule.step()
        deadline = time.monotonic() + 1.0
        while self.sent == before and time.monotonic() < deadline and self.thread.is_alive():
            time.sleep(0.001)
        response.success = self.sent > before
        response.message = f"{self.sent} messages sent" if response.success else "nothing left to play"
        return response

    def destroy_node(self):
        self.stopping.set()
        if self.thread.is_alive() and self.thread is not threading.current_thread():
            self.thread.join(timeout=2.0)
        self.reader.close()
        super().destroy_node()


def main(args=None):
    try:
        run_node(BagPlayer, args, PARAMETERS)
    except BagError as e:               # missing, truncated or foreign file
        print(f"[bag_player] cannot start: {e}", flush=True)
        raise SystemExit(2) from None


if __name__ == "__main__":
    main()
