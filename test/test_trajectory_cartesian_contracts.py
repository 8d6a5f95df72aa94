"""Contracts of cartesian.py on a made-up 6-joint "Cartesian robot" (q = position and rotation
vector, so the IK and the Jacobian are exact and cheap) and a 7-joint redundant variant: the
limits record, the path, the time scalings, every error and its details (issue 14's mutation holes)."""

from types import SimpleNamespace

import numpy as np
import pytest

from arm_control.trajectory.cartesian import (
    CartesianLimits,
    StraightLine,
    _describe_pose,
    _time_scaling,
    cartesian_line,
    cartesian_path,
    ik_from_solver,
)
from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.records import TrajectoryError
from arm_kinematics.rotations import axis_angle_from_matrix, matrix_from_axis_angle, rotation_z


def pose(p, R=None):
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = p
    return T


class PointRobot:
    """q = (x, y, z, rotation vector); a 7th joint, if any, adds to x (a redundant arm)."""

    def __init__(self, n=6):
        self.n = n

    def fk(self, q):
        q = np.asarray(q, float)
        angle = np.linalg.norm(q[3:6])
        R = np.eye(3) if angle == 0.0 else matrix_from_axis_angle(q[3:6] / angle, angle)
        p = q[:3].copy()
        if self.n > 6:
            p[0] += q[6]
        return pose(p, R)

    def jacobian(self, q):
        # exact along a path from R = I about a fixed axis (the rotation vector grows linearly)
        J = np.eye(6)
        return np.hstack((J, np.eye(6)[:, :1])) if self.n > 6 else J

    def ik(self, T, seed):
        K, angle = axis_angle_from_matrix(T[:3, :3])
        q = np.concatenate((T[:3, 3], np.asarray(K) * angle))
        if self.n > 6:
            q = np.append(q, seed[6])
            q[0] -= seed[6]
        return q


def limits(n=6, v=10.0, a=100.0, lower=-10.0, upper=10.0):
    return JointLimits([lower] * n, [upper] * n, [v] * n, [a] * n, names=[f"q{i}" for i in range(n)])


def error_of(call, *args, **kwargs):
    with pytest.raises(TrajectoryError) as info:
        call(*args, **kwargs)
    return info.value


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
