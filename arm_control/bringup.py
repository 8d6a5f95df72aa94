"""arm_bringup: start arm_suite's nodes as separate processes and stop them cleanly.

The stand-in for `ros2 launch` on machines without launch_ros. Every node gets the same
``--ros-args`` (robot, parameter file), SIGINT/SIGTERM are forwarded to all of them, and if one
node dies the others are stopped and bringup exits with that node's code (non-zero, naming it);
a node that ends cleanly on its own (bag_recorder after ~/stop) ends the suite, exit 0 if every
node then stops cleanly. Only exit 0 counts as clean. Pure: no rclpy here.
The robot is loaded once before any node starts: a robot that cannot load stops bringup with
the loader's message (file, key, what to change) instead of five failing nodes; its warnings
(e.g. a URDF's defaulted acceleration/jerk limits) are printed here once, and the nodes, told
so through their environment (arm_kinematics.robot_files.REPORTED_NOTES_ENV), do not repeat them.

    arm_bringup                              # every node installed, on the PUMA 560
    arm_bringup --nodes sim_driver,fk_publisher --robot config/robots/panda.yaml
    arm_bringup --duration 10 -- -p publish_rate:=250.0
    arm_bringup --namespace left --frame-prefix left/    # one of two arms: /left/joint_states, left/link_1

With ``--namespace NS`` every node runs in /NS (``-r __ns:=/NS``), so all of the suite's names
move there; ``/clock`` is remapped to ``/NS/clock`` (a lockstep driver's clock is its suite's
alone); /tf and /tf_static stay global, kept apart by ``--frame-prefix`` (fk_publisher's and
robot_markers' ``frame_prefix``).
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from importlib.metadata import entry_points

# Start order: the driver first, so the others find /joint_states.
START_ORDER = ("sim_driver", "fk_publisher", "robot_markers", "ik_server", "dynamics_server",
               "trajectory_server", "arm_controller", "bag_recorder")
# Not started by default: the player replays a bag and would fight the driver; the recorder
# runs when asked (--record DIR); arm-suite and arm-bag are command-line tools, not nodes.
NOT_BY_DEFAULT = ("arm_bringup", "bag_player", "bag_recorder", "arm-suite", "arm-bag")
STOP_GRACE = 10.0   # s between SIGINT and SIGKILL
FRAME_PREFIXED = ("fk_publisher", "robot_markers")     # the nodes that publish frame ids to /tf
# A ROS namespace (rcl's rule): tokens of letters, digits and underscores, not starting with a digit.
NAMESPACE = re.compile(r"^(/[A-Za-z_][A-Za-z0-9_]*)+$")


def installed_nodes():
    """Executables arm_suite installed, in start order (unknown ones last, alphabetically)."""
    names = {ep.name for ep in entry_points(group="console_scripts")
             if ep.dist is not None and ep.dist.name.replace("-", "_") == "arm_suite"}
    names -= set(NOT_BY_DEFAULT)
    ordered = [n for n in START_ORDER if n in names]
    return ordered + sorted(names - set(ordered))


def find_executable(name):
    """The node executable: next to this interpreter (the venv), in lib/arm_suite of the ament
    prefix (a colcon install, where `ros2 run` looks), then on PATH."""
    candidates = [os.path.join(os.path.dirname(sys.executable), name)]
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_prefix
        try:
            candidates.append(os.path.join(get_package_prefix("arm_suite"), "lib", "arm_suite", name))
        except (PackageNotFoundError, OSError):   # OSError: AMENT_PREFIX_PATH not set
            pass
    except ImportError:       # no ament_index_python: not a ROS environment
        pass
    for path in candidates:
        if os.access(path, os.X_OK):
            return path
    return shutil.which(name)


def describe_exit(code):
    """' (killed by SIGKILL)' for a negative Popen code, ' (stopped by SIGINT during start-up)'
    for 128 + SIGINT/SIGTERM (what a node exits with when stopped before it ran), '' otherwise."""
    if code is not None and code < 0:
        try:
            return f" (killed by {signal.Signals(-code).name})"
        except ValueError:
            return f" (killed by signal {-code})"
    if code in (128 + signal.SIGINT, 128 + signal.SIGTERM):
        return f" (stopped by {signal.Signals(code - 128).name} during start-up: it never ran)"
    return ""


class Bringup:
    def __init__(self, nodes, ros_args, log=print, node_args=None, env=None):
        self.nodes = nodes
        self.env = env          # the nodes' environment (None: this process's)
        self.ros_args = ros_args
        self.node_args = node_args or {}     # name -> extra --ros-args of that node only
        self.log = log
        self.processes = {}
        self.stopping = False

    def start(self):
        for name in self.nodes:
            exe = find_executable(name)
            if exe is None:
                raise FileNotFoundError(f"node executable {name!r} not found (is arm_suite installed?)")
            ros_args = self.ros_args + self.node_args.get(name, [])
            cmd = [exe] + (["--ros-args"] + ros_args if ros_args else [])
            self.processes[name] = subprocess.Popen(cmd, env=self.env)
            self.log(f"[arm_bringup] started {name} (pid {self.processes[name].pid})")

    def request_stop(self, signum=None, frame=None):
        self.stopping = signal.Signals(signum).name if signum else "a stop request"

    def watch(self, duration=None):
        """Block until a stop request, the duration, or a node's death; return the exit code."""
        deadline = None if duration is None else time.monotonic() + duration
        while not self.stopping:
            for name, p in self.processes.items():
                code = p.poll()
                if code == 0:       # it ended on request (bag_recorder's ~/stop): end the suite
                    self.log(f"[arm_bringup] {name} ended cleanly (exit 0); stopping the others")
                    return self.stop()
                if code is not None:
                    self.log(f"[arm_bringup] {name} exited with code {code}{describe_exit(code)}; "
                             "stopping the others")
                    self.stop()
                    return code if code > 0 else 1
            if deadline is not None and time.monotonic() >= deadline:
                self.log(f"[arm_bringup] --duration {duration:g} s elapsed; stopping the nodes")
                break
            time.sleep(0.05)
        if self.stopping:
            self.log(f"[arm_bringup] received {self.stopping}; stopping the nodes")
        return self.stop()

    def stop(self):
        """SIGINT every node, wait, then SIGKILL the stragglers. 0 if all stopped cleanly."""
        for p in self.processes.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE
        worst = 0
        for name, p in reversed(list(self.processes.items())):
            try:
                code = p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.log(f"[arm_bringup] {name} did not stop within {STOP_GRACE:g} s; killing it")
                p.kill()
                code = p.wait()
            # only 0 is a clean stop: 130/143 is a node stopped before it ran (a recorder then
            # wrote no bag), -2 one that Ctrl-C killed with a traceback
            if code != 0:
                self.log(f"[arm_bringup] {name} stopped with code {code}{describe_exit(code)}")
                worst = worst or (code if code > 0 else 1)
        if self.processes:
            outcome = " cleanly" if worst == 0 else f"; exit code {worst}"
            self.log(f"[arm_bringup] all nodes stopped{outcome}")
        return worst


