"""bag_player: play an MCAP bag (directory or single .mcap) back onto ROS (node ``bag_player``).

Publishes the recorded bytes with each topic's recorded QoS (reliable / transient local only if
every recorded publisher offered it), on the original timing scaled by `rate`, from
`start_offset` s into the bag, once or in a `loop`; `topics` selects, `remap` renames
('/from:=/to'); `clock` publishes /clock (rosgraph_msgs/Clock) at `clock_rate`. ``~/pause``,
``~/resume``, ``~/step`` (std_srvs/Trigger) control it; a progress line reports what was sent.
Scheduling is arm_control.bag.playback (pure); the publishing runs in its own thread so the
services stay responsive. `timing_report` writes publish-time errors for the benchmark.
"""
import json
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
from arm_control.bag.playback import PlaybackClock
from arm_control.bag.reader import BagReader
from arm_control.bag.type_build import use_prefix
from arm_control.bag.writer_process import set_realtime_priority
from arm_control.ros.bag_qos import message_class, playback_qos
from arm_ros.common import Parameter, declare_parameters, run_node

ACK_TIMEOUT = 10.0      # s: how long the end of a bag waits for reliable subscribers' acks


def unplayable_line(missing, foreign, path):
    """One line: the topics that cannot be played, why, and how to get them played.
    missing: {type: [topics]} not installed; foreign: {topic: format} not in CDR."""
    parts = [f"{t} is not installed ({', '.join(topics)})" for t, topics in sorted(missing.items())]
    parts += [f"{t} is in serialization format {f!r} (only CDR is played)"
              for t, f in sorted(foreign.items())]
    how = f"; build the missing types from the bag's own definitions with `arm-bag types {path}`" \
        if missing else ""
    return f"{sum(map(len, missing.values())) + len(foreign)} topic(s) cannot be played: " \
        f"{'; '.join(parts)}{how}"


def parse_remaps(entries):
    remaps = {}
    for entry in entries:
        source, sep, target = entry.partition(":=")
        if not sep or not source.startswith("/") or not target.startswith("/"):
            raise ValueError(f"parameter 'remap': {entry!r} is not of the form '/from:=/to'")
        remaps[source] = target
    return remaps


PARAMETERS = (
    Parameter("bag", "", "Bag directory or .mcap file to play", read_only=True),
    Parameter("rate", 1.0, "Playback speed factor", "", 0.001, 1000.0, read_only=True),
    Parameter("loop", False, "Start again at the end", read_only=True),
    Parameter("clock", False, "Publish /clock with the bag time", read_only=True),
    Parameter("clock_rate", 100.0, "Rate of /clock", "Hz", 1.0, 1000.0, read_only=True),
    Parameter("topics", [""], "Topics to play; [''] = all", read_only=True),
    Parameter("remap", [""], "Topic renames '/from:=/to'", read_only=True),
    Parameter("start_offset", 0.0, "Start this far into the bag", "s", 0.0, 1e9, read_only=True),
    Parameter("delay", 0.0,
              "Wait this long after start-up before playing (lets subscribers match)",
              "s", 0.0, 3600.0, read_only=True),
    Parameter("start_paused", False, "Start paused (use ~/resume or ~/step)", read_only=True),
    Parameter("progress_period", 1.0, "Progress line period; 0 = none", "s", 0.0, 3600.0, read_only=True),
    Parameter("realtime_priority", 0,
              "SCHED_FIFO priority of the publishing thread (needs CAP_SYS_NICE); 0 = normal "
              "scheduling",
              "", 0, 99, read_only=True),
    Parameter("type_prefix", "",
              "Where `arm-bag types` built the bag's types that are not installed ('' = "
              "$ARM_BAG_TYPES or ~/.cache/arm_suite/bag_types)",
              read_only=True),
    Parameter("skip_missing_types", False,
              "Play the topics whose type is installed and skip the others (default: refuse "
              "to start, naming them)",
              read_only=True),
    Parameter("timing_report", "",
              "Write publish-time errors (JSON) to this file at the end; '' = no file",
              read_only=True),
)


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
        self.errors_s = []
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
        topics = list(self.publishers_by_topic)
        start_ns = self.schedule.origin_ns
        if not self.schedule.paused:
            self.schedule.restart(start_ns)      # the delay is not part of the schedule
        self.playing = True
        while not self.stopping.is_set():
            for topic, data, log_ns, _ in self.reader.messages(topics=topics, start_ns=start_ns):
                how = self._wait_for(log_ns)
                if how is None:
                    return
                self.publishers_by_topic[topic].publish(data)
                if how == "scheduled":         # a stepped message has no schedule to miss
                    self.errors_s.append(time.monotonic() - self.schedule.due(log_ns))
                self.sent += 1
            if not self.loop:
                break
            start_ns = self.reader.start_ns
            self.schedule.restart(start_ns)
        self.finish()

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
                json.dump({"sent": self.sent, "p50_s": p50, "p99_s": p99,
                           "errors_s": self.errors_s}, f)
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
