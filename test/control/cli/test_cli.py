"""arm-suite against real nodes: one test per command, and its errors (no nodes, bad arguments)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_dynamics import forward_dynamics, inverse_dynamics
from arm_kinematics import RobotModel
from arm_kinematics.quaternions import matrix_from_quaternion_wxyz

ARM_SUITE = os.path.join(os.path.dirname(sys.executable), "arm-suite")
Q = [0.4, -0.9, 0.3, 0.6, -0.8, 1.2]


def run_cli(env, *args, timeout=60):
    return subprocess.run([ARM_SUITE, *args], env=env, capture_output=True, text=True, timeout=timeout)


def ok_json(result):
    assert result.returncode == 0, result.stdout + result.stderr
    data = json.loads(result.stdout)
    assert data["ok"] is True
    return data


def words(values):
    return [repr(float(v)) for v in values]


@pytest.fixture
def puma(robot_path):
    path = robot_path("puma560")
    return path, RobotModel.from_yaml(path)


def pose_matrix(frame):
    x, y, z, w = frame["orientation_xyzw"]
    T = np.eye(4)
    T[:3, :3] = matrix_from_quaternion_wxyz([w, x, y, z])
    T[:3, 3] = frame["position"]
    return T


def test_fk_reports_the_model_poses_and_jacobians(ros, puma):
    path, model = puma
    ros.start("fk_publisher", {"robot": path})
    data = ok_json(run_cli(ros.env, "fk", "--q", *words(Q), "--frame", "tool", "--frame", "link_3",
                           "--jacobian", "--json"))
    tool, link3 = data["frames"]
    np.testing.assert_allclose(pose_matrix(tool), model.fk(np.array(Q)), atol=1e-9)
    np.testing.assert_allclose(pose_matrix(link3), model.fk(np.array(Q), "link_3"), atol=1e-9)
    np.testing.assert_allclose(tool["jacobian"], model.jacobian(np.array(Q)), atol=1e-9)
    named = [f"{n}={v!r}" for n, v in zip(model.joint_names, Q, strict=True)]
    text = run_cli(ros.env, "fk", "--q", *named)
    assert text.returncode == 0, text.stderr
    assert f"tool in {model.base_frame}:" in text.stdout and "quaternion (x,y,z,w)" in text.stdout


def test_ik_all_solutions_reach_the_goal(ros, puma):
    path, model = puma
    ros.start("ik_server", {"robot": path})
    T = model.fk(np.array(Q))
    from arm_kinematics.rotations import fixed_xyz_from_matrix
    rpy = fixed_xyz_from_matrix(T[:3, :3])
    # no fk_publisher, so no robot_description: --robot names the seed's joints
    data = ok_json(run_cli(ros.env, "ik", "--xyz", *words(T[:3, 3]), "--rpy", *words(rpy), "--all",
                           "--seed", *words(np.array(Q) + 0.05), "--robot", path, "--json"))
    assert len(data["solutions"]) >= 2
    np.testing.assert_allclose(data["solution"], Q, atol=1e-8)
    for q in data["solutions"]:
        np.testing.assert_allclose(model.fk(np.array(q)), T, atol=1e-8)
    unreachable = run_cli(ros.env, "ik", "--xyz", "5", "0", "0", "--quat-xyzw", "0", "0", "0", "1")
    assert unreachable.returncode == 1
    assert "NO_IK_SOLUTION" in unreachable.stderr and "Traceback" not in unreachable.stderr


def test_plan_goes_from_start_to_the_waypoint(ros, puma):
    path, model = puma
    ros.start("trajectory_server", {"robot": path})
    start, goal = np.zeros(6), np.array(Q)
    data = ok_json(run_cli(ros.env, "plan", "--from", *words(start), "--to", *words(goal), "--robot", path,
                           "--method", "quintic", "--duration", "2.0", "--points", "--json"))
    assert data["duration"] == pytest.approx(2.0)
    np.testing.assert_allclose(data["start"], start, atol=1e-9)
    np.testing.assert_allclose(data["end"], goal, atol=1e-9)
    assert data["points"][-1]["t"] == pytest.approx(2.0) and len(data["points"]) == data["samples"]
    too_fast = run_cli(ros.env, "plan", "--from", *words(start), "--to", *words(goal), "--robot", path,
                       "--velocity-scaling", "1.5")
    assert too_fast.returncode == 1 and "velocity_scaling" in too_fast.stderr


def test_dynamics_inverse_and_forward_match_the_library(ros, puma):
    path, model = puma
    ros.start("dynamics_server", {"robot": path})
    q, qd, qdd = np.array(Q), np.linspace(-1, 1, 6), np.linspace(0.5, -0.5, 6)
    data = ok_json(run_cli(ros.env, "dynamics", "--q", *words(q), "--qd", *words(qd), "--qdd", *words(qdd),
                           "--terms", "--json"))
    np.testing.assert_allclose(data["effort"], inverse_dynamics(model, q, qd, qdd), rtol=1e-9, atol=1e-9)
    assert np.array(data["mass_matrix"]).shape == (6, 6)
    tau = np.array(data["effort"])
    data = ok_json(run_cli(ros.env, "dynamics", "--q", *words(q), "--qd", *words(qd), "--effort", *words(tau),
                           "--method", "pinocchio", "--json"))
    np.testing.assert_allclose(data["acceleration"], forward_dynamics(model, q, qd, tau), atol=1e-7)
    np.testing.assert_allclose(data["acceleration"], qdd, atol=1e-7)
    short = run_cli(ros.env, "dynamics", "--q", "0", "0")
    assert short.returncode == 1 and "position" in short.stderr


def test_check_accepts_a_good_file_and_names_the_key_of_a_bad_one(tmp_path, robot_path):
    good = robot_path("puma560")
    data = ok_json(run_cli(os.environ, "check", good, "--json"))
    assert data["name"] == "puma560" and len(data["joints"]) == 6 and data["dynamics_ready"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(good).read().replace("dh_convention: modified", "dh_convention: sideways"))
    result = run_cli(os.environ, "check", str(bad))
    assert result.returncode == 1, result.stdout
    assert "bad.yaml" in result.stderr and "dh_convention" in result.stderr
    assert "Traceback" not in result.stderr
    missing = run_cli(os.environ, "check", str(tmp_path / "nowhere.yaml"), "--json")
    assert missing.returncode == 1 and json.loads(missing.stdout)["ok"] is False
    urdf = ok_json(run_cli(os.environ, "check", str(ROBOTS / "ur5.urdf"), "--json"))
    # a URDF states no acceleration limit: the loader's named default a_max = 5·v_max (issue 11)
    assert urdf["dh_convention"] == "urdf"
    assert urdf["joints"][0]["acceleration"] == 5.0 * urdf["joints"][0]["velocity"]
    continuous = tmp_path / "continuous.urdf"       # a continuous joint: lower = -inf -> null
    continuous.write_text((ROBOTS / "ur5.urdf").read_text().replace(
        '<joint name="shoulder_pan_joint" type="revolute">',
        '<joint name="shoulder_pan_joint" type="continuous">'))
    assert ok_json(run_cli(os.environ, "check", str(continuous), "--json"))["joints"][0]["lower"] is None


def test_check_strict_is_passed_to_the_loader_or_refused_clearly(robot_path):
    from inspect import signature

    from arm_kinematics.robot_files import load_robot
    result = run_cli(os.environ, "check", robot_path("puma560"), "--strict")
    if "strict" in signature(load_robot).parameters:
        assert result.returncode == 0, result.stderr
    else:
        assert result.returncode == 2 and "no strict mode" in result.stderr


@pytest.mark.parametrize("command, service", [
    (["fk"], "/compute_fk"),
    (["ik", "--xyz", "0.4", "0", "0.3", "--rpy", "0", "0", "0"], "/compute_ik"),
    (["plan", "--to", "0", "0", "0", "0", "0", "0", "--robot", "config/robots/puma560.yaml"],
     "/plan_trajectory"),
    (["dynamics", "--q", "0", "0", "0", "0", "0", "0"], "/compute_dynamics"),
])
def test_no_nodes_running_is_a_clear_error(ros, command, service):
    result = run_cli(ros.env, *command, "--timeout", "1.5")
    assert result.returncode == 3, result.stdout + result.stderr
    assert f"no {service} service" in result.stderr and "arm_bringup" in result.stderr
    assert f"ROS_DOMAIN_ID={ros.domain_id}" in result.stderr
    assert "Traceback" not in result.stderr


PUMA_FILE = ["--robot", "config/robots/puma560.yaml"]


@pytest.mark.parametrize("args, says", [
    (["fk", "--q", "a", "0", "0", "0", "0", "0"], "not a number"),   # no robot needed to say so
    (["fk", "--q", "0", "0", *PUMA_FILE], "needs 6 values"),
    (["fk", "--q", "joint_9=0.1", *PUMA_FILE], "unknown joint"),
    (["fk", "--q", "0", "joint_2=0.1"], "not a mix"),
    (["fk", "--q", "0", *"00000", "--robot", "config/robots/ur5.urdf", "--tip-link", "nowhere"], "tip_link"),
    (["--namespace", "left//arm", "estop"], "--namespace"),
    (["ik", "--xyz", "1", "2"], "expected 3 arguments"),
    (["ik", "--xyz", "1", "2", "3"], "one of the arguments --rpy --quat-xyzw is required"),
    (["plan", "--method", "warp"], "invalid choice"),
    (["plan"], "at least one waypoint"),
    (["teleport"], "invalid choice"),
])
def test_bad_arguments_exit_2_with_a_message(args, says):
    result = run_cli(os.environ, *args)
    assert result.returncode == 2, result.stdout + result.stderr
    assert says in result.stderr and "Traceback" not in result.stderr


def test_every_command_has_help_with_an_example():
    from arm_control.cli.main import commands
    names = sorted(commands())
    assert {"fk", "ik", "plan", "dynamics", "check"} <= set(names)
    top = run_cli(os.environ, "--help")
    assert top.returncode == 0 and all(n in top.stdout for n in names)
    for name in names:
        result = run_cli(os.environ, name, "--help")
        assert result.returncode == 0, result.stderr
        assert "examples:" in result.stdout and f"arm-suite {name}" in result.stdout
        assert "--json" in result.stdout


def test_ctrl_c_while_waiting_is_a_clean_exit_130(ros):
    import signal
    proc = subprocess.Popen([ARM_SUITE, "fk", "--timeout", "60"], env=ros.env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    # Its node on the graph = past start-up and waiting for /compute_fk.
    ros.spin_until(lambda: f"arm_suite_cli_{proc.pid}" in ros.node.get_node_names(), 40.0,
                   "the client's node")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err


def test_no_robot_description_is_a_clear_error(ros):
    """fk --q needs the joint names: without --robot they come from the suite, and no suite answers."""
    result = run_cli(ros.env, "fk", "--q", *"000000", "--timeout", "1.5")
    assert result.returncode == 3, result.stdout + result.stderr
    assert "no suite answered in the root namespace" in result.stderr
    assert "/robot_description" in result.stderr and "--robot FILE" in result.stderr
    assert "Traceback" not in result.stderr


def test_output_into_a_closed_pipe_exits_quietly(robot_path):
    """`arm-suite --help | head`: the reader leaves before anything is written; the command's own
    exit code, no traceback: --help of every command, a result, and a --json error."""
    from arm_control.cli.main import commands
    runs = [([*command, "--help"], 0) for command in [[], *([name] for name in sorted(commands()))]]
    runs += [(["check", robot_path("puma560")], 0), (["check", "nowhere.yaml", "--json"], 1)]
    for argv, code in runs:
        proc = subprocess.Popen([ARM_SUITE, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        proc.stdout.close()                 # before the interpreter has even started: the write fails
        err = proc.stderr.read()
        assert proc.wait(timeout=60) == code, (argv, err)
        assert "Traceback" not in err and "BrokenPipe" not in err, (argv, err)