ROBOT_PARAMETERS = ("robot", "robot_description", "robot_description_topic", "base_link", "tip_link",
                    "xacro_arguments", "joint_limits", "strict")


def robot_parameters(ros_args):
    """The robot parameters among `--params-file FILE` (its /** or first node section) and
    `-p name:=value` arguments, later ones winning, as the nodes will see them."""
    import yaml
    found = {}
    for i, arg in enumerate(ros_args[:-1]):
        value = ros_args[i + 1]
        if arg == "--params-file":
            try:
                with open(value, encoding="utf-8") as f:
                    tree = yaml.safe_load(f) or {}
            except (OSError, yaml.YAMLError) as e:
                raise ValueError(f"--params-file {value}: cannot be read: {e}") from None
            sections = [tree.get("/**")] + list(tree.values()) if isinstance(tree, dict) else []
            for section in sections:
                if isinstance(section, dict) and isinstance(section.get("ros__parameters"), dict):
                    params = section["ros__parameters"]
                    found.update({k: params[k] for k in ROBOT_PARAMETERS if k in params})
                    break
        elif arg == "-p" and ":=" in value:
            name, _, text = value.partition(":=")
            if name in ROBOT_PARAMETERS:
                found[name] = yaml.safe_load(text) if name == "strict" else text
    return found


