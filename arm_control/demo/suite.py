"""The suite of `./arm demo` as processes: one arm_bringup for the nodes (and the bag recorder),
a second one for arm_controller, so the controller can be restarted with another model."""
import os
import signal
import subprocess

from diagnostic_msgs.msg import DiagnosticStatus

from arm_control.bringup import find_executable, installed_nodes
from arm_ros.common import LATCHED

STOP_TIMEOUT = 30.0     # s for an arm_bringup to stop its nodes (it SIGKILLs them after 10 s)


class RecorderStatus:
    """bag_recorder's ~/status as it comes: messages recorded and writers matched per topic."""

    def __init__(self, node):
        self.values = {}
        node.create_subscription(DiagnosticStatus, "/bag_recorder/status", self.on_status, LATCHED)

    def on_status(self, msg):
        self.values = {v.key: int(v.value) for v in msg.values}

    def recorded(self, topic):
        return self.values.get(topic, 0)

    def writers(self, topic):
        return self.values.get(f"{topic} writers", 0)


class Suite:
    def __init__(self, robot, params_file, out, domain):
        self.robot, self.params_file, self.logs = robot, params_file, os.path.join(out, "logs")
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                        RCUTILS_COLORIZED_OUTPUT="0", PYTHONUNBUFFERED="1")
        self.nodes = [n for n in installed_nodes() if n not in ("arm_controller", "bag_recorder")]
        self.main = self.controller = None
        self.controller_name = ""
        self.codes = {}      # what each arm_bringup exited with
        self.recorder = None  # RecorderStatus, from wait_until_recording on

    def _bringup(self, nodes, log_name, record=None, extra=()):
        exe = find_executable("arm_bringup")
        if exe is None:
            raise FileNotFoundError("arm_bringup not found: run ./arm setup")
        cmd = [exe, "--robot", self.robot, "--params-file", self.params_file, "--nodes", ",".join(nodes)]
        cmd += ["--record", record] if record else []
        cmd += ["--", *extra] if extra else []
        with open(os.path.join(self.logs, log_name), "w") as log:
            return subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)

    def start(self, bag):
        self.main = self._bringup(self.nodes, "suite.log", record=bag)
        self.nodes = self.nodes + ["arm_controller", "bag_recorder"]
        self.start_controller()

    def start_controller(self, extra=(), name="arm_controller"):
        self.controller_name = name
        self.controller = self._bringup(["arm_controller"], f"{name.replace(' ', '_')}.log", extra=extra)

    def problem(self):
        """'' while every arm_bringup runs, else which one exited (its log names the node)."""
        for name, p in (("the suite", self.main), (self.controller_name, self.controller)):
            if p is not None and p.poll() is not None:
                return f"arm_bringup of {name} exited with code {p.returncode} (see {self.logs})"
        return ""

    def wait_until_recording(self, demo, topics):
        """Until bag_recorder's ~/status has a message of every topic of `topics` (it has matched
        their writers: what a writer sends before that is lost to the recorder); the demo's
        message counts start then, so what it received can be compared with the bag."""
        recorder = self.recorder = RecorderStatus(demo.node)
        demo.spin_until(lambda: all(recorder.recorded(t) > 0 for t in topics), 120.0,
                        "bag_recorder to record " + ", ".join(t for t in topics if not recorder.recorded(t)))
        demo.pause(0.5)          # what was in flight before the match is delivered first
        for stamps in demo.stamps.values():
            stamps.clear()

    def stop_controller(self):
        if self.controller is not None:
            self.codes[self.controller_name] = _stop(self.controller)
            self.controller = None

    def stop(self):
        self.stop_controller()
        if self.main is not None:
            self.codes["the suite"] = _stop(self.main)
            self.main = None
        return self.codes


def _stop(process):
    """SIGINT (arm_bringup stops its nodes cleanly), SIGKILL of the group after STOP_TIMEOUT."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=STOP_TIMEOUT)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    return process.returncode
