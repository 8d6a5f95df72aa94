"""BagWriterProcess: the BagWriter in a child process, fed in batches through a pipe.

Why: the mcap library's Python writer costs ~20 µs a message, the rclpy side of recording
(take + callback) about as much, and both hold the GIL. In a child process the writer runs on
the other core, so the recorder sustains about twice the rate. Same calls as BagWriter (errors
are raised in the caller, synchronously, with the same messages); messages are buffered and
sent `BATCH` at a time or when `send_pending()` is called (the recorder does it every few ms).

If the recorder dies, the child sees the pipe close and finishes the bag properly; if both die
(SIGKILL of the group, power cut) the file holds every complete chunk, as with BagWriter.
"""
import multiprocessing
import os
import signal
import sys

from arm_control.bag.definitions import full_definition
from arm_control.bag.metadata import BagError
from arm_control.bag.writer import remove_empty_bag

BATCH = 512
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def set_realtime_priority(priority, all_threads=False):
    """SCHED_FIFO `priority` for the calling thread (or every thread of the process); returns
    the OS error text when refused (needs CAP_SYS_NICE), None when done or priority is 0."""
    if not priority:
        return None
    tids = [int(t) for t in os.listdir("/proc/self/task")] if all_threads else [0]
    try:
        for tid in tids:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as e:
        return e.strerror
    return None


def _serve(conn, directory, options, priority=0):
    from arm_control.bag.writer import BagWriter
    # Ctrl-C / SIGTERM reach the whole process group: the recorder decides when the bag ends
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)    # ignored now, no longer blocked
    set_realtime_priority(priority, all_threads=True)
    try:
        writer = BagWriter(directory, **options)
    except (BagError, OSError) as e:
        conn.send(("error", str(e)))
        return
    try:
        try:
            conn.send(("ok", writer.directory))
        except OSError:         # the recorder is already gone: finish the (empty) bag below
            return
        while True:
            try:
                item = conn.recv()
            except (EOFError, OSError):         # the recorder is gone: finish what we have
                break
            kind = item[0]
            if kind == "batch":
                write = writer.write
                for topic, data, log_ns, pub_ns in item[1]:
                    write(topic, data, log_ns, pub_ns)
            elif kind == "topic":
                writer.add_topic(*item[1:])
            elif kind == "flush":
                writer.flush_if_due()
            elif kind == "close":
                break
    finally:
        writer.close()
        try:
            conn.send(("closed", writer.message_count, len(writer.files), writer.bytes_written()))
        except (BrokenPipeError, OSError):
            pass


class BagWriterProcess:
    def __init__(self, directory, realtime_priority=0, **options):
        directory = os.path.abspath(directory)
        if os.path.exists(directory):       # the same checks as BagWriter, before any process
            raise BagError(f"{directory}: output bag directory already exists (nothing was "
                           "overwritten; choose another name)")
        context = multiprocessing.get_context("spawn")    # never fork a process with DDS threads
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, directory, options, realtime_priority),
                                       daemon=False,
                                       name="bag_writer")
        self.directory = directory
        # The child starts with SIGINT/SIGTERM blocked (the mask is inherited through exec) so a
        # Ctrl-C to the process group during its start-up cannot kill it half-way; here they
        # stay pending and arrive once it runs.
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            self.process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        child.close()
        try:
            kind, detail = self._reply()
        except BaseException:                # a stop signal while the child starts up
            self.abort()
            raise
        if kind != "ok":
            self.process.join()
            raise BagError(detail)
        self.pending = []
        self.counts = {}          # topic -> messages written (BagWriter keeps them in its topics)
        self.payload_bytes = 0
        self.files = []
        self.closed = False

    def abort(self):
        """Stop before recording anything: the child finishes whatever it created (it sees the
        pipe close), then the empty bag is removed."""
        self.conn.close()
        self.process.join(timeout=30)
        if self.process.exitcode is None:
            self.process.kill()
            self.process.join()
        remove_empty_bag(self.directory)

    def _send(self, item):
        try:
            self.conn.send(item)
        except OSError:            # BrokenPipeError: the child died (disk full, killed)
            self.closed = True
            self.process.join(timeout=5)
            raise BagError(f"{self.directory}: the bag writer process ended (exit "
                           f"{self.process.exitcode}); the files keep every complete chunk: run "
                           f"`arm-bag recover {self.directory}`") from None

    def _reply(self):
        try:
            return self.conn.recv()
        except EOFError:
            raise BagError(f"the bag writer process ended (exit {self.process.exitcode})") from None

    def add_topic(self, name, type_name, offered_qos_profiles=(), type_description_hash=None):
        try:
            full_definition(type_name)          # UnknownTypeError here, in the caller
        except LookupError as e:
            raise type(e)(f"topic {name}: {e}") from None
        self.send_pending()
        self._send(("topic", name, type_name, list(offered_qos_profiles), type_description_hash))
        self.counts.setdefault(name, 0)

    def write(self, topic, data, log_time_ns, publish_time_ns=None):
        self.pending.append((topic, data, log_time_ns, publish_time_ns))
        self.counts[topic] += 1
        self.payload_bytes += len(data)
        if len(self.pending) >= BATCH:
            self.send_pending()

    @property
    def message_count(self):
        return sum(self.counts.values())

    def topic_message_counts(self):
        """{topic: messages written}, every topic added (as BagWriter's)."""
        return dict(self.counts)

    def send_pending(self):
        if self.pending and not self.closed:
            batch, self.pending = self.pending, []
            self._send(("batch", batch))

    def flush_if_due(self):
        if not self.closed:
            self.send_pending()
            self._send(("flush",))

    def close(self):
        """Send what is pending, let the child finish the bag, wait for it. Idempotent."""
        if self.closed:
            return
        try:
            self.send_pending()
            self._send(("close",))
            _, count, n_files, _ = self._reply()
            self.files = [None] * n_files
            if count != self.message_count:
                print(f"[bag_writer] wrote {count} of {self.message_count} messages", file=sys.stderr)
        finally:
            self.closed = True
            self.process.join(timeout=30)
