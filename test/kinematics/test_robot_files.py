"""The robot files of config/robots against independent references.

References: Craig's closed form of the PUMA 560 ^0_6T (eq. 3.14); the closed form of UR's
published standard-DH forward kinematics (the T06 entries of Hawkins 2013); Franka's DH table
summed by hand at q = 0 and multiplied out here from elementary rotations and translations; the
source standard-DH tables of the PUMA 560 (Corke & Armstrong-Helouvry 1994) and the Stanford arm
(Robotics Toolbox), whose dynamics must equal those of the converted files; and Pinocchio's own
URDF parser for ur5.urdf.
"""
import glob
import os

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import puma_0_6_T_craig

from arm_kinematics.model import RobotModel
from arm_kinematics.pinocchio_model import build_pinocchio_model
from arm_kinematics.robot_description import description_from_dict

ROBOTS = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "config", "robots")
PI = np.pi

# Joint types per file: R revolute, P prismatic.
EXPECTED_TYPES = {"planar_3r": "RRR", "puma560": "RRRRRR", "stanford": "RRPRRR",
                  "panda": "RRRRRRR", "ur5": "RRRRRR"}

# Sum of the link masses the files carry (moving links only), and a plausible range for it:
# PUMA 560: links 2-6 of AKB 1986 alone are 23.45 kg; the whole arm with its trunk is heavier.
# Stanford: Paul (1981) Table 6.5 masses sum to 20.77 kg. Panda: Franka's datasheet gives about
# 18 kg for the arm with its base. UR5: UR's datasheet weight is 18.4 kg with the base.
MASS_RANGE = {"puma560": (23.45, 60.0), "stanford": (15.0, 30.0), "panda": (14.0, 18.0),
              "ur5": (15.0, 18.4)}


def robot_path(name):
    return os.path.join(ROBOTS, name + ".yaml")


def load(name):
    return RobotModel.from_yaml(robot_path(name))


def all_yaml_files():
    return sorted(glob.glob(os.path.join(ROBOTS, "*.yaml")))


# ---- elementary transforms written here, independent of arm_kinematics.transforms ----------
def rot_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


# ---- every file ---------------------------------------------------------------------------
@pytest.mark.parametrize("path", all_yaml_files(), ids=os.path.basename)
def test_every_robot_file_loads_with_the_expected_joints(path):
    name = os.path.splitext(os.path.basename(path))[0]
    robot = RobotModel.from_yaml(path)
    assert name in EXPECTED_TYPES, f"add {name} to EXPECTED_TYPES"
    types = "".join("R" if r else "P" for r in robot.is_revolute)
    assert (robot.n, types) == (len(EXPECTED_TYPES[name]), EXPECTED_TYPES[name])
    assert robot.name == name
    assert np.all(robot.lower < robot.upper)


@pytest.mark.parametrize("path", all_yaml_files(), ids=os.path.basename)
def test_every_link_has_a_physical_mass_distribution(path):
    robot = RobotModel.from_yaml(path)
    for joint in robot.joints:
        assert joint.inertial is not None, joint.name
        inertia = joint.inertial.inertia
        assert joint.inertial.mass > 0.0
        np.testing.assert_array_equal(inertia, inertia.T)
        moments = np.linalg.eigvalsh(inertia)          # ascending
        assert moments[0] >= 0.0, (joint.name, moments)
        assert moments[0] + moments[1] >= moments[2] - 1e-12, (joint.name, moments)


@pytest.mark.parametrize("name", sorted(MASS_RANGE))
def test_total_mass_in_the_published_range(name):
    low, high = MASS_RANGE[name]
    total = sum(j.inertial.mass for j in load(name).joints)
    assert low <= total <= high


# ---- PUMA 560 -----------------------------------------------------------------------------
def test_puma560_fk_equals_craig_closed_form():
    robot = load("puma560")
    a2, a3, d3, d4 = 0.4318, 0.0203, 0.15005, 0.4318
    rng = np.random.default_rng(560)
    for q in rng.uniform(robot.lower, robot.upper, size=(200, 6)):
        expected = puma_0_6_T_craig(q, a2, a3, d3, d4)
        np.testing.assert_allclose(robot.fk(q, "wrist"), expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.fk(q, "tool"), expected, rtol=0, atol=1e-12)


def test_puma560_wrist_at_zero_is_craig_figure_3_21():
    # At q = 0: P = (a2 + a3, d3, -d4) (Craig eq. 3.14 with all angles zero).
    p = load("puma560").fk(np.zeros(6))[:3, 3]
    np.testing.assert_allclose(p, [0.4318 + 0.0203, 0.15005, -0.4318], rtol=0, atol=1e-15)


