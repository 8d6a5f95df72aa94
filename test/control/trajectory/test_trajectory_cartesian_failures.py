"""Contracts of cartesian.py, its failures: every error a Cartesian line or path can raise, with
the sample, joint or waypoint it names, and the joint limits that stretch a line (issue 14's
mutation holes; on the made-up Cartesian robot of cartesian_robot.py)."""

from types import SimpleNamespace

import numpy as np
import pytest
from cartesian_robot import PointRobot, error_of, limits, pose

from arm_control.trajectory.cartesian import (
    CartesianLimits,
    _describe_pose,
    _time_scaling,
    cartesian_line,
    cartesian_path,
)
from arm_kinematics.rotations import rotation_z


def test_ik_failures_name_the_sample_and_keep_the_cause():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.3, 0.0, 0.0])

    def failing(T, seed):
        raise RuntimeError("no luck")

    e = error_of(cartesian_line, robot, q0, goal, failing, limits(), sample_period=0.1)
    assert e.code == "NO_IK_SOLUTION" and isinstance(e.__cause__, RuntimeError)
    assert e.details["sample_index"] == 1 and e.details["time"] == 0.1 and 0.0 < e.details["s"] < 0.1
    assert np.allclose(e.details["pose"][:3, 3], [0.3 * e.details["s"], 0, 0])
    assert e.message.startswith("cartesian_line: the path is unreachable at sample 1 (t = 0.1 s, s = ")
    assert e.message.endswith(f"{_describe_pose(e.details['pose'])}): no luck")
    for answer in (None, np.zeros(5), np.full(6, np.nan), [[0.0] * 6, [0.0] * 6]):
        e = error_of(
            cartesian_line, robot, q0, goal, lambda T, seed, a=answer: a, limits(), sample_period=0.1
        )
        assert e.code == "NO_IK_SOLUTION" and e.details["sample_index"] == 1
        assert e.message.startswith("cartesian_line: the path is unreachable at sample 1 (t = 0.1 s")
        assert e.message.endswith(")")
    seeds = []

    def recording(T, seed):
        seeds.append(seed)
        out = robot.ik(T, seed)
        seed[:] = 99.0  # a caller's scribble does not reach the samples
        return out

    s = cartesian_line(robot, q0, goal, recording, limits(), sample_period=0.1)
    assert np.allclose(s.positions[:, 1:], 0.0) and np.all(np.diff(s.positions[:, 0]) >= 0)
    assert np.array_equal(seeds[0], np.full(6, 99.0)) and len(seeds) == len(s) - 1
    # an IK answer as a 1×n row is accepted
    row = cartesian_line(robot, q0, goal, lambda T, seed: robot.ik(T, seed)[None], limits())
    assert row.positions[-1] == pytest.approx([0.3, 0, 0, 0, 0, 0])
    # an IK answer as a list of floats is accepted
    assert len(cartesian_line(robot, q0, goal, lambda T, seed: list(robot.ik(T, seed)), limits())) > 2