def validate_robot(ros_args, log=print, reported=None):
    """Load the robot the nodes will load; False (after saying what to change) if it cannot.
    reported: a list that gets the text of every warning printed."""
    from arm_kinematics.robot_files import DEFAULT_ROBOT, check_robot_file
    try:
        params = robot_parameters(ros_args)
    except ValueError as e:
        log(f"[arm_bringup] {e}; nothing started")
        return False
    if params.get("robot_description") or params.get("robot_description_topic"):
        return True      # the nodes read the URDF themselves (a string, or a topic not up yet)
    findings = check_robot_file(params.get("robot", DEFAULT_ROBOT), bool(params.get("strict", False)),
                                params.get("base_link", ""), params.get("tip_link", ""),
                                params.get("xacro_arguments", ""), params.get("joint_limits", ""))
    for finding in findings:
        log(f"[arm_bringup] robot {finding}")
        if reported is not None and finding.severity == "warning":
            reported.append(finding.message)
    if any(f.severity == "error" for f in findings):
        log("[arm_bringup] the robot cannot be loaded; fix the file or the --robot / -p robot:=... "
            "argument named above. Nothing started.")
        return False
    return True


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="arm_bringup", description=__doc__.split("\n\n")[0])
    parser.add_argument("--nodes", help="comma-separated executables (default: every node installed)")
    parser.add_argument("--robot", help="robot file passed to every node as the `robot` parameter")
    parser.add_argument("--params-file", help="ROS parameter YAML passed to every node")
    parser.add_argument("--duration", type=float, help="stop after this many seconds")
    parser.add_argument("--record", metavar="DIR", help="also start bag_recorder, recording every "
                        "topic into the new bag directory DIR")
    parser.add_argument("--namespace", help="run every node in this namespace (e.g. left: "
                        "/left/joint_states, /left/compute_ik, ...); /clock is remapped into it")
    parser.add_argument("--frame-prefix", default="", help="prefix of every frame id on /tf (e.g. left/), "
                        "as robot_state_publisher's frame_prefix")
    parser.add_argument("ros_args", nargs="*", help="further --ros-args for every node (after --)")
    args, unknown = parser.parse_known_args(argv)
    if "--ros-args" in unknown:   # `arm_bringup --ros-args ...` as a ros2 run user would type
        i = unknown.index("--ros-args")
        args.ros_args += unknown[i + 1:]
        unknown = unknown[:i]
    if unknown:
        parser.error(f"unrecognised arguments: {' '.join(unknown)}")
    if args.namespace is not None:
        namespace = "/" + args.namespace.strip("/")
        if namespace != "/" and not NAMESPACE.match(namespace):
            parser.error(f"--namespace: {args.namespace!r} is not a ROS namespace (letters, digits and "
                         "underscores between slashes, no token starting with a digit)")
        args.namespace = namespace
    return args


def namespace_arguments(namespace):
    """--ros-args that move a node into `namespace`, its /clock with it."""
    if namespace in (None, "/"):
        return []
    return ["-r", f"__ns:={namespace}", "-r", f"/clock:={namespace}/clock"]


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    nodes = args.nodes.split(",") if args.nodes else installed_nodes()
    ros_args = namespace_arguments(args.namespace) + list(args.ros_args)
    if args.robot:
        ros_args = ["-p", f"robot:={os.path.abspath(args.robot)}"] + ros_args
    if args.params_file:
        ros_args = ["--params-file", os.path.abspath(args.params_file)] + ros_args
    reported = []
    if not validate_robot(ros_args, log=lambda text: print(text, file=sys.stderr), reported=reported):
        return 2
    env = None
    if reported:
        from arm_kinematics.robot_files import reported_notes_environment
        print("[arm_bringup] (the nodes do not repeat these robot warnings)", file=sys.stderr)
        env = dict(os.environ, **reported_notes_environment(reported))
    node_args = {}
    if args.frame_prefix:
        for name in FRAME_PREFIXED:
            node_args[name] = ["-p", f"frame_prefix:={args.frame_prefix}"]
    if args.record:
        nodes = [n for n in nodes if n != "bag_recorder"] + ["bag_recorder"]
        node_args["bag_recorder"] = ["-p", f"output:={os.path.abspath(args.record)}"]
    bringup = Bringup(nodes, ros_args, node_args=node_args, env=env)
    signal.signal(signal.SIGINT, bringup.request_stop)
    signal.signal(signal.SIGTERM, bringup.request_stop)
    try:
        bringup.start()
    except FileNotFoundError as e:
        print(f"[arm_bringup] {e}", file=sys.stderr)
        bringup.stop()
        return 2
    return bringup.watch(args.duration)


if __name__ == "__main__":
    sys.exit(main())