def standard_dh_model(rows, gravity=(0.0, 0.0, -9.81)):
    """A RobotModel from a source table (type, alpha, a, d, theta, m, r, (Ixx, Iyy, Izz))."""
    joints = []
    for k, (kind, alpha, a, d, theta, mass, com, moments) in enumerate(rows):
        joints.append({
            "name": f"j{k + 1}", "type": kind, "alpha": alpha, "a": a, "d": d, "theta": theta,
            "limits": {"lower": -10.0, "upper": 10.0, "velocity": 1.0, "acceleration": 1.0,
                       "jerk": 1.0, "effort": 1.0},
            "inertial": {"mass": mass, "com": list(com), "inertia": list(moments) + [0.0, 0.0, 0.0]}})
    tree = {"name": "source_table", "dh_convention": "standard", "joints": joints,
            "gravity": list(gravity)}
    return RobotModel(description_from_dict(tree, source="<source table>"))


def dynamics(robot, q, qd, qdd):
    model = build_pinocchio_model(robot)
    data = model.createData()
    tau = pin.rnea(model, data, q, qd, qdd).copy()
    mass_matrix = np.triu(pin.crba(model, data, q))
    return tau, mass_matrix


# Corke & Armstrong-Helouvry 1994 (Robotics Toolbox Puma560.py), standard DH, with the file's
# documented choices: m1 = 13 kg with Ixx = Izz = 0.175 (y1 is the waist axis there) and AKB's
# moments for link 3 (the consensus 0.086 breaks the triangle inequality).
PUMA_STANDARD_TABLE = [
    ("revolute", PI / 2, 0.0, 0.672, 0.0, 13.0, (0, 0, 0), (0.175, 0.35, 0.175)),
    ("revolute", 0.0, 0.4318, 0.0, 0.0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539)),
    ("revolute", -PI / 2, 0.0203, 0.15005, 0.0, 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.066, 0.0125)),
    ("revolute", PI / 2, 0.0, 0.4318, 0.0, 0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3)),
    ("revolute", -PI / 2, 0.0, 0.0, 0.0, 0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3)),
    ("revolute", 0.0, 0.0, 0.0, 0.0, 0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3)),
]


def test_puma560_frames_and_inertias_are_the_source_table_converted():
    # Craig's arm is the toolbox arm with the base turned by Rz(pi) (and 0.672 m lower) and
    # q2_std = q2 + pi: same poses, and the same joint torques for the same motion.
    craig, source = load("puma560"), standard_dh_model(PUMA_STANDARD_TABLE)
    shift = np.array([0.0, PI, 0.0, 0.0, 0.0, 0.0])
    base = trans(0.0, 0.0, 0.672) @ rot_z(PI)
    rng = np.random.default_rng(1994)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-3, 3, 6), rng.normal(size=6), rng.normal(size=6)
        np.testing.assert_allclose(source.fk(q + shift), base @ craig.fk(q), rtol=0, atol=1e-12)
        tau_c, M_c = dynamics(craig, q, qd, qdd)
        tau_s, M_s = dynamics(source, q + shift, qd, qdd)
        np.testing.assert_allclose(tau_c, tau_s, rtol=0, atol=1e-10)
        np.testing.assert_allclose(M_c, M_s, rtol=0, atol=1e-12)


def test_puma560_actuators_are_the_published_drive_data():
    # Corke & Armstrong-Helouvry 1994: |G|, Jm (motor side), B (motor side), load-side Tc+ |G|.
    G = [62.6111, 107.815, 53.7063, 76.0364, 71.923, 76.686]
    Jm = [200e-6] * 3 + [33e-6] * 3
    B = [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6]
    Tc_plus = [0.395, 0.126, 0.132, 11.2e-3, 9.26e-3, 3.96e-3]
    for j, g, jm, b, tc in zip(load("puma560").joints, G, Jm, B, Tc_plus, strict=True):
        act = j.actuator
        assert (act.gear_ratio, act.rotor_inertia, act.rotor_damping) == pytest.approx((g, jm, b), rel=1e-12)
        assert act.coulomb_friction == pytest.approx(tc * g, rel=1e-6)


