"""RobotModel: link transforms (F12), the DH table as description (F13), named frames (F59),
single and batch FK. References: the seed's F12 matrix typed in here, Craig's closed forms
(Example 3.3 planar 3R, eq. (3.14) PUMA 560), and products of elementary transforms."""
import glob
import pathlib

import numpy as np
import pytest
from robot_samples import B_S_T, N_T_T, S_B_T, puma_0_6_T_craig, sample

from arm_kinematics import RobotModel
from arm_kinematics.model import UnknownFrameError
from arm_kinematics.robot_description import description_from_dict
from arm_kinematics.rotations import rotation_x, rotation_z
from arm_kinematics.transforms import inverse_transform

ROBOTS = pathlib.Path(__file__).resolve().parents[2] / "config" / "robots"
YAML_FILES = sorted(glob.glob(str(ROBOTS / "*.yaml")))


def elementary(kind, value):
    T = np.eye(4)
    if kind == "Rx":
        T[:3, :3] = rotation_x(value)
    elif kind == "Rz":
        T[:3, :3] = rotation_z(value)
    else:
        T["xyz".index(kind[1]), 3] = value
    return T


def seed_f12(alpha, a, d, theta):
    """The seed's ^{i-1}_i T, typed from seed-formulas.md."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])


def limits():
    return {"lower": -3.0, "upper": 3.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0, "effort": 1.0}


def make_model(convention, rows, types=None, tool=None):
    types = types or "R" * len(rows)
    joints = [dict(name=f"j{i + 1}", type="revolute" if t == "R" else "prismatic", alpha=al, a=a, d=d,
                   theta=th, limits=limits())
              for i, ((al, a, d, th), t) in enumerate(zip(rows, types, strict=True))]
    tree = dict(name="test", dh_convention=convention, joints=joints)
    if tool:
        tree["tool"] = tool
    return RobotModel(description_from_dict(tree))


@pytest.fixture(scope="module", params=YAML_FILES, ids=lambda p: pathlib.Path(p).stem)
def robot(request):
    return RobotModel.from_yaml(request.param)


def test_link_transform_is_the_seed_f12_matrix():
    rng = np.random.default_rng(1)
    rows = rng.uniform(-3, 3, size=(6, 4))
    m = make_model("modified", rows, types="RRPRPR")
    for q in rng.uniform(-2, 2, size=(50, 6)):
        for i, (alpha, a, d, theta) in enumerate(rows):
            d_i, th_i = (d + q[i], theta) if m.joint_types[i] == "prismatic" else (d, theta + q[i])
            assert np.allclose(m.link_transform(i + 1, q[i]), seed_f12(alpha, a, d_i, th_i),
                               rtol=0, atol=1e-14)


def test_standard_dh_link_transform_is_rz_tz_tx_rx():
    rng = np.random.default_rng(2)
    rows = rng.uniform(-3, 3, size=(4, 4))
    m = make_model("standard", rows, types="RPRP")
    for q in rng.uniform(-2, 2, size=(50, 4)):
        for i, (alpha, a, d, theta) in enumerate(rows):
            d_i, th_i = (d + q[i], theta) if m.joint_types[i] == "prismatic" else (d, theta + q[i])
            expected = (elementary("Rz", th_i) @ elementary("Tz", d_i)
                        @ elementary("Tx", a) @ elementary("Rx", alpha))
            assert np.allclose(m.link_transform(i + 1, q[i]), expected, rtol=0, atol=1e-14)


def test_factorisation_pre_motion_post_reproduces_every_link_transform(robot):
    rng = np.random.default_rng(3)
    for q in sample(robot, rng, 30):
        for i in range(robot.n):
            T = robot.pre[i] @ robot.motion(i, q[i]) @ robot.post[i]
            assert np.allclose(T, robot.link_transform(i + 1, q[i]), rtol=0, atol=1e-14)


def test_link_frames_are_the_products_of_link_transforms(robot):
    rng = np.random.default_rng(4)
    for q in sample(robot, rng, 30):
        T = np.eye(4)
        frames = robot.link_frames(q)
        assert np.array_equal(frames[0], np.eye(4))
        for i, A in enumerate(robot.link_transforms(q)):
            T = T @ A
            assert np.allclose(frames[i + 1], T, rtol=0, atol=1e-14)


def test_planar_3r_matches_craig_example_3_3():
    # Craig, Introduction to Robotics 3rd ed., Example 3.3: ^0_3T of the planar 3R arm, plus the tool
    # at L3 along x_3.
    m = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
    L1, L2, L3 = m.joints[1].a, m.joints[2].a, m.N_T_T[0, 3]
    Q = sample(m, np.random.default_rng(5), 500)
    c1, s1 = np.cos(Q[:, 0]), np.sin(Q[:, 0])
    c12, s12 = np.cos(Q[:, 0] + Q[:, 1]), np.sin(Q[:, 0] + Q[:, 1])
    c123, s123 = np.cos(Q.sum(axis=1)), np.sin(Q.sum(axis=1))
    T = m.fk_batch(Q)
    assert np.allclose(T[:, 0, 0], c123, rtol=0, atol=1e-14)
    assert np.allclose(T[:, 1, 0], s123, rtol=0, atol=1e-14)
    assert np.allclose(T[:, 0, 3], L1 * c1 + L2 * c12 + L3 * c123, rtol=0, atol=1e-14)
    assert np.allclose(T[:, 1, 3], L1 * s1 + L2 * s12 + L3 * s123, rtol=0, atol=1e-14)
    assert np.allclose(T[:, 2, 3], 0.0, rtol=0, atol=1e-15)
    W = m.fk_batch(Q, frame="wrist")
    assert np.allclose(W[:, 0, 3], L1 * c1 + L2 * c12, rtol=0, atol=1e-14)


def test_puma560_matches_craig_eq_3_14():
    # Craig 3rd ed., eq. (3.14): the closed-form ^0_6T of the PUMA 560 in his frames (Fig. 3.21).
    m = RobotModel.from_yaml(ROBOTS / "puma560.yaml")
    assert np.allclose([j.alpha for j in m.joints], np.array([0, -1, 0, -1, 1, -1]) * np.pi / 2)
    a2, d3, a3, d4 = m.joints[2].a, m.joints[2].d, m.joints[3].a, m.joints[3].d
    Q = sample(m, np.random.default_rng(6), 1000)
    expected = puma_0_6_T_craig(Q, a2, a3, d3, d4)[:, :3]
    assert np.abs(m.fk_batch(Q, "link_6")[:, :3] - expected).max() < 1e-14
    for q, E in zip(Q[:50], expected[:50], strict=True):
        assert np.abs(m.fk(q, "wrist")[:3] - E).max() < 1e-14


def test_fk_batch_equals_single_fk_for_every_frame(robot):
    Q = sample(robot, np.random.default_rng(7), 200)
    single = np.array([robot.link_frames(q) for q in Q])
    assert np.abs(robot.link_frames_batch(Q) - single).max() < 1e-14
    for frame in robot.frame_names:
        batch = robot.fk_batch(Q, frame)
        assert np.abs(batch[:20] - np.array([robot.fk(q, frame) for q in Q[:20]])).max() < 1e-14, frame


def test_named_frames_f59(robot):
    q = sample(robot, np.random.default_rng(8), 1)[0]
    frames = robot.link_frames(q)
    assert np.array_equal(robot.fk(q, "base"), np.eye(4))
    assert np.array_equal(robot.fk(q, robot.base_frame), np.eye(4))
    assert np.allclose(robot.fk(q, "wrist"), frames[-1], atol=0)
    assert np.allclose(robot.fk(q, "tool"), frames[-1] @ robot.N_T_T, rtol=0, atol=1e-15)
    assert np.array_equal(robot.fk(q, robot.tool_frame), robot.fk(q, "tool"))
    assert np.allclose(robot.fk(q, "station") @ robot.S_B_T, np.eye(4), rtol=0, atol=1e-15)     # {S} in {B}
    # reference frames: ^S_T T = ^S_B T ^B_T T, and ^A_C T = (^B_A T)^-1 ^B_C T
    assert np.allclose(robot.fk(q, "tool", reference="station"), robot.S_B_T @ robot.fk(q),
                       rtol=0, atol=1e-14)
    A = robot.fk(q, "link_2")
    assert np.allclose(robot.fk(q, "tool", reference="link_2"), inverse_transform(A) @ robot.fk(q),
                       rtol=0, atol=1e-14)
    assert np.allclose(robot.fk(q, "link_2", reference="link_2"), np.eye(4), rtol=0, atol=1e-14)


def test_station_and_tool_from_the_file_are_used():
    rows = [(0.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0)]
    tool = {"xyz": [0.5, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    station = {"xyz": [1.0, 2.0, 3.0], "rpy": [0.0, 0.0, np.pi / 2]}
    joints = [dict(name=f"j{i}", type="revolute", alpha=r[0], a=r[1], d=r[2], theta=r[3], limits=limits())
              for i, r in enumerate(rows)]
    tree = dict(name="t", dh_convention="modified", station=station, tool=tool, joints=joints,
                gravity=[1.0, 0.0, -9.81])
    m = RobotModel(description_from_dict(tree))
    assert np.allclose(m.fk([0.0, 0.0])[:3, 3], [1.5, 0.0, 0.0])
    # station {S}: the base sits at (1, 2, 3), turned 90° about z, so x_B = y_S and x_S = -y_B
    assert np.allclose(m.fk([0.0, 0.0], reference="station")[:3, 3], [1.0, 3.5, 3.0])
    assert np.allclose(m.gravity_B, [0.0, -1.0, -9.81])


def test_link_axes_are_the_joint_axes_in_link_frames(robot):
    q = sample(robot, np.random.default_rng(9), 1)[0]
    frames = robot.link_frames(q)
    Z, P = robot.joint_axes(frames)
    for i in range(robot.n):
        R, p = frames[i + 1][:3, :3], frames[i + 1][:3, 3]
        assert np.allclose(R @ robot.link_axes[i], Z[i], rtol=0, atol=1e-14)
        # the axis point lies on the axis
        assert np.allclose(np.cross(Z[i], R @ robot.link_axis_points[i] + p - P[i]), 0.0, rtol=0, atol=1e-14)
    if robot.dh_convention == "modified":
        assert np.array_equal(robot.link_axes, np.tile([0.0, 0.0, 1.0], (robot.n, 1)))


def test_quarter_turn_and_general_twists_in_batch_kernel():
    # α = ±π/2 are applied as exact swaps in the batch kernel; a general α is not: both must equal
    # the elementary-matrix product.
    rows = [(0.0, 0.1, 0.2, 0.3), (-np.pi / 2, 0.2, 0.0, 0.0), (np.pi, 0.3, 0.1, np.pi / 2),
            (0.7, 0.0, 0.4, -0.2)]
    m = make_model("modified", rows, types="RRPR")
    Q = np.random.default_rng(10).uniform(-2, 2, (300, 4))
    T = m.fk_batch(Q, "link_4")
    for q, Tb in zip(Q[:30], T[:30], strict=True):
        E = np.eye(4)
        for (alpha, a, d, theta), t, qi in zip(rows, "RRPR", q, strict=True):
            th, dd = (theta + qi, d) if t == "R" else (theta, d + qi)
            E = E @ elementary("Rx", alpha) @ elementary("Tx", a)
            E = E @ elementary("Rz", th) @ elementary("Tz", dd)
        assert np.abs(Tb - E).max() < 1e-14


def test_bad_input_is_rejected_with_a_message(robot):
    with pytest.raises(ValueError, match="q must have"):
        robot.fk(np.zeros(robot.n + 1))
    bad = np.zeros(robot.n)
    bad[1] = np.nan
    with pytest.raises(ValueError, match=robot.joint_names[1]):
        robot.fk(bad)
    with pytest.raises(ValueError, match="shape"):
        robot.fk_batch(np.zeros((3, robot.n + 1)))
    with pytest.raises(ValueError, match="row"):
        robot.fk_batch(np.full((3, robot.n), np.inf))
    with pytest.raises(UnknownFrameError, match="known frames"):
        robot.fk(np.zeros(robot.n), "no_such_frame")
    with pytest.raises(KeyError):            # compatible with callers that catch KeyError
        robot.fk(np.zeros(robot.n), "link_99")
    with pytest.raises(ValueError, match="joint number"):
        robot.link_transform(0, 0.0)


def test_station_and_tool_rotation_of_a_robot_file(station_robot_path):
    """^S_B T, ^B_S T and ^N_T T of a file with a turned station and tool, against the matrices
    typed by hand in robot_samples (the shipped files all have an identity station)."""
    m = RobotModel.from_yaml(station_robot_path)
    np.testing.assert_allclose(m.S_B_T, S_B_T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.B_S_T, B_S_T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.N_T_T, N_T_T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(B_S_T @ S_B_T, np.eye(4), rtol=0, atol=1e-15)   # typed consistently
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    B_W_T = m.fk(q, "wrist")
    np.testing.assert_allclose(m.fk(q), B_W_T @ N_T_T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.fk(q, "station"), B_S_T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.fk(q, "tool", reference="station"), S_B_T @ B_W_T @ N_T_T,
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(m.fk_batch(q[None], "station")[0], B_S_T, rtol=0, atol=1e-15)
