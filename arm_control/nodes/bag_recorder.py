"""bag_recorder: record topics into an MCAP bag in rosbag2 Jazzy's layout (node ``bag_recorder``).

Subscribes every topic (or those of `topics`; minus the `exclude` regex), including topics that
appear later, with a QoS compatible with all its publishers (reliable and transient-local ones
such as /robot_description and /tf_static get what they offer), and stores the serialized bytes
as received: log time = the DDS receive time, publish time = the source timestamp. ``~/stop``
(std_srvs/Trigger), SIGINT and SIGTERM end it with a complete, indexed bag. ``~/status``
(diagnostic_msgs/DiagnosticStatus, transient local, not recorded) gives, every STATUS_PERIOD
while they change, per topic the messages recorded (key: the topic) and the writers the
recorder's reader has matched (key: "<topic> writers"). What a writer sends before that match is
lost to the recorder (a volatile reader is not sent the past), so a client can wait for it before
it starts what is to be recorded. The bag format is
arm_control.bag (pure); this node only subscribes and hands bytes over.
"""
# ruff: noqa: E402 - the stop handlers below come before the imports they guard
import os
import signal
import sys


def _stopped_while_importing(signum, frame):
    # Ctrl-C / SIGTERM while Python imports rclpy (the first ~0.5 s): one line, no traceback,
    # nothing created yet, so the process ends at once (an exception raised here could land in
    # a C extension's initialisation, which turns it into an ImportError with a traceback).
    # main() hands the signals back before the node starts.
    print(f"[bag_recorder] stopped by {signal.Signals(signum).name} during start-up: nothing was "
          "recorded, no bag written", flush=True)
    os._exit(128 + signum)


if os.path.basename(sys.argv[0] if sys.argv else "") == "bag_recorder":    # the executable only
    for _signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(_signum, _stopped_while_importing)

import re
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.node import Node
from std_srvs.srv import Trigger

from arm_control.bag.definitions import UnknownTypeError
from arm_control.bag.metadata import BagError
from arm_control.bag.output_path import bag_output_path
from arm_control.bag.type_build import use_prefix
from arm_control.bag.writer import BagWriter, remove_empty_bag
from arm_control.bag.writer_process import BagWriterProcess, set_realtime_priority
from arm_control.nodes.bag_recorder_parameters import PARAMETERS
from arm_control.ros.bag_qos import compatible_qos, message_class, offered_qos
from arm_ros.common import LATCHED, declare_parameters, run_node

STATUS_PERIOD = 0.25        # s


def _stop_signal(error):
    """The signal a start-up exception stands for (Ctrl-C's KeyboardInterrupt, run_node's
    StartupInterrupted(signum)), or None for any other error."""
    if isinstance(error, KeyboardInterrupt):
        return signal.SIGINT
    if type(error).__name__ == "StartupInterrupted":
        return signal.Signals(error.args[0] if error.args else signal.SIGINT)
    return None