# ---- Stanford arm -------------------------------------------------------------------------
# Robotics Toolbox Stanford.py (standard DH; Paul 1981 data) with the file's documented
# corrections: COMs of links 2-6 divided by 10 (cm misread), link-5 Izz = 0.003.
STANFORD_STANDARD_TABLE = [
    ("revolute", -PI / 2, 0.0, 0.412, 0.0, 9.29, (0, 0.0175, -0.1105), (0.276, 0.255, 0.071)),
    ("revolute", PI / 2, 0.0, 0.154, 0.0, 5.01, (0, -0.1054, 0), (0.108, 0.018, 0.100)),
    ("prismatic", 0.0, 0.0203, 0.0, -PI / 2, 4.25, (0, 0, -0.6447), (2.51, 2.51, 0.006)),
    ("revolute", -PI / 2, 0.0, 0.0, 0.0, 1.08, (0, 0.0092, -0.0054), (0.002, 0.001, 0.001)),
    ("revolute", PI / 2, 0.0, 0.0, 0.0, 0.63, (0, 0.0566, 0.0003), (0.003, 0.0004, 0.003)),
    ("revolute", 0.0, 0.0, 0.0, 0.0, 0.51, (0, 0, 0.1554), (0.013, 0.013, 0.0003)),
]


def stanford_standard_product(q):
    """^0_6T of the source table, multiplied out as Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    T = np.eye(4)
    for (kind, alpha, a, d, theta, *_), qi in zip(STANFORD_STANDARD_TABLE, q, strict=True):
        theta, d = (theta + qi, d) if kind == "revolute" else (theta, d + qi)
        T = T @ rot_z(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
    return T


def test_stanford_modified_dh_equals_the_standard_source_table():
    robot, source = load("stanford"), standard_dh_model(STANFORD_STANDARD_TABLE)
    rng = np.random.default_rng(177)
    for q in rng.uniform(robot.lower, robot.upper, size=(10, 6)):
        qd, qdd = rng.normal(size=6), rng.normal(size=6)
        np.testing.assert_allclose(robot.fk(q), stanford_standard_product(q), rtol=0, atol=1e-12)
        tau_m, M_m = dynamics(robot, q, qd, qdd)
        tau_s, M_s = dynamics(source, q, qd, qdd)
        np.testing.assert_allclose(tau_m, tau_s, rtol=0, atol=1e-10)
        np.testing.assert_allclose(M_m, M_s, rtol=0, atol=1e-12)


def test_stanford_prismatic_joint_moves_the_wrist_along_the_boom():
    # Joint 3 slides along z_3: dP/dq3 = z_3, and one metre of travel moves the wrist one metre.
    robot = load("stanford")
    q = np.array([0.3, -0.7, 0.5, 0.2, 0.4, -0.1])
    dq = np.array([0.0, 0.0, 0.25, 0.0, 0.0, 0.0])
    z3 = robot.fk(q, "link_3")[:3, 2]
    np.testing.assert_allclose(robot.fk(q + dq)[:3, 3] - robot.fk(q)[:3, 3], 0.25 * z3, rtol=0, atol=1e-14)


# ---- Franka Emika Panda -------------------------------------------------------------------
PANDA_DH = [  # Franka docs: (a_{i-1}, d_i, alpha_{i-1}); flange d = 0.107
    (0.0, 0.333, 0.0), (0.0, 0.0, -PI / 2), (0.0, 0.316, PI / 2), (0.0825, 0.0, PI / 2),
    (-0.0825, 0.384, -PI / 2), (0.0, 0.0, PI / 2), (0.088, 0.0, PI / 2)]


def panda_flange_product(q):
    T = np.eye(4)
    for (a, d, alpha), qi in zip(PANDA_DH, q, strict=True):
        T = T @ rot_x(alpha) @ trans(a, 0, 0) @ rot_z(qi) @ trans(0, 0, d)
    return T @ trans(0, 0, 0.107)


def test_panda_flange_at_zero_is_the_sum_of_dh_offsets():
    # At q = 0 the twists add up to Rx(pi): x = 0.0825 - 0.0825 + 0.088, z = 0.333 + 0.316
    # + 0.384 - 0.107 (the flange offset points down after the half turn).
    T = load("panda").fk(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.088, 0.0, 0.926], rtol=0, atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1.0, -1.0]), rtol=0, atol=1e-15)


def test_panda_fk_equals_the_modified_dh_product():
    robot = load("panda")
    rng = np.random.default_rng(2019)
    for q in rng.uniform(robot.lower, robot.upper, size=(50, 7)):
        np.testing.assert_allclose(robot.fk(q), panda_flange_product(q), rtol=0, atol=1e-12)


def test_panda_limits_are_frankas_published_limits():
    robot = load("panda")
    q_max = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    q_min = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    np.testing.assert_array_equal(robot.upper, q_max)
    np.testing.assert_array_equal(robot.lower, q_min)
    np.testing.assert_array_equal(robot.velocity_limits, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_array_equal(robot.acceleration_limits, [15, 7.5, 10, 12.5, 15, 20, 20])
    np.testing.assert_array_equal(robot.jerk_limits, [7500, 3750, 5000, 6250, 7500, 10000, 10000])
    np.testing.assert_array_equal(robot.effort_limits, [87] * 4 + [12] * 3)


# ---- UR5 ----------------------------------------------------------------------------------
UR5_DH = {"d1": 0.089159, "a2": -0.425, "a3": -0.39225, "d4": 0.10915, "d5": 0.09465, "d6": 0.0823}


def ur5_0_6_T_closed_form(q, d1, a2, a3, d4, d5, d6):
    """^0_6T of UR's standard-DH table in closed form (the T06 entries as in Hawkins 2013)."""
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    c5, s5 = np.cos(q[4]), np.sin(q[4])
    c6, s6 = np.cos(q[5]), np.sin(q[5])
    c23, s23 = np.cos(q[1] + q[2]), np.sin(q[1] + q[2])
    c234, s234 = np.cos(q[1] + q[2] + q[3]), np.sin(q[1] + q[2] + q[3])
    u = c6 * c5 * c234 - s6 * s234        # x_6 in the arm plane (frame 1 coordinates)
    v = -s6 * c5 * c234 - c6 * s234       # y_6 likewise
    reach = a2 * c2 + a3 * c23 + d5 * s234 - d6 * s5 * c234
    side = d4 + d6 * c5
    return np.array([
        [c1 * u + s1 * c6 * s5, c1 * v - s1 * s6 * s5, s1 * c5 - c1 * s5 * c234, c1 * reach + s1 * side],
        [s1 * u - c1 * c6 * s5, s1 * v + c1 * s6 * s5, -c1 * c5 - s1 * s5 * c234, s1 * reach - c1 * side],
        [c6 * c5 * s234 + s6 * c234, c6 * c234 - s6 * c5 * s234, -s5 * s234,
         d1 + a2 * s2 + a3 * s23 - d5 * c234 - d6 * s5 * s234],
        [0.0, 0.0, 0.0, 1.0]])


