"""Start real arm_suite node processes on real DDS for integration tests.

Each test session gets its own ROS_DOMAIN_ID with localhost-only discovery, so parallel runs
and other processes on the machine do not see each other. Node output goes to log files that
are printed when a test fails; every process is stopped (SIGINT, then SIGKILL) at teardown, and
an unclean exit (a node that crashes or hangs while stopping, or dies unnoticed during the test)
fails the test with the node's name, exit code and the tail of its log.
"""
import ctypes
import os
import signal
import subprocess
import sys
import time

import rclpy

from arm_ros.executor import make_executor

VENV_BIN = os.path.dirname(sys.executable)


def pick_domain_id():
    """A domain id in 1..101 that differs between concurrently running test sessions."""
    if "ARM_TEST_DOMAIN_ID" in os.environ:
        return int(os.environ["ARM_TEST_DOMAIN_ID"])
    return 1 + (os.getpid() % 101)


PR_SET_PDEATHSIG = 1
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None


def die_with_the_test():
    """In the child, before exec: SIGTERM when the test process dies, so a test run killed by a
    timeout or a signal leaves no node behind on its domain (an orphan once kept a driver braked
    by an e-stop test answering the next run's goals)."""
    if _LIBC is not None:
        _LIBC.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


STOP_GRACE = 10.0   # s from SIGINT to exit; rclpy nodes need well under 1 s here
LOG_TAIL_LINES = 30


class WatchedPopen(subprocess.Popen):
    """A Popen that remembers whether the test waited for the exit (and so judged its code)."""

    exit_awaited = False

    def wait(self, timeout=None):
        code = super().wait(timeout)
        self.exit_awaited = True
        return code


