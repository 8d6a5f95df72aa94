"""arm_bringup starts nodes as separate processes, forwards signals, and reports a dead node."""
import os
import signal

from sensor_msgs.msg import JointState

from arm_control.bringup import installed_nodes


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