class BagRecorder(Node):
    exit_code = 0       # 1 once recording failed after start-up

    def __init__(self):
        self.writer = None
        try:
            super().__init__("bag_recorder")
            self._construct()
        except BaseException as e:
            if self.writer is not None:
                self._abort_start()
            stop = _stop_signal(e)
            if stop is None and not rclpy.ok():
                # rclpy's SIGTERM handler shut the context down and construction failed on it
                stop = signal.SIGTERM
            if stop is None:
                raise
            # one line and 128 + the signal: a caller (bringup) must not take this for a run
            print(f"[bag_recorder] stopped by {stop.name} during start-up: nothing was recorded, "
                  "no bag written", flush=True)
            raise SystemExit(128 + stop) from None

    def _construct(self):
        p = declare_parameters(self, PARAMETERS)
        output = p.output
        topics = p.topics
        exclude = p.exclude
        compression = p.compression
        max_size = p.max_bag_size
        max_duration = p.max_bag_duration
        self.discovery_period = p.discovery_period
        progress_period = p.progress_period
        self.drain = p.drain
        in_child = p.writer_process
        priority = p.realtime_priority
        self.wanted = {t for t in topics if t}
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as e:
            raise ValueError(f"parameter 'exclude' is not a regular expression: {e}") from None
        output = bag_output_path(output, p.output_root)     # ValueError naming the field
        use_prefix(p.type_prefix)       # before the writer process starts: it inherits it
        options = dict(compression=compression, max_bag_size=max_size, max_bag_duration=max_duration)
        if in_child:
            self.writer = BagWriterProcess(output, realtime_priority=priority, **options)   # BagError: exit 2
        else:
            self.writer = BagWriter(output, **options)
        self._start(priority, progress_period)

    def _abort_start(self):
        """A stop (or a failure) before the node ran: no bag is left behind. The writer finishes
        what it created and, nothing being recorded yet, the empty directory is removed."""
        self.stopped = True
        try:
            self.writer.close()
        finally:
            remove_empty_bag(self.writer.directory)

    def _start(self, priority, progress_period):
        refused = set_realtime_priority(priority, all_threads=True)   # DDS threads included
        if refused:
            self.get_logger().warn(f"realtime_priority {priority} refused ({refused}); normal scheduling")
        self.subscriptions_by_topic = {}
        self.status_published = None
        self.refused = set()
        self.stopped = False
        self.started = time.monotonic()
        self.last_progress = (self.started, 0)
        self.create_service(Trigger, "~/stop", self.on_stop)
        self.status_pub = self.create_publisher(DiagnosticStatus, "~/status", LATCHED)
        self.refused.add(self.status_pub.topic_name)       # not recorded: it describes the recording
        self.create_timer(STATUS_PERIOD, self.publish_status)
        self.create_timer(self.discovery_period, self.discover)
        # batches to the writer process and chunks to disk, also when the topics go quiet
        self.create_timer(0.02, self.flush)
        if progress_period > 0:
            self.create_timer(progress_period, self.progress)
        self.get_logger().info(f"recording to {self.writer.directory} "
                               f"({'all topics' if not self.wanted else ', '.join(sorted(self.wanted))})")
        self.discover()

    # ---- discovery ----------------------------------------------------------------------------
    def discover(self):
        if self.stopped:
            return
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or topic in self.refused:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            if not self.wanted and self.exclude is not None and self.exclude.search(topic):
                continue
            self.subscribe(topic, types)

    def subscribe(self, topic, types):
        if len(types) > 1:
            self.get_logger().warn(f"{topic} has several types ({', '.join(types)}); recording {types[0]}")
        type_name = types[0]
        infos = [i for i in self.get_publishers_info_by_topic(topic) if i.topic_type == type_name]
        if not infos:
            return                          # only subscribers so far: wait for a publisher
        offered = [offered_qos(i.qos_profile) for i in infos]
        hashes = {str(i.topic_type_hash) for i in infos} - {"INVALID"}
        try:
            msg_type = message_class(type_name)
            self.writer.add_topic(topic, type_name, offered, min(hashes) if hashes else None)
        except UnknownTypeError as e:
            self.refused.add(topic)
            self.get_logger().error(f"not recording {topic}: {e}")
            return
        holder = []
        sub = self.create_subscription(msg_type, topic, self._make_callback(topic, holder),
                                       compatible_qos(offered), raw=True)
        holder.append(sub)
        self.subscriptions_by_topic[topic] = sub
        self.get_logger().info(f"recording {topic} [{type_name}] "
                               f"({offered[0].reliability}, {offered[0].durability})")

    def _make_callback(self, topic, holder):
        """The subscription callback; with `drain` it also takes what else is queued, which saves
        the executor's wait-set round trip per message (the cost that bounds rclpy's rate)."""
        write = self.writer.write

        def on_message(data, info):
            if self.stopped:
                return
            try:
                write(topic, data, info["received_timestamp"], info["source_timestamp"])
                if self.drain:
                    self._take_queued(topic, holder[0])
            except (BagError, OSError) as e:
                self.fail(e)
        return on_message

    def _take_queued(self, topic, subscription):
        """Write every message DDS holds for this subscription that no callback took yet."""
        handle, msg_type, write = subscription.handle, subscription.msg_type, self.writer.write
        while True:
            with handle:
                taken = handle.take_message(msg_type, True)
            if taken is None:
                return
            data, info = taken
            write(topic, data, info["received_timestamp"], info["source_timestamp"])

    def flush(self):
        try:
            self.writer.flush_if_due()
        except (BagError, OSError) as e:
            self.fail(e)

    def fail(self, error):
        """The bag cannot be written any more (writer process gone, disk full): say so, end."""
        if self.stopped:
            return
        self.stopped = True
        BagRecorder.exit_code = 1
        self.get_logger().error(f"recording stopped: {error}")
        rclpy.try_shutdown(context=self.context)

    # ---- status, progress and stopping -------------------------------------------------------
    def publish_status(self):
        if self.stopped:
            return
        counts = self.writer.topic_message_counts()
        writers = {topic: sub.get_publisher_count() for topic, sub in self.subscriptions_by_topic.items()}
        if (counts, writers) == self.status_published:
            return
        self.status_published = counts, writers
        values = []
        for topic in sorted(counts):
            values += [KeyValue(key=topic, value=str(counts[topic])),
                       KeyValue(key=f"{topic} writers", value=str(writers.get(topic, 0)))]
        self.status_pub.publish(DiagnosticStatus(
            level=DiagnosticStatus.OK, name="bag_recorder",
            message=f"recording {len(counts)} topics, {sum(counts.values())} messages", values=values))

    def progress(self):
        now, count = time.monotonic(), self.writer.message_count
        t0, c0 = self.last_progress
        self.last_progress = (now, count)
        self.get_logger().info(f"recorded {count} messages, {self.writer.payload_bytes / 1e6:.2f} MB "
                               f"of messages, "
                               f"{(count - c0) / max(now - t0, 1e-9):.0f} msg/s, "
                               f"{len(self.subscriptions_by_topic)} topics")

    def finish(self):
        """Close the bag once: complete, indexed file and metadata.yaml."""
        if self.stopped:
            return      # done already, or failed (then fail() said why)
        self.stopped = True
        for topic, sub in self.subscriptions_by_topic.items():
            # what DDS received (and acknowledged to the publishers) while the callbacks were
            # behind: recorded too, not dropped with the subscription (it still works after a
            # SIGINT has shut the context down)
            try:
                self._take_queued(topic, sub)
            except (RuntimeError, BagError, OSError) as e:
                print(f"[bag_recorder] {topic}: messages still queued at the stop not recorded ({e})",
                      flush=True)
            self.destroy_subscription(sub)
        self.writer.close()
        # print, not the logger: at SIGINT the context (and /rosout) is already gone
        print(f"[bag_recorder] bag complete: {self.writer.directory}, {self.writer.message_count} "
              f"messages in {len(self.writer.files)} file(s)", flush=True)

    def on_stop(self, request, response):
        self.finish()
        response.success = True
        response.message = f"{self.writer.message_count} messages in {self.writer.directory}"
        # answer first, then end the process
        self.create_timer(1.0, lambda: rclpy.try_shutdown(context=self.context))
        return response

    def destroy_node(self):
        self.finish()
        super().destroy_node()


def main(args=None):
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        run_node(BagRecorder, args, PARAMETERS)
    except BagError as e:               # output exists or cannot be created
        print(f"[bag_recorder] cannot start: {e}", flush=True)
        raise SystemExit(2) from None
    if BagRecorder.exit_code:
        raise SystemExit(BagRecorder.exit_code)


if __name__ == "__main__":
    main()
