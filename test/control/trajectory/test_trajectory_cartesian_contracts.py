"""Contracts of cartesian.py on the made-up Cartesian robot of cartesian_robot.py: the limits
record, the path, the time scalings, the samples of a line (issue 14's mutation holes; the errors
are in test_trajectory_cartesian_failures.py)."""

from types import SimpleNamespace

import numpy as np
import pytest
from cartesian_robot import PointRobot, error_of, limits, pose

from arm_control.trajectory.cartesian import (
    CartesianLimits,
    StraightLine,
    _describe_pose,
    _time_scaling,
    cartesian_line,
    ik_from_solver,
)
from arm_kinematics.rotations import matrix_from_axis_angle, rotation_z


def test_cartesian_limits_defaults_and_checks():
    c = CartesianLimits()
    assert (c.linear_velocity, c.angular_velocity, c.linear_acceleration, c.angular_acceleration) == (
        0.25,
        1.0,
        1.0,
        3.0,
    )
    for name in ("linear_velocity", "angular_velocity", "linear_acceleration", "angular_acceleration"):
        for bad in (0.0, -1.0, np.inf, np.nan):
            with pytest.raises(ValueError) as info:
                CartesianLimits(**{name: bad})
            assert str(info.value) == f"CartesianLimits.{name} must be finite and > 0, got {bad}"


def test_straight_line_geometry_twist_and_path_limits():
    R1 = rotation_z(0.8)
    line = StraightLine(pose([1.0, 0.0, 0.0]), pose([1.0, 3.0, 4.0], R1))
    assert line.length == 5.0 and line.angle == pytest.approx(0.8)
    assert np.allclose(line.displacement, [0, 3, 4]) and np.allclose(line.axis_B, [0, 0, 1])
    mid = line.pose(0.5)
    assert np.allclose(mid[:3, 3], [1.0, 1.5, 2.0]) and np.allclose(mid[:3, :3], rotation_z(0.4))
    assert np.array_equal(mid[3], [0, 0, 0, 1])
    assert np.allclose(line.twist(2.0), [0, 6, 8, 0, 0, 1.6])
    c = CartesianLimits(1.0, 2.0, 3.0, 4.0)
    assert line.path_limits(c) == pytest.approx((min(1.0 / 5.0, 2.0 / 0.8), min(3.0 / 5.0, 4.0 / 0.8)))
    assert line.path_limits(CartesianLimits(10.0, 0.5, 10.0, 0.25)) == pytest.approx((0.5 / 0.8, 0.25 / 0.8))
    turn = StraightLine(pose([0, 0, 0]), pose([0, 0, 0], rotation_z(0.5)))
    assert turn.path_limits(c) == pytest.approx((4.0, 8.0))
    move = StraightLine(pose([0, 0, 0]), pose([0, 0, 2.0]))
    assert move.path_limits(c) == pytest.approx((0.5, 1.5))
    assert StraightLine(pose([0, 0, 0]), pose([0, 0, 0])).path_limits(c) == (np.inf, np.inf)
    # the axis in {B} is R_0 K̂ (a start orientation that is not the identity)
    R0 = matrix_from_axis_angle([1.0, 0.0, 0.0], 0.5)
    tilted = StraightLine(pose([0, 0, 0], R0), pose([0, 0, 0], R0 @ rotation_z(0.3)))
    assert np.allclose(tilted.axis, [0, 0, 1]) and np.allclose(tilted.axis_B, R0 @ [0, 0, 1])


@pytest.mark.parametrize("which", ["start pose", "goal pose"])
def test_straight_line_rejects_a_pose_that_is_not_a_transform(which):
    mirror = pose([0, 0, 0], np.diag([1.0, 1.0, -1.0]))
    sheared = pose([0, 0, 0], np.array([[1.0, 0.1, 0], [0, 1, 0], [0, 0, 1]]))
    nan = pose([np.nan, 0, 0])
    # off by 1e-8: accepted before (atol 1e-6), then a plain ValueError from axis_angle_from_matrix
    loose = pose([0, 0, 0], np.eye(3) + 1e-8)
    for bad in (np.eye(3), mirror, sheared, nan, np.eye(4)[:3], loose):
        args = (bad, np.eye(4)) if which == "start pose" else (np.eye(4), bad)
        e = error_of(StraightLine, *args)
        assert e.code == "INVALID_REQUEST" and e.details == {"field": which}
        assert e.message == (
            f"cartesian_line: the {which} is not a 4×4 homogeneous transform with a proper rotation"
        )
    StraightLine(pose([0, 0, 0], np.eye(3) + 1e-10), np.eye(4))  # roundoff is tolerated


