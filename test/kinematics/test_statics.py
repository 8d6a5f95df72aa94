"""Statics (F24, F25): inward force/moment propagation and τ = Jᵀ F must agree.

References: the two formulations against each other on every robot (and the URDF robot), the
Pinocchio LOCAL Jacobian (τ = J_localᵀ F), Craig's Example 5.7 closed form for the two-link
arm, rigid-body wrench transport for the base reaction, and a lever-arm example by hand.
"""
import pathlib

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import ROBOT_FILES, ROBOTS, load, sample

from arm_kinematics import RobotModel
from arm_kinematics.pinocchio_model import build_pinocchio_model
from arm_kinematics.robot_description import description_from_dict
from arm_kinematics.statics import inward_force_step, joint_torques_from_wrench, link_forces, static_torques

FILES = ROBOT_FILES


@pytest.fixture(scope="module", params=FILES, ids=lambda p: pathlib.Path(p).name)
def robot(request):
    return load(request.param)


def test_inward_step_is_a_lever_arm():
    # {i+1} sits at P = (0, 0.5, 0) of {i}, turned 90° about z (x_{i+1} = y_i, y_{i+1} = -x_i).
    # 2 N along x_{i+1} is 2 N along y_i through P: no moment about {i}'s origin, the 0.3 N·m
    # moment carries over. 2 N along -y_{i+1} is 2 N along x_i: P × f = (0, 0, -1) N·m.
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[1, 3] = 0.5
    f, n = inward_force_step(T, [2.0, 0.0, 0.0], [0.0, 0.0, 0.3])
    assert np.allclose(f, [0.0, 2.0, 0.0]) and np.allclose(n, [0.0, 0.0, 0.3])
    f, n = inward_force_step(T, [0.0, -2.0, 0.0], np.zeros(3))
    assert np.allclose(f, [2.0, 0.0, 0.0]) and np.allclose(n, [0.0, 0.0, -1.0])


def test_propagation_and_jacobian_transpose_agree(robot):
    rng = np.random.default_rng(40)
    for q in sample(robot, rng, 100):
        for frame in ("tool", "base", "station", "link_1"):
            wrench = rng.normal(size=6)
            tau = link_forces(robot, q, wrench, frame).tau
            assert np.abs(tau - static_torques(robot, q, wrench, frame)).max() < 1e-12, frame


def test_jacobian_transpose_with_pinocchio_local_jacobian(robot):
    pm = build_pinocchio_model(robot)
    data = pm.createData()
    tool = pm.getFrameId("tool")
    rng = np.random.default_rng(41)
    for q in sample(robot, rng, 100):
        wrench = rng.normal(size=6)
        J = pin.computeFrameJacobian(pm, data, q, tool, pin.LOCAL)   # [v; ω] of the tool in tool axes
        assert np.abs(link_forces(robot, q, wrench).tau - joint_torques_from_wrench(J, wrench)).max() < 1e-12


def test_base_reaction_is_the_tool_wrench_moved_to_the_base(robot):
    rng = np.random.default_rng(42)
    for q in sample(robot, rng, 20):
        wrench = rng.normal(size=6)
        T = robot.fk(q)
        f0 = T[:3, :3] @ wrench[:3]
        n0 = T[:3, :3] @ wrench[3:] + np.cross(T[:3, 3], f0)
        forces = link_forces(robot, q, wrench)
        assert np.allclose(forces.f[0], f0, rtol=0, atol=1e-12)
        assert np.allclose(forces.n[0], n0, rtol=0, atol=1e-12)
        # and every ^i f_i is the same force seen in {i}
        frames = robot.link_frames(q)
        assert forces.f.shape == forces.n.shape == (robot.n + 1, 3)
        for i in range(1, robot.n + 1):
            assert np.allclose(frames[i][:3, :3] @ forces.f[i], f0, rtol=0, atol=1e-12)
            # and ^i n_i is the same wrench's moment about the origin of {i} (mutation survivor:
            # the moments of the links in between were unchecked)
            R, p = frames[i][:3, :3], frames[i][:3, 3]
            assert np.allclose(R @ forces.n[i], n0 - np.cross(p, f0), rtol=0, atol=1e-12)


def test_craig_example_5_7_two_link_arm():
    # Craig 3rd ed., Example 5.7: with ^3F = (fx, fy) at the tip of the two-link arm,
    # τ1 = l1 s2 fx + (l2 + l1 c2) fy, τ2 = l2 fy.
    l1, l2 = 0.7, 0.45
    lim = {"lower": -3.0, "upper": 3.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0, "effort": 1.0}
    joints = [dict(name=f"joint_{i + 1}", type="revolute", alpha=0.0, a=a, d=0.0, theta=0.0, limits=lim)
              for i, a in enumerate((0.0, l1))]
    m = RobotModel(description_from_dict(dict(name="two_link", dh_convention="modified", joints=joints,
                                              tool={"xyz": [l2, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]})))
    rng = np.random.default_rng(43)
    for q, (fx, fy) in zip(rng.uniform(-3, 3, (50, 2)), rng.normal(size=(50, 2)), strict=True):
        expected = [l1 * np.sin(q[1]) * fx + (l2 + l1 * np.cos(q[1])) * fy, l2 * fy]
        wrench = [fx, fy, 0.0, 0.0, 0.0, 0.0]
        assert np.allclose(link_forces(m, q, wrench).tau, expected, rtol=0, atol=1e-14)
        assert np.allclose(static_torques(m, q, wrench), expected, rtol=0, atol=1e-14)


def test_a_prismatic_joint_carries_the_force_along_its_axis():
    m = RobotModel.from_yaml(ROBOTS / "stanford.yaml")
    q = sample(m, np.random.default_rng(44), 1)[0]
    frames = m.link_frames(q)
    Z3 = (frames[2] @ m.pre[2])[:3, 2]                   # joint 3's axis in {B}
    f_base = np.array([1.0, -2.0, 0.5])
    wrench = np.concatenate((m.fk(q)[:3, :3].T @ f_base, np.zeros(3)))
    assert np.isclose(link_forces(m, q, wrench).tau[2], Z3 @ f_base, atol=1e-12)


def test_bad_wrench_is_rejected(robot):
    with pytest.raises(ValueError, match="wrench must be 6"):
        link_forces(robot, np.zeros(robot.n), np.zeros(5))
    with pytest.raises(ValueError, match="wrench must be 6"):
        static_torques(robot, np.zeros(robot.n), [np.nan] * 6)