class NodeProcess:
    def __init__(self, name, popen, log_path):
        self.name, self.popen, self.log_path = name, popen, log_path

    def log(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def log_tail(self, lines=LOG_TAIL_LINES):
        return "\n".join(self.log().splitlines()[-lines:])

    def alive(self):
        return self.popen.poll() is None

    def stop(self, grace=STOP_GRACE):
        """SIGINT and wait; SIGKILL after `grace` s. Returns the exit code."""
        return self.stop_and_judge(grace)[0]

    def stop_and_judge(self, grace=STOP_GRACE):
        """Stop as stop() does; returns (exit code, None or why the exit was not clean).

        Clean: exit 0 within `grace` s of SIGINT; or, for a process that had already ended,
        exit 0, or any code the test waited for (``proc.popen.wait()``: the test judged it).
        A plain ``python`` script a test runs is not a node of the suite: for it only a hang
        counts (Python's default SIGINT handling exits 1 with a KeyboardInterrupt traceback).
        """
        script = self.name.startswith("python")
        if self.popen.poll() is not None:
            code = self.popen.returncode
            if code == 0 or self.popen.exit_awaited or script:
                return code, None
            return code, f"exited with code {code} during the test, unnoticed by it"
        self.popen.send_signal(signal.SIGINT)
        try:
            code = self.popen.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            os.killpg(self.popen.pid, signal.SIGKILL)
            self.popen.wait()
            return self.popen.returncode, f"did not exit within {grace:g} s of SIGINT (killed)"
        return code, None if code == 0 or script else f"exited with code {code} after SIGINT"


class RosGraph:
    """The processes of one test plus an rclpy node in the test process, on one domain."""

    def __init__(self, domain_id, log_dir, executor=None):
        """executor: the test node's, 'single' or 'events' (nodes/executor.py); default
        ARM_TEST_CLIENT_EXECUTOR, else 'single'. The benchmarks' probes take 'events' so that
        the probe itself is not what lags."""
        self.domain_id = domain_id
        self.log_dir = log_dir
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1",
                        RCUTILS_COLORIZED_OUTPUT="0")
        self.processes = []
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("arm_test_client", context=self.context)
        executor = executor or os.environ.get("ARM_TEST_CLIENT_EXECUTOR", "single")
        self.executor, _ = make_executor(self.context, executor)
        self.executor.add_node(self.node)

    # ---- processes ----------------------------------------------------------------------
    def start(self, executable, params=None, ros_args=(), args=(), env=None):
        """Start `executable` (from the venv) with `-p name:=value` for each parameter; `env`:
        variables added to the graph's environment (e.g. ARM_EXECUTOR)."""
        cmd = [os.path.join(VENV_BIN, executable), *args]
        ros = list(ros_args)
        for key, value in (params or {}).items():
            ros += ["-p", f"{key}:={_param_text(value)}"]
        if ros:
            cmd += ["--ros-args", *ros]
        log_path = os.path.join(self.log_dir, f"{executable}-{len(self.processes)}.log")
        log = open(log_path, "w")
        popen = WatchedPopen(cmd, env=dict(self.env, **(env or {})), stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True,
                             preexec_fn=die_with_the_test)
        log.close()
        proc = NodeProcess(executable, popen, log_path)
        self.processes.append(proc)
        return proc

    def logs(self):
        return "\n".join(f"----- {p.name} (pid {p.popen.pid}, exit {p.popen.poll()}) -----\n{p.log()}"
                         for p in self.processes)

    # ---- waiting ------------------------------------------------------------------------
    def spin_until(self, predicate, timeout, what):
        """Spin the test node until predicate() is true; AssertionError naming `what` if not."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            for p in self.processes:
                if not p.alive() and not p.popen.exit_awaited:    # stopped and judged: no death
                    raise AssertionError(f"{p.name} died (exit {p.popen.returncode}) while waiting "
                                         f"for {what}")
            self.executor.spin_once(timeout_sec=0.02)
        raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")

    def wait_for_topic(self, topic, timeout=20.0):
        self.spin_until(lambda: any(n == topic for n, _ in self.node.get_topic_names_and_types()),
                        timeout, f"topic {topic}")

    def wait_for_service(self, client, timeout=20.0):
        self.spin_until(client.service_is_ready, timeout, f"service {client.srv_name}")

    def wait_for_subscriber(self, publisher, timeout=20.0):
        self.spin_until(lambda: publisher.get_subscription_count() > 0, timeout,
                        f"a subscriber of {publisher.topic_name}")

    def call(self, client, request, timeout=20.0, resend_after=4.0):
        """Call a service and spin until the response arrives.

        A request sent right after discovery can lose its response: rmw_fastrtps drops a
        response when the client's response reader has not matched within 100 ms (a discovery
        race that load on a 2-core machine makes visible; see ros2/rmw_fastrtps#467). Our
        services are pure computations, so the request is re-sent after `resend_after` s of
        silence, until `timeout`.
        """
        deadline = time.monotonic() + timeout
        self.wait_for_service(client, timeout)
        while True:
            future = client.call_async(request)
            try:
                self.spin_until(future.done, min(resend_after, max(0.0, deadline - time.monotonic())),
                                f"the response of {client.srv_name}")
                return future.result()
            except AssertionError:
                client.remove_pending_request(future)
                if time.monotonic() >= deadline or any(not p.alive() for p in self.processes):
                    raise

    # ---- teardown -----------------------------------------------------------------------
    def close(self):
        """Stop every process (last started first) and the test node.

        Returns a list of unclean exits, each naming the node with its exit code and log tail.
        """
        # The test node goes first, while its peers are still alive: destroying DDS readers
        # while Fast DDS removes the participants of stopped processes segfaulted once here.
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        unclean = []
        for p in reversed(self.processes):
            code, why = p.stop_and_judge()
            if why is not None:
                unclean.append(f"{p.name} (pid {p.popen.pid}) {why}; last lines of its log "
                               f"{p.log_path}:\n{p.log_tail()}")
        return unclean


def _param_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_param_text(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)