def test_branch_jump_names_the_joint_and_the_step():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.3, 0.0, 0.0])
    e = error_of(cartesian_line, robot, q0, goal, robot.ik, limits(), sample_period=0.1, max_joint_step=0.005)
    assert e.code == "NO_IK_SOLUTION" and e.details["sample_index"] >= 1
    i = e.details["sample_index"]
    assert e.message.startswith("cartesian_line: q0 jumps ")
    assert (
        f"(> 0.005) between samples {i - 1} and {i}: the IK left the solution branch at sample {i} "
        in e.message
    )
    # a per-joint step: the joint named is the one furthest beyond its own step (only y moves;
    # then x jumps more than y, but y more over its step)
    for goal_xy in ([0.0, 0.3], [0.3, 0.2]):
        e = error_of(
            cartesian_line,
            robot,
            q0,
            pose([*goal_xy, 0.0]),
            robot.ik,
            limits(),
            sample_period=0.1,
            max_joint_step=[1.0, 0.01, 1.0, 1.0, 1.0, 1.0],
        )
        assert e.message.startswith("cartesian_line: q1 jumps "), goal_xy

    # the default step is max(0.25, 2·v_max·period): 0.25 rad here, a larger v_max allows more
    def jumping(T, seed):
        q = robot.ik(T, seed)
        q[2] = 0.0 if T[0, 3] < 0.15 else 0.3  # a jump of 0.3 in z half way
        return q

    def fk(q):
        return robot.fk(np.concatenate((q[:2], [0.0], q[3:])))

    flat = SimpleNamespace(fk=fk, jacobian=robot.jacobian)
    e = error_of(cartesian_line, flat, q0, goal, jumping, limits(v=1.0), sample_period=0.1)
    assert e.message.startswith("cartesian_line: q2 jumps 0.3 (> 0.25)")
    s = cartesian_line(flat, q0, goal, jumping, limits(v=2.0), sample_period=0.1)
    assert s.positions[-1, 2] == 0.3


def test_fk_mismatch_and_singular_jacobian_are_reported_with_the_sample():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.3, 0.0, 0.0], rotation_z(0.2))
    off = SimpleNamespace(fk=lambda q: robot.fk(q) @ pose([2e-5, 0, 0]), jacobian=robot.jacobian)
    e = error_of(
        cartesian_line, off, q0, goal, robot.ik, limits(), sample_period=0.1, T_start=pose([0, 0, 0])
    )
    assert e.code == "NO_IK_SOLUTION" and e.details["sample_index"] == 0
    assert e.message.startswith(
        "cartesian_line: FK of the IK solution misses the path by 2e-05 m, 0 rad at sample 0 (t = 0 s, s = 0;"
    )
    cartesian_line(
        off, q0, goal, robot.ik, limits(), sample_period=0.1, position_tolerance=3e-5, T_start=pose([0, 0, 0])
    )
    turned = SimpleNamespace(
        fk=lambda q: robot.fk(q) @ pose([0, 0, 0], rotation_z(2e-5)), jacobian=robot.jacobian
    )
    e = error_of(cartesian_line, turned, q0, goal, robot.ik, limits(), T_start=pose([0, 0, 0]))
    assert e.message.startswith("cartesian_line: FK of the IK solution misses the path by 0 m, 2e-05 rad")
    cartesian_line(turned, q0, goal, robot.ik, limits(), T_start=pose([0, 0, 0]), orientation_tolerance=3e-5)
    # the condition number bound is inclusive
    J = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 100.0])
    cartesian_line(robot, q0, goal, robot.ik, limits(), jacobian=lambda q: J, max_condition_number=100.0)
    e = error_of(
        cartesian_line, robot, q0, goal, robot.ik, limits(), jacobian=lambda q: J, max_condition_number=99.0
    )
    assert e.code == "SINGULAR_CONFIGURATION" and e.details["condition_number"] == pytest.approx(100.0)
    assert e.details["sample_index"] == 0 and isinstance(e.details["condition_number"], float)
    assert e.message.startswith(
        "cartesian_line: the Jacobian is singular (condition number 100 > 99) at sample 0 (t = 0 s"
    )
    # the model's own Jacobian is used when none is given
    sing = SimpleNamespace(fk=robot.fk, jacobian=lambda q: np.zeros((6, 6)))
    assert error_of(cartesian_line, sing, q0, goal, robot.ik, limits()).code == "SINGULAR_CONFIGURATION"


