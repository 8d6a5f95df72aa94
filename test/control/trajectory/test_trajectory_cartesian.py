"""Cartesian straight lines on the planar 3R arm (config/robots/planar_3r.yaml) with a closed-form
IK written here (Craig §4.4's planar 3R solution), checked by the model's FK and by geometry."""
import pathlib

import numpy as np
import pytest

from arm_control.trajectory import (
    CartesianLimits,
    JointLimits,
    TrajectoryError,
    cartesian_line,
    check_limits,
    plan,
)
from arm_control.trajectory.cartesian import axis_angle_between
from arm_kinematics import RobotModel
from arm_kinematics.quaternions import quaternion_wxyz_from_matrix

ROBOT = pathlib.Path(__file__).resolve().parents[3] / "config" / "robots" / "planar_3r.yaml"
L1, L2, L3 = 0.5, 0.4, 0.2


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml(ROBOT)


def planar_pose(x, y, phi):
    c, s = np.cos(phi), np.sin(phi)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = x, y
    return T


def planar_ik(T_goal, seed):
    """Closed-form planar 3R IK: the wrist point, the law of cosines for θ2 (both elbows), the
    branch nearest the seed; every angle wrapped to the seed's revolution."""
    phi = np.arctan2(T_goal[1, 0], T_goal[0, 0])
    wx, wy = T_goal[0, 3] - L3 * np.cos(phi), T_goal[1, 3] - L3 * np.sin(phi)
    c2 = (wx**2 + wy**2 - L1**2 - L2**2) / (2 * L1 * L2)
    if abs(c2) > 1 + 1e-12:
        raise ValueError(f"wrist point at {np.hypot(wx, wy):.4f} m is out of reach")
    c2 = np.clip(c2, -1.0, 1.0)
    best = None
    for s2 in (np.sqrt(1 - c2**2), -np.sqrt(1 - c2**2)):
        t2 = np.arctan2(s2, c2)
        t1 = np.arctan2(wy, wx) - np.arctan2(L2 * s2, L1 + L2 * c2)
        q = np.array([t1, t2, phi - t1 - t2])
        q = seed + (q - seed + np.pi) % (2 * np.pi) - np.pi
        if best is None or np.linalg.norm(q - seed) < np.linalg.norm(best - seed):
            best = q
    return best


def _limits(model):
    return JointLimits.from_model(model)


def test_planar_ik_is_right(model):
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform([-3, 0.2, -2], [3, 2.4, 2])
        np.testing.assert_allclose(planar_ik(model.fk(q), q + 0.05), q, atol=1e-9)


def test_straight_line_with_slerped_orientation(model):
    q_start = np.array([0.3, 1.2, -0.8])
    T_goal = planar_pose(0.15, 0.75, 2.0)
    T_start = model.fk(q_start)
    samples = cartesian_line(model, q_start, T_goal, planar_ik, _limits(model), sample_period=0.01)
    poses = model.fk_batch(samples.positions)
    p0, p1 = T_start[:3, 3], T_goal[:3, 3]
    direction = (p1 - p0) / np.linalg.norm(p1 - p0)
    # on the line: no component across it; s from the position and s from the orientation agree
    offsets = poses[:, :3, 3] - p0
    across = offsets - np.outer(offsets @ direction, direction)
    assert np.max(np.linalg.norm(across, axis=1)) < 1e-9
    s_position = offsets @ direction / np.linalg.norm(p1 - p0)
    phi0 = np.arctan2(T_start[1, 0], T_start[0, 0])
    phi = np.unwrap(np.arctan2(poses[:, 1, 0], poses[:, 0, 0]))
    s_orientation = (phi - phi0) / (np.unwrap([phi0, 2.0])[1] - phi0)
    np.testing.assert_allclose(s_position, s_orientation, atol=1e-9)
    assert np.all(np.diff(s_position) >= -1e-12) and s_position[-1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(poses[-1], T_goal, atol=1e-9)
    # within the joint and Cartesian limits
    limits = _limits(model)
    assert check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration) == []
    speed = np.linalg.norm(np.gradient(poses[:, :3, 3], samples.times, axis=0), axis=1)
    assert np.max(speed) <= CartesianLimits().linear_velocity * 1.01
    # joint velocities (J⁺·twist) are the derivative of the joint positions
    fd = np.gradient(samples.positions, samples.times, axis=0)
    assert np.max(np.abs(fd[1:-1] - samples.velocities[1:-1])) < 1e-3


def test_fast_cartesian_limits_are_slowed_to_the_joint_limits(model):
    fast = CartesianLimits(linear_velocity=50.0, angular_velocity=50.0, linear_acceleration=500.0,
                           angular_acceleration=500.0)
    limits = _limits(model)
    samples = cartesian_line(model, np.array([0.3, 1.2, -0.8]), planar_pose(0.15, 0.75, 2.0), planar_ik,
                             limits, fast, sample_period=0.002, time_scaling="lspb")
    assert check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration) == []
    ratios = max(np.max(np.abs(samples.velocities) / limits.velocity),
                 np.max(np.abs(samples.accelerations) / limits.acceleration))
    assert ratios > 0.9                                   # the joints, not the Cartesian limits, bind