def test_time_scalings_fastest_and_given_duration():
    build, fastest = _time_scaling("quintic", 2.0, 3.0, 0.0)
    assert fastest == pytest.approx(max(1.875 / 2.0, np.sqrt(10.0 / np.sqrt(3.0) / 3.0)))
    assert build(1.0).duration == pytest.approx(fastest) and build(2.0).duration == pytest.approx(2 * fastest)
    s, sdot, _ = build(1.0).evaluate(np.linspace(0.0, fastest, 201))
    assert s[0, 0] == 0.0 and s[-1, 0] == pytest.approx(1.0)
    assert np.max(np.abs(sdot)) <= 2.0 * (1 + 1e-9)
    build, fastest = _time_scaling("quintic", 100.0, 0.5, 4.0)
    assert fastest == pytest.approx(np.sqrt(10.0 / np.sqrt(3.0) / 0.5)) and build(1.0).duration == 4.0
    build, fastest = _time_scaling("lspb", 0.5, 2.0, 0.0)
    assert fastest == pytest.approx(1.0 / 0.5 + 0.5 / 2.0)  # cruise time + one blend
    scaling = build(2.0)
    assert scaling.duration == pytest.approx(2 * fastest)
    _, sdot, sddot = scaling.evaluate(np.linspace(0.0, scaling.duration, 401))
    assert np.max(np.abs(sddot)) == pytest.approx(2.0 / 4.0)  # s̈ scaled by 1/c²
    build, fastest = _time_scaling("lspb", 0.5, 2.0, 5.0)
    assert build(1.0).duration == 5.0 and fastest == pytest.approx(2.25)
    e = error_of(_time_scaling, "cubic", 1.0, 1.0, 0.0)
    assert (e.code, e.details) == ("INVALID_REQUEST", {"field": "time_scaling"})
    assert e.message == "time_scaling must be 'quintic' or 'lspb', got 'cubic'"


def test_ik_from_solver_passes_model_seed_and_options():
    calls = []

    def solve_ik(model, T_goal, seed, **options):
        calls.append((model, T_goal, seed, options))
        ok = options["tolerance"] > 0
        return SimpleNamespace(success=ok, q=np.array([1.0, 2.0]), position_error=0.5)

    ik = ik_from_solver(solve_ik, "model", tolerance=1.0)
    assert np.array_equal(ik("T", "seed"), [1.0, 2.0])
    assert calls == [("model", "T", "seed", {"tolerance": 1.0})]
    with pytest.raises(ValueError) as info:
        ik_from_solver(solve_ik, "model", tolerance=-1.0)("T", "seed")
    assert str(info.value) == "solve_ik found no solution (position error 0.5)"
    bare = ik_from_solver(lambda model, T, seed: SimpleNamespace(success=False, q=None), None)
    with pytest.raises(ValueError, match=r"^solve_ik found no solution \(position error \?\)$"):
        bare("T", None)


def test_describe_pose_rounds_position_and_quaternion():
    text = _describe_pose(pose([0.1234567891, -2.0, 1e-9], rotation_z(np.pi / 2)))
    h = round(np.sqrt(0.5), 6)
    assert text == f"position [0.123457, -2.0, 0.0] m, orientation quaternion wxyz [{h}, 0.0, 0.0, {h}]"


def test_a_line_of_zero_length_is_one_sample_at_rest():
    robot = PointRobot()
    q = np.array([0.1, 0.2, 0.3, 0.0, 0.0, 0.2])
    s = cartesian_line(robot, q, robot.fk(q), robot.ik, limits())
    assert np.array_equal(s.times, [0.0]) and np.array_equal(s.positions, [q])
    assert np.array_equal(s.velocities, np.zeros((1, 6))) and np.array_equal(
        s.accelerations, np.zeros((1, 6))
    )
    assert (s.method, s.duration, s.joint_names) == ("cartesian_line", 0.0, limits().names)
    assert np.array_equal(s.waypoint_times, [0.0, 0.0])
    assert s.positions is not q and s.velocities is not s.accelerations
    ints = cartesian_line(robot, [0, 0, 0, 0, 0, 0], robot.fk(np.zeros(6)), robot.ik, limits())
    assert ints.positions.dtype == float  # integer joint values come back as float
    # a tiny move is still a move
    q1 = q + [1e-6, 0, 0, 0, 0, 0]
    assert len(cartesian_line(robot, q, robot.fk(q1), robot.ik, limits(), sample_period=0.05)) > 1