def test_joint_limits_stretch_the_line_or_fail_by_name():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.3, 0.0, 0.0])
    fast = CartesianLimits(10.0, 10.0, 100.0, 100.0)
    slow = limits(v=0.2, a=0.5)
    s = cartesian_line(robot, q0, goal, robot.ik, slow, fast, sample_period=0.01)
    v, a = np.max(np.abs(s.velocities[:, 0])), np.max(np.abs(s.accelerations[:, 0]))
    assert v <= 0.2 * (1 + 1e-7) and a <= 0.5 * (1 + 1e-7) and max(v / 0.2, a / 0.5) > 0.9
    e = error_of(cartesian_line, robot, q0, goal, robot.ik, slow, fast, duration=0.5)
    assert e.code == "JOINT_LIMIT_VIOLATED" and e.details["joint"] == "q0"
    assert e.message.startswith("cartesian_line: velocity of q0 is ")
    assert set(e.details) == {"joint", "time", "value", "limit"}
    # the worst sample: the quintic's peak speed 1.875·0.3/0.5 m/s at t = T/2
    assert e.details["time"] == pytest.approx(0.25) and e.details["value"] == pytest.approx(1.125)
    assert e.details["limit"] == 0.2
    e = error_of(cartesian_line, robot, q0, goal, robot.ik, limits(upper=0.2))
    assert e.code == "JOINT_LIMIT_VIOLATED" and e.details["limit"] == 0.2 and e.details["value"] > 0.2
    assert e.message.startswith("cartesian_line: position of q0 is ")
    # a joint that can never be fast enough: stretched six times, then given up
    passes = {"n": 0}

    def stiff(q):
        passes["n"] += int(not np.any(q))  # sample 0 of a pass is at q = 0
        return np.diag([1.5 ** -passes["n"]] + [1.0] * 5)  # each pass needs 1.5x the joint speed

    e = error_of(
        cartesian_line,
        robot,
        q0,
        goal,
        robot.ik,
        slow,
        jacobian=stiff,
        max_condition_number=np.inf,
        sample_period=0.05,
    )
    assert passes["n"] == 6
    assert e.code == "PLANNING_FAILED"
    assert e.message == "cartesian_line: could not time the path within the joint limits"


def test_cartesian_path_chains_lines_shares_the_duration_and_names_the_waypoint():
    robot = PointRobot()
    q0 = np.zeros(6)
    poses = [pose([0.2, 0.0, 0.0]), pose([0.2, 0.2, 0.0], rotation_z(0.3))]
    s = cartesian_path(robot, q0, poses, robot.ik, limits(), duration=4.0, sample_period=0.1)
    assert s.duration == pytest.approx(4.0) and np.allclose(s.waypoint_times, [0.0, 2.0, 4.0])
    assert np.allclose(s.positions[20], [0.2, 0, 0, 0, 0, 0]) and np.allclose(
        s.positions[-1], [0.2, 0.2, 0, 0, 0, 0.3]
    )
    assert (s.method, s.joint_names) == ("cartesian_line", limits().names)
    # scaling the Cartesian limits (velocity, acceleration) slows the path accordingly
    c = CartesianLimits(0.1, 1.0, 0.2, 3.0)
    full = cartesian_path(robot, q0, poses[:1], robot.ik, limits(), c, sample_period=0.1)
    fastest = _time_scaling("quintic", 0.1 / 0.2, 0.2 / 0.2, 0.0)[1]
    assert full.duration == pytest.approx(fastest)
    slow_v = cartesian_path(
        robot, q0, poses[:1], robot.ik, limits(), c, scaling=(0.5, 1.0), sample_period=0.1
    )
    assert slow_v.duration == pytest.approx(_time_scaling("quintic", 0.25, 1.0, 0.0)[1])
    slow_a = cartesian_path(
        robot, q0, poses[:1], robot.ik, limits(), c, scaling=(1.0, 0.01), sample_period=0.1
    )
    assert slow_a.duration == pytest.approx(_time_scaling("quintic", 0.5, 0.01, 0.0)[1])
    turn = [pose([0, 0, 0], rotation_z(0.5))]
    cw = CartesianLimits(1.0, 0.5, 1.0, 0.25)
    assert cartesian_path(
        robot, q0, turn, robot.ik, limits(), cw, scaling=(0.5, 1.0), sample_period=0.1
    ).duration == pytest.approx(_time_scaling("quintic", 0.5, 0.5, 0.0)[1])
    assert cartesian_path(
        robot, q0, turn, robot.ik, limits(), cw, scaling=(1.0, 0.5), sample_period=0.1
    ).duration == pytest.approx(_time_scaling("quintic", 1.0, 0.25, 0.0)[1])
    lspb = cartesian_path(
        robot, q0, poses[:1], robot.ik, limits(), c, time_scaling="lspb", sample_period=0.02
    )
    assert lspb.duration == pytest.approx(_time_scaling("lspb", 0.5, 1.0, 0.0)[1])
    assert (
        np.diff(cartesian_path(robot, q0, poses[:1], robot.ik, limits()).times)[0] == 0.01
    )  # the default period
    # options reach each line
    e = error_of(cartesian_path, robot, q0, poses, robot.ik, limits(), max_joint_step=1e-4)
    assert e.details["waypoint_index"] == 0 and e.message.startswith("waypoint 0: cartesian_line: q0 jumps")
    assert str(e) == e.message
    bad = [poses[0], np.eye(3)]
    e = error_of(cartesian_path, robot, q0, bad, robot.ik, limits())
    assert e.details == {"field": "goal pose", "waypoint_index": 1}
    assert (
        e.message == "waypoint 1: cartesian_line: the goal pose is not a 4×4 homogeneous transform "
        "with a proper rotation"
    )


