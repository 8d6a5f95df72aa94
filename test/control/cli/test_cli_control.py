"""arm-suite's control and bag commands against real nodes: estop, mode and move on the
closed-loop rig (sim_driver + arm_controller, effort interface, lockstep), bag info on a bag of
BagWriter, record/play running the real bag nodes, and the no-node / bad-argument errors."""
import json
import os
import signal
import subprocess

import numpy as np
from bag_helpers import JOINT_STATE, joint_state_cdr, read_with_rosbags
from closed_loop_rig import PUMA, Q0, Rig
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from test_cli import ARM_SUITE, ok_json, run_cli, words

from arm_control.bag import BagWriter, OfferedQoS
from arm_control.nodes.sim_driver import LATCHED

TARGET = [0.3, -0.3, 0.5, 0.2, 0.6, -0.2]   # rad, within the PUMA's limits
ARM_BAG = os.path.join(os.path.dirname(ARM_SUITE), "arm-bag")


def no_traceback(result):
    assert "Traceback" not in result.stderr + result.stdout, result.stderr
    return result


def test_move_mode_estop_on_the_closed_loop_rig(ros):
    rig = Rig(ros)
    ros.start("fk_publisher", {"robot": PUMA})    # its robot_description names the joints of --to
    status = []
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    # move: reaches the target; measured independently from /joint_states.
    data = ok_json(run_cli(ros.env, "move", "--to", *words(TARGET), "--duration", "1.0", "--robot", PUMA,
                           "--json", "--timeout", "30"))
    assert data["result"] == "SUCCESSFUL" and data["error_code"] == 0
    assert data["final_error"] is not None, f"no /joint_states after the result: {data}"
    assert max(abs(e) for e in data["final_error"]) < 1e-2
    # The test node did not spin while the CLI ran: read the queued states up to the move's end.
    ros.spin_until(lambda: np.allclose(rig.states[-1][1], TARGET, atol=1e-2), 30.0,
                   "/joint_states at the target")
    outside = no_traceback(run_cli(ros.env, "move", "--to", "9.0", *words(Q0[1:]), "--duration", "1",
                                   "--timeout", "30"))
    assert outside.returncode == 1 and "joint_1 = 9 is outside its limits" in outside.stderr, outside.stderr
    # --via then --to, --no-wait: exits once accepted; the arm gets there on its own.
    via = [0.4, -0.6, 0.2, 0.3, 0.3, 0.2]     # off the straight line TARGET -> Q0
    sent = run_cli(ros.env, "move", "--via", *words(via), "--to", *words(Q0), "--duration", "1.0",
                   "--no-wait", "--timeout", "30")
    assert sent.returncode == 0 and "goal accepted" in sent.stdout, sent.stderr
    ros.spin_until(lambda: np.allclose(rig.states[-1][1], Q0, atol=1e-2), 30.0, "/joint_states back at Q0")
    closest = min(np.max(np.abs(q - via)) for _, q, _, _ in rig.states)
    assert closest < 2e-2, f"the move never passed the via point (closest {closest:.3g} rad)"
    # mode: previous mode is the start-up computed_torque; an unknown mode is the controller's error.
    data = ok_json(run_cli(ros.env, "mode", "joint_pd", "--json", "--timeout", "30"))
    assert data["previous_mode"] == "computed_torque"
    text = run_cli(ros.env, "mode", "computed_torque", "--timeout", "30")
    assert text.returncode == 0 and "mode joint_pd -> computed_torque" in text.stdout, text.stderr
    unknown = no_traceback(run_cli(ros.env, "mode", "sideways", "--timeout", "30"))
    assert unknown.returncode == 1 and "INVALID_REQUEST" in unknown.stderr and "sideways" in unknown.stderr
    # estop, then release: the driver's ~/status says so.
    data = ok_json(run_cli(ros.env, "estop", "--json", "--timeout", "30"))
    assert data["service"] == "/sim_driver/emergency_stop"
    ros.spin_until(lambda: status and status[-1].level == DiagnosticStatus.ERROR, 10.0, "the stop status")
    assert "emergency stop" in status[-1].message
    released = run_cli(ros.env, "estop", "--release", "--timeout", "30")
    assert released.returncode == 0 and "/sim_driver/release" in released.stdout, released.stderr
    assert "released" in released.stdout      # the driver's answer
    # While latched only ~/release brings the status back to OK ("running (released ...)", then
    # "running" once commands flow: a depth-1 latched reader may see only the latter).
    ros.spin_until(lambda: status[-1].level == DiagnosticStatus.OK, 10.0, "the release status")
    assert status[-1].message.startswith("running")