def test_line_samples_match_the_path_and_its_derivatives():
    robot = PointRobot()
    q0 = np.zeros(6)
    goal = pose([0.3, 0.0, 0.4], rotation_z(0.6))
    for kind in ("quintic", "lspb"):
        s = cartesian_line(robot, q0, goal, robot.ik, limits(), sample_period=0.01, time_scaling=kind)
        build, fastest = _time_scaling(kind, 0.25 / 0.5, 1.0 / 0.5, 0.0)
        assert s.duration == pytest.approx(fastest) and s.times[-1] == s.duration
        assert np.array_equal(s.waypoint_times, [0.0, s.duration])
        assert (s.method, s.joint_names) == ("cartesian_line", limits().names)
        sc, sdot, _ = (x[:, 0] for x in build(1.0).evaluate(s.times))
        sc[-1] = 1.0
        want = np.outer(sc, [0.3, 0.0, 0.4, 0.0, 0.0, 0.6])
        assert np.allclose(s.positions, want, atol=1e-12)
        assert np.allclose(s.velocities, np.outer(sdot, [0.3, 0.0, 0.4, 0.0, 0.0, 0.6]), atol=1e-12)
        assert np.allclose(s.accelerations, np.gradient(s.velocities, s.times, axis=0, edge_order=2))
    # a given duration is kept; one shorter than the fastest is refused with the minimum
    s = cartesian_line(robot, q0, goal, robot.ik, limits(), duration=5.0, sample_period=0.1)
    assert s.duration == 5.0 and len(s) == 51
    fastest = _time_scaling("quintic", 0.5, 2.0, 0.0)[1]
    cartesian_line(robot, q0, goal, robot.ik, limits(), duration=fastest, sample_period=0.1)
    e = error_of(cartesian_line, robot, q0, goal, robot.ik, limits(), duration=0.9 * fastest)
    assert e.code == "INVALID_REQUEST" and e.details == {
        "field": "duration",
        "minimum": pytest.approx(fastest),
    }
    assert e.message == (
        f"cartesian_line: duration {0.9 * fastest:.6g} s is shorter than the fastest "
        f"within the Cartesian limits, {fastest:.6g} s"
    )


def test_a_start_pose_other_than_fk_and_a_short_line():
    robot = PointRobot()
    q0 = np.zeros(6)
    s = cartesian_line(
        robot, q0, pose([0.0, 0.0, 0.01]), robot.ik, limits(), sample_period=0.5, T_start=robot.fk(q0)
    )
    assert len(s) == 2  # two samples: velocities by differences
    assert np.allclose(s.velocities, [[0, 0, 0.01 / s.duration, 0, 0, 0]] * 2)
    assert np.array_equal(s.accelerations, np.zeros((2, 6)))
    s = cartesian_line(robot, q0, pose([0.0, 0.0, 0.01]), robot.ik, limits(), sample_period=0.15)
    assert len(s) == 3 and np.allclose(s.velocities[[0, 2]], 0.0, atol=1e-12)
    assert np.allclose(s.accelerations, np.gradient(s.velocities, s.times, axis=0, edge_order=2))
    assert np.max(np.abs(s.accelerations)) > 0.0  # three samples are enough for accelerations


def test_redundant_arm_velocities_are_differences_of_positions():
    robot = PointRobot(7)
    q0 = np.zeros(7)
    goal = pose([0.2, 0.1, 0.0], rotation_z(0.3))
    s = cartesian_line(robot, q0, goal, robot.ik, limits(7), sample_period=0.02)
    assert np.allclose(s.velocities, np.gradient(s.positions, s.times, axis=0))
    assert np.allclose(s.accelerations, np.gradient(s.velocities, s.times, axis=0, edge_order=2))
    assert np.allclose(s.positions[-1], [0.2, 0.1, 0, 0, 0, 0.3, 0])