def test_ur5_fk_equals_the_published_closed_form():
    robot = load("ur5")
    rng = np.random.default_rng(5)
    for q in rng.uniform(-PI, PI, size=(200, 6)):
        np.testing.assert_allclose(robot.fk(q), ur5_0_6_T_closed_form(q, **UR5_DH), rtol=0, atol=1e-12)


def test_ur5_tool_at_zero():
    # q = 0: arm stretched along -x of {0}: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
    p = load("ur5").fk(np.zeros(6))[:3, 3]
    np.testing.assert_allclose(p, [-0.81725, -0.19145, -0.005491], rtol=0, atol=1e-15)


URDF_BASE_LINK_B_T = rot_z(PI)   # ^base_link_B T: documented in ur5.urdf and ur5.yaml


def ur5_urdf():
    model = pin.buildModelFromUrdf(os.path.join(ROBOTS, "ur5.urdf"))
    return model, model.createData()


def test_ur5_urdf_tool0_equals_yaml_tool_with_the_documented_offsets():
    robot = load("ur5")
    model, data = ur5_urdf()
    assert [model.names[i] for i in range(1, model.njoints)] == robot.joint_names
    tool0, base = model.getFrameId("tool0"), model.getFrameId("base")
    rng = np.random.default_rng(10)
    for q in rng.uniform(-PI, PI, size=(100, 6)):
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(data.oMf[tool0].homogeneous, URDF_BASE_LINK_B_T @ robot.fk(q),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(data.oMf[base].homogeneous, URDF_BASE_LINK_B_T, rtol=0, atol=1e-15)


def test_ur5_urdf_has_the_yaml_limits_and_dynamics():
    robot = load("ur5")
    model, data = ur5_urdf()
    np.testing.assert_allclose(model.lowerPositionLimit, robot.lower, rtol=0, atol=1e-15)
    np.testing.assert_allclose(model.upperPositionLimit, robot.upper, rtol=0, atol=1e-15)
    np.testing.assert_allclose(model.velocityLimit, robot.velocity_limits, rtol=0, atol=1e-15)
    np.testing.assert_allclose(model.effortLimit, robot.effort_limits, rtol=0, atol=1e-15)
    assert sum(i.mass for i in model.inertias) == pytest.approx(sum(j.inertial.mass for j in robot.joints))
    rng = np.random.default_rng(11)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-PI, PI, 6), rng.normal(size=6), rng.normal(size=6)
        # Gravity is along -z in both base frames (Rz(pi) keeps z), so torques agree.
        tau_yaml, M_yaml = dynamics(robot, q, qd, qdd)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd), tau_yaml, rtol=0, atol=1e-10)
        np.testing.assert_allclose(np.triu(pin.crba(model, data, q)), M_yaml, rtol=0, atol=1e-12)
