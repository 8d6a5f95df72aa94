"""arm_bringup starts nodes as separate processes, forwards signals, and reports a dead node."""
import os
import re
import signal
import subprocess
import sys
import time

import pytest
from sensor_msgs.msg import JointState
from service_probes import write_fault

from arm_control.bringup import installed_nodes

# The ROS name each executable runs (its log lines carry it), and how each ends its start-up.
ROS_NAMES = {"fk_publisher": "forward_kinematics", "ik_server": "inverse_kinematics",
             "dynamics_server": "dynamics", "trajectory_server": "trajectory_planner"}
ARM_BAG = os.path.join(os.path.dirname(sys.executable), "arm-bag")
DIED = {}          # victim -> (expected, measured) rows of docs/robustness.md


def child_pids(pid):
    """Direct children of `pid`, from /proc (no extra dependency)."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def start_bringup(ros, robot_path, *extra):
    return ros.start("arm_bringup",
                     args=["--nodes", "sim_driver", "--robot", robot_path("planar_3r"), *extra])


def test_default_node_list_is_every_installed_node_driver_first():
    nodes = installed_nodes()
    assert nodes[0] == "sim_driver"
    assert "arm_bringup" not in nodes


def test_bringup_runs_the_driver_as_its_own_process_and_stops_cleanly_on_sigint(ros, robot_path):
    proc = start_bringup(ros, robot_path)
    seen = []
    ros.node.create_subscription(JointState, "/joint_states", seen.append, 10)
    ros.spin_until(lambda: len(seen) >= 3, 30.0, "/joint_states from the driver started by bringup")
    children = child_pids(proc.popen.pid)
    assert len(children) == 1, "the driver runs as a separate process"
    proc.popen.send_signal(signal.SIGINT)
    assert proc.popen.wait(timeout=20) == 0
    assert "received SIGINT; stopping the nodes" in proc.log()
    assert "all nodes stopped cleanly" in proc.log()
    assert not any(os.path.exists(f"/proc/{c}") and open(f"/proc/{c}/stat").read().split()[2] != "Z"
                   for c in children)


def test_bringup_forwards_sigterm(ros, robot_path):
    proc = start_bringup(ros, robot_path)
    seen = []
    ros.node.create_subscription(JointState, "/joint_states", seen.append, 10)
    ros.spin_until(lambda: len(seen) >= 1, 30.0, "/joint_states")
    proc.popen.send_signal(signal.SIGTERM)
    assert proc.popen.wait(timeout=20) == 0
    assert "received SIGTERM" in proc.log()


def test_bringup_exits_non_zero_when_a_node_dies(ros, robot_path):
    proc = start_bringup(ros, robot_path)
    seen = []
    ros.node.create_subscription(JointState, "/joint_states", seen.append, 10)
    ros.spin_until(lambda: len(seen) >= 1, 30.0, "/joint_states")
    (driver,) = child_pids(proc.popen.pid)
    os.kill(driver, signal.SIGKILL)
    assert proc.popen.wait(timeout=20) != 0
    assert "sim_driver exited with code -9 (killed by SIGKILL); stopping the others" in proc.log()


def test_recorder_stop_service_ends_the_bringup_cleanly_with_exit_0(ros, robot_path, tmp_path):
    from bag_helpers import read_with_rosbags
    from diagnostic_msgs.msg import DiagnosticStatus
    from std_srvs.srv import Trigger

    from arm_ros.common import LATCHED
    proc = start_bringup(ros, robot_path, "--record", str(tmp_path / "run"))
    status = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", status.append, LATCHED)

    def recorded_states():
        values = {kv.key: kv.value for kv in status[-1].values} if status else {}
        return int(values.get("/joint_states", 0))
    # Stopped once a state is in the bag (the recorder's own count), not once it has subscribed: a
    # stop right after the subscription came before the first state had matched (1 message kept).
    ros.spin_until(lambda: recorded_states() > 0, 60.0, "the recorder to record a joint state")
    response = ros.call(ros.node.create_client(Trigger, "/bag_recorder/stop"), Trigger.Request())
    assert response.success
    assert proc.popen.wait(timeout=30) == 0, proc.log()
    ros.processes.remove(proc)
    log = proc.log()
    assert "bag_recorder ended cleanly (exit 0); stopping the others" in log
    assert "all nodes stopped cleanly" in log and not child_pids(proc.popen.pid)
    assert read_with_rosbags(tmp_path / "run")[0]["/joint_states"]


def test_a_recorder_that_fails_makes_bringup_exit_non_zero_naming_it(ros, robot_path, tmp_path):
    existing = tmp_path / "run"
    existing.mkdir()                        # the recorder refuses an existing output: exit 2
    proc = start_bringup(ros, robot_path, "--record", str(existing))
    code = proc.popen.wait(timeout=60)
    ros.processes.remove(proc)
    log = proc.log()
    assert code == 2, log
    assert "bag_recorder exited with code 2; stopping the others" in log and "already exists" in log
    assert list(existing.iterdir()) == []   # nothing written into it


def test_bringup_rejects_an_unknown_node(ros, robot_path):
    proc = ros.start("arm_bringup", args=["--nodes", "no_such_node"])
    assert proc.popen.wait(timeout=20) == 2
    assert "no_such_node" in proc.log()


def started(log):
    """{node: pid} of the nodes arm_bringup has started, from its log."""
    return {name: int(pid) for name, pid in re.findall(r"\[arm_bringup\] started (\S+) \(pid (\d+)\)", log)}


def up(log, node):
    """The node has ended its start-up (its own last start-up line is in the log)."""
    if node == "bag_recorder":
        return "] [bag_recorder]: recording /joint_states" in log
    return f"] [{ROS_NAMES.get(node, node)}]: puma560: " in log


def descendants(pid):
    found, frontier = [], [pid]
    while frontier:
        children = child_pids(frontier.pop())
        found += children
        frontier += children
    return found


@pytest.mark.parametrize("victim", sorted(set(installed_nodes()) | {"bag_recorder"}))
def test_any_node_of_the_suite_dying_stops_the_bringup_naming_it(ros, robot_path, tmp_path, victim):
    """Each node SIGKILLed once it runs, beside sim_driver (or fk_publisher, for the driver): bringup
    names it, stops the other cleanly and exits non-zero. The recorder is killed with its writer
    process, as by a power cut: `arm-bag recover` then keeps what was written (issue 22: >= 99 % of
    the states published up to the kill)."""
    nodes = ["sim_driver", "fk_publisher"] if victim == "sim_driver" else ["sim_driver", victim]
    record = victim == "bag_recorder"
    args = ["--robot", robot_path("puma560"), "--nodes", "sim_driver" if record else ",".join(nodes)]
    args += ["--record", str(tmp_path / "bag"), "--", "-p", "publish_rate:=200.0"] if record else []
    proc = ros.start("arm_bringup", args=args)
    ros.spin_until(lambda: all(up(proc.log(), n) for n in nodes), 90.0, f"{', '.join(nodes)} to start")
    stamps = []
    if record:
        ros.node.create_subscription(JointState, "/joint_states", lambda m: stamps.append(
            m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec), 1000)
        ros.spin_until(lambda: len(stamps) >= 2000, 120.0, "2,000 states (10 s at 200 Hz)")
    pid = started(proc.log())[victim]
    for child in descendants(pid):          # the recorder's writer process: a power cut
        os.kill(child, signal.SIGKILL)
    os.kill(pid, signal.SIGKILL)
    killed, killed_ns = time.monotonic(), time.time_ns()
    code = proc.popen.wait(timeout=60)
    exited = time.monotonic() - killed
    ros.processes.remove(proc)
    log = proc.log()
    assert code != 0, log
    assert f"[arm_bringup] {victim} exited with code -9 (killed by SIGKILL); stopping the others" in log, log
    others = [n for n in nodes if n != victim]
    assert "[arm_bringup] all nodes stopped" in log and not any(      # the others: exit 0 on SIGINT
        f"[arm_bringup] {n} stopped with code" in log for n in others), log
    assert not descendants(proc.popen.pid)
    measured = f"exit {code} {exited:.2f} s after the kill, the other node stopped cleanly"
    if record:
        # What was published before the kill and not yet taken here (this process's view lags).
        count, since = len(stamps), time.monotonic()
        while time.monotonic() - since < 1.0:
            ros.executor.spin_once(timeout_sec=0.05)
            if len(stamps) != count:
                count, since = len(stamps), time.monotonic()
        result = subprocess.run([ARM_BAG, "recover", str(tmp_path / "bag")], capture_output=True, text=True)
        assert result.returncode == 0, result.stdout + result.stderr
        from bag_helpers import read_with_rosbags
        messages, _ = read_with_rosbags(tmp_path / "bag")
        kept = {m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
                for _, m, _ in messages["/joint_states"]}
        published = [s for s in stamps if s <= killed_ns]
        share = sum(s in kept for s in published) / len(published)
        print(f"\nrecorder killed: recover kept {share * 100:.2f} % of {len(published)} states published "
              f"up to the kill; {result.stdout.strip()}")
        assert share >= 0.99
        measured += (f"; `arm-bag recover` kept {sum(s in kept for s in published)} of the {len(published)} "
                     f"/joint_states published up to the kill ({share * 100:.2f} %)")
    DIED[victim] = ("names it, exits non-zero" + (", recover keeps >= 99 %" if record else ""), measured)
    write_fault("fault-bringup-node-dies", "A node of arm_bringup SIGKILLed, test_bringup.py",
                [(f"{name} killed", *DIED[name]) for name in sorted(DIED)],
                note="Each beside sim_driver (fk_publisher for the driver), PUMA 560; the recorder with "
                     "its writer process (a power cut), after 2,000 states at 200 Hz.")