def test_cartesian_path_without_an_ik_uses_solve_ik_or_says_it_is_missing(monkeypatch):
    import sys

    import arm_kinematics.ik

    robot = PointRobot()
    calls = []

    def solve_ik(model, T_goal, seed=None):
        calls.append(model)
        return SimpleNamespace(success=True, q=model.ik(T_goal, seed))

    monkeypatch.setattr(arm_kinematics.ik, "solve_ik", solve_ik)
    s = cartesian_path(robot, np.zeros(6), [pose([0.1, 0.0, 0.0])], None, limits(), sample_period=0.1)
    assert np.allclose(s.positions[-1], [0.1, 0, 0, 0, 0, 0]) and calls and all(m is robot for m in calls)
    monkeypatch.setitem(sys.modules, "arm_kinematics.ik", None)  # the import fails
    e = error_of(cartesian_path, robot, np.zeros(6), [pose([0.1, 0.0, 0.0])], None, limits())
    assert (e.code, e.details) == ("INVALID_REQUEST", {"field": "ik"}) and isinstance(
        e.__cause__, ImportError
    )
    assert (
        e.message == "cartesian_line needs an ik(T_goal, seed) callable (arm_kinematics.ik is not available)"
    )


def test_a_given_duration_under_one_second_is_kept():
    for kind in ("quintic", "lspb"):
        build, fastest = _time_scaling(kind, 100.0, 100.0, 0.5)
        assert build(1.0).duration == 0.5 and fastest < 0.5
        build, _ = _time_scaling(kind, 100.0, 100.0, -1.0)  # not > 0: the fastest
        assert build(1.0).duration == pytest.approx(fastest)


def test_defaults_bound_the_condition_number_and_a_tiny_turn_is_a_move():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.1, 0.0, 0.0])
    J = np.diag([1.0] * 5 + [10000.5])  # just above the default bound 1e4
    e = error_of(cartesian_line, robot, q0, goal, robot.ik, limits(), jacobian=lambda q: J, sample_period=0.1)
    assert e.code == "SINGULAR_CONFIGURATION"
    turn = pose([0.0, 0.0, 0.0], rotation_z(1e-6))
    s = cartesian_line(robot, q0, turn, robot.ik, limits(), sample_period=0.1)
    assert len(s) > 1 and s.positions[-1, 5] == pytest.approx(1e-6)
    # a given duration under one second that is too short is refused too
    e = error_of(cartesian_line, robot, q0, pose([0.3, 0.0, 0.4]), robot.ik, limits(), duration=0.5)
    assert e.code == "INVALID_REQUEST" and e.details["field"] == "duration"