def test_unreachable_goal_names_the_first_unreachable_sample(model):
    q_start = np.array([0.3, 1.2, -0.8])
    with pytest.raises(TrajectoryError, match=r"unreachable at sample \d+ \(t = ") as error:
        cartesian_line(model, q_start, planar_pose(1.3, 0.0, 0.0), planar_ik, _limits(model))
    e = error.value
    assert e.code == "NO_IK_SOLUTION"
    T = e.details["pose"]
    wrist = T[:2, 3] - L3 * T[:2, 0]
    assert np.linalg.norm(wrist) > L1 + L2                  # really out of reach there...
    assert e.details["sample_index"] > 0 and e.details["s"] < 1.0
    assert f"sample {e.details['sample_index']}" in str(e)


def test_singular_goal_is_reported(model):
    q_start = np.array([0.3, 1.2, -0.8])
    stretched = planar_pose(L1 + L2 + L3, 0.0, 0.0)       # q = 0: the elbow fully stretched
    with pytest.raises(TrajectoryError, match="singular") as error:
        cartesian_line(model, q_start, stretched, planar_ik, _limits(model))
    assert error.value.code == "SINGULAR_CONFIGURATION"
    assert error.value.details["condition_number"] > 1e4
    assert error.value.details["s"] == pytest.approx(1.0)


def test_branch_jump_is_rejected(model):
    calls = {"n": 0}

    def flipping_ik(T_goal, seed):
        calls["n"] += 1
        q = planar_ik(T_goal, seed)
        if calls["n"] >= 20:             # the other elbow: same pose, different branch
            q = planar_ik(T_goal, np.array([seed[0], -seed[1], seed[2]]))
        return q

    with pytest.raises(TrajectoryError, match="left the solution branch") as error:
        cartesian_line(model, np.array([0.3, 1.2, -0.8]), planar_pose(0.15, 0.75, 2.0), flipping_ik,
                       _limits(model))
    assert error.value.code == "NO_IK_SOLUTION" and error.value.details["sample_index"] == 20


def test_wrong_ik_answer_is_caught_by_fk(model):
    with pytest.raises(TrajectoryError, match="FK of the IK solution misses"):
        cartesian_line(model, np.array([0.3, 1.2, -0.8]), planar_pose(0.15, 0.75, 2.0),
                       lambda T, seed: seed + 1e-3, _limits(model))


def test_dispatcher_chains_pose_waypoints(model):
    poses = [planar_pose(0.4, 0.6, 1.5), planar_pose(0.15, 0.75, 2.0), planar_pose(0.6, 0.3, 0.9)]
    s = plan("cartesian_line", np.array([0.3, 1.2, -0.8]), poses, _limits(model), model=model, ik=planar_ik)
    np.testing.assert_allclose(model.fk(s.positions[-1]), poses[-1], atol=1e-9)
    for t, T in zip(s.waypoint_times[1:], poses, strict=True):
        k = int(np.argmin(np.abs(s.times - t)))
        np.testing.assert_allclose(model.fk(s.positions[k]), T, atol=1e-9)
    with pytest.raises(TrajectoryError, match="waypoint 1: cartesian_line: the path is unreachable") as error:
        plan("cartesian_line", np.array([0.3, 1.2, -0.8]), [poses[0], planar_pose(1.5, 0.0, 0.0)],
             _limits(model), model=model, ik=planar_ik)
    assert error.value.details["waypoint_index"] == 1


def test_quaternion_and_axis_angle_helpers():
    rng = np.random.default_rng(5)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, np.pi)
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        w, x, y, z = quaternion_wxyz_from_matrix(R)
        sign = np.sign(w) if w != 0 else 1.0
        np.testing.assert_allclose(sign * np.array([w, x, y, z]),
                                   np.concatenate(([np.cos(angle / 2)], np.sin(angle / 2) * axis)), atol=1e-9)
        k, theta = axis_angle_between(np.eye(3), R)
        assert theta == pytest.approx(angle, abs=1e-9)
        if angle < np.pi - 1e-6:
            np.testing.assert_allclose(k, axis, atol=1e-8)


def test_scaling_slows_the_tool(model):
    q_start = np.array([0.3, 1.2, -0.8])
    goal = planar_pose(0.15, 0.75, 2.0)
    full = plan("cartesian_line", q_start, [goal], _limits(model), model=model, ik=planar_ik,
                sample_period=0.002)
    half = plan("cartesian_line", q_start, [goal], _limits(model), model=model, ik=planar_ik,
                sample_period=0.002, velocity_scaling=0.5, acceleration_scaling=0.5)
    speed = [np.max(np.linalg.norm(np.gradient(model.fk_batch(s.positions)[:, :3, 3], s.times, axis=0),
                                   axis=1)) for s in (full, half)]
    assert speed[1] <= 0.5 * CartesianLimits().linear_velocity * 1.01
    assert half.duration > full.duration * 1.9