def test_no_node_and_bad_arguments(ros):
    for args, name in ((["estop"], "/sim_driver/emergency_stop"),
                       (["estop", "--release"], "/sim_driver/release"),
                       (["mode", "joint_pd"], "/arm_controller/set_mode"),
                       (["move", "--to", *words(TARGET), "--robot", PUMA],
                        "/arm_controller/follow_joint_trajectory"),
                       (["move", "--to", *words(TARGET)], "/robot_description")):
        result = no_traceback(run_cli(ros.env, *args, "--timeout", "1.5"))
        assert result.returncode == 3, (args, result.stderr)
        assert name in result.stderr and "arm_bringup" in result.stderr, result.stderr
    data = json.loads(run_cli(ros.env, "estop", "--timeout", "1", "--json").stdout)
    assert data["ok"] is False and data["exit_code"] == 3
    for args, words_in_error in ((["move", "--to", "0", "1", "--robot", PUMA], "--to: needs 6 values"),
                                 (["move", "--to", *words(TARGET), "--duration", "0"], "--duration"),
                                 (["move", "--to", *words(TARGET), "--via", "x", *words(TARGET[1:])], "'x'"),
                                 (["mode", "hybrid", "--force-axes", *"002000"], "--force-axes"),
                                 (["mode"], "mode"), (["estop", "--now"], "--now"),
                                 (["play", "somewhere", "--rate", "0"], "--rate")):
        result = no_traceback(run_cli(ros.env, *args))
        assert result.returncode == 2, (args, result.stderr)
        assert words_in_error in result.stderr, (args, result.stderr)


def written_bag(path, n=50, dt_ns=10_000_000):
    with BagWriter(str(path)) as w:
        w.add_topic("/joint_states", JOINT_STATE, [OfferedQoS()])
        for i in range(n):
            w.write("/joint_states", joint_state_cdr(i), 10**18 + (i + 1) * dt_ns, 10**18 + i * dt_ns)
    return path


def test_bag_info_export_and_play(ros, tmp_path):
    bag = written_bag(tmp_path / "written")
    data = ok_json(run_cli(ros.env, "bag", "info", str(bag), "--json"))
    text = json.dumps(data)
    assert "/joint_states" in text and data["message_count"] == 50, data
    info = run_cli(ros.env, "bag", "info", str(bag))
    assert info.returncode == 0 and "/joint_states" in info.stdout
    csv = tmp_path / "q.csv"
    data = ok_json(run_cli(ros.env, "bag", "export", str(bag), "--topic", "/joint_states",
                           "--fields", "position[1]", "--output", str(csv), "--json"))
    assert data["rows"] == 50 and len(csv.read_text().splitlines()) == 51
    missing = no_traceback(run_cli(ros.env, "bag", "info", str(tmp_path / "missing")))
    assert missing.returncode == 1 and "missing" in missing.stderr
    # play --loop: the messages reach a subscriber however long discovery takes; SIGINT to
    # arm-suite is forwarded and the player's exit code 0 is the command's.
    received = []
    ros.node.create_subscription(JointState, "/joint_states", received.append, 100)
    player = subprocess.Popen([ARM_SUITE, "play", str(bag), "--rate", "2", "--loop"], env=ros.env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        ros.spin_until(lambda: len(received) >= 10 or player.poll() is not None, 60.0, "played messages")
        assert player.poll() is None, player.stdout.read()
        player.send_signal(signal.SIGINT)
        code = player.wait(timeout=30)
    finally:
        player.kill() if player.poll() is None else None
    assert code == 0, player.stdout.read()
    assert all(m.position[1] == 1.0 + m.header.stamp.nanosec for m in received)


def test_record_until_sigint_leaves_a_readable_bag(ros, tmp_path):
    ros.start("sim_driver", {"robot": PUMA, "publish_rate": 100.0})
    out = tmp_path / "recorded"
    # Load-robust: SIGINT once the recorder says (its ~/status) it has recorded 30 states, not
    # after a fixed time; a stop during its start-up is another test (test_bag_stop.py).
    statuses = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", statuses.append, LATCHED)

    def recorded():
        values = {kv.key: kv.value for kv in statuses[-1].values} if statuses else {}
        return int(values.get("/joint_states", 0))
    recorder = subprocess.Popen([ARM_SUITE, "record", str(out), "--topics", "/joint_states"], env=ros.env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        ros.spin_until(lambda: recorded() >= 30 or recorder.poll() is not None, 120.0,
                       "the recorder to record 30 /joint_states")
        assert recorder.poll() is None
        recorder.send_signal(signal.SIGINT)    # to arm-suite only: it must forward it
        code = recorder.wait(timeout=60)
    finally:
        recorder.kill() if recorder.poll() is None else None
    log = recorder.stdout.read()
    assert code == 0, log
    info = subprocess.run([ARM_BAG, "info", str(out), "--json"], env=ros.env, capture_output=True, text=True,
                          timeout=60)
    assert info.returncode == 0, info.stderr
    assert json.loads(info.stdout)["message_count"] >= 30, info.stdout
    assert len(read_with_rosbags(out)[0]["/joint_states"]) >= 30
