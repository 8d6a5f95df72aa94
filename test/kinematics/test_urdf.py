"""URDF import (RobotModel.from_urdf) and export (to_urdf), refereed by Pinocchio's own URDF parser.

Hand-written URDFs exercise general joint axes (not only z, and not unit length), rpy origins,
fixed joints inside the chain, prismatic and continuous joints, inertial origins with rpy,
links fixed off the chain and a moving branch off the chain. Pinocchio (buildModelFromXML) is
the independent reading: FK of every link, Jacobians, and the joint-space inertia (crba) that
checks the inertial conversion and merging. Exports of every robot in config/robots/*.yaml are
re-imported with both parsers and must reproduce the FK to 1e-12.
"""
import glob
import pathlib

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import pinocchio_q, sample

from arm_kinematics import RobotDescriptionError, RobotModel
from arm_kinematics.pinocchio_model import build_pinocchio_model
from arm_kinematics.robot_description import description_from_dict
from arm_kinematics.transforms import matrix_from_rpy_urdf
from arm_kinematics.urdf import rotation_aligning_z, rpy_from_matrix_urdf

ROBOTS = pathlib.Path(__file__).resolve().parents[2] / "config" / "robots"
YAML_FILES = sorted(glob.glob(str(ROBOTS / "*.yaml")))
TOL = 1e-12

INERTIA = '<inertia ixx="0.3" iyy="0.2" izz="0.25" ixy="0.01" ixz="-0.02" iyz="0.03"/>'


def link(name, mass=None, xyz="0.01 0.02 0.03", rpy="0.3 -0.2 0.1"):
    if mass is None:
        return f'<link name="{name}"/>'
    return (f'<link name="{name}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'{INERTIA}</inertial></link>')


def joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis=None, limit=True, extra=""):
    text = f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    text += f'<origin xyz="{xyz}" rpy="{rpy}"/>'
    if axis is not None:
        text += f'<axis xyz="{axis}"/>'
    if limit:
        text += '<limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>'
    return text + extra + "</joint>"


def general_urdf(branch=True):
    parts = [link("world"), link("base_link", 5.0), link("l1", 2.0), link("l2", 1.5), link("l2b", 0.5),
             link("l3", 1.0), link("camera", 0.3, "0.05 0 0", "0 1.2 0"), link("l4", 0.8), link("l5", 0.6),
             link("l6", 0.4), link("tool0"),
             joint("to_base", "fixed", "world", "base_link", "0.1 -0.2 0.3", "0.1 0.2 -0.3", limit=False),
             joint("j1", "revolute", "base_link", "l1", "0 0 0.1", "0 0 0.3", "0 0 1"),
             joint("j2", "revolute", "l1", "l2", "0.05 0.02 0.2", "0.1 -0.4 0.2", "0.6 0 0.8"),
             joint("mount", "fixed", "l2", "l2b", "0.3 0 0", "0 0 1.5707963267948966", limit=False),
             joint("j3", "prismatic", "l2b", "l3", "0 0.1 0", "1.5707963267948966 0 0", "0 1 0"),
             joint("cam", "fixed", "l3", "camera", "0 0.05 0.1", "0 0 -0.7", limit=False),
             joint("j4", "continuous", "l3", "l4", "0.2 0 0.05", "0 0.5 0", "-1 0 0", limit=False,
                   extra='<dynamics damping="0.3" friction="0.1"/>'),
             joint("j5", "revolute", "l4", "l5", "0 0 0.15", "-1.5707963267948966 0 0", "0 0 -2"),
             joint("j6", "revolute", "l5", "l6", "0.02 0.03 0.1", "0.3 0.2 0.1", "0.2 -0.3 0.93"),
             joint("flange", "fixed", "l6", "tool0", "0 0 0.08", "3.141592653589793 0 0", limit=False)]
    if branch:
        parts += [link("finger", 0.1), joint("finger_joint", "prismatic", "l6", "finger", "0 0.02 0.05",
                                             axis="0 1 0")]
    return '<?xml version="1.0"?>\n<robot name="general">' + "".join(parts) + "</robot>"


def compare_fk(model, pin_model, names, Q, base=None):
    """Max |ours − Pinocchio| over FK of `names` (our frame name, Pinocchio's) and the tip Jacobian."""
    data = pin_model.createData()
    Qp = pinocchio_q(pin_model, model.joint_names, Q)
    cols = [pin_model.idx_vs[pin_model.getJointId(n)] for n in model.joint_names]
    ours = {ours: model.fk_batch(Q, ours) for ours, _ in names}
    J_ours = model.jacobian_batch(Q, "tool", "tool")
    tip_id = pin_model.getFrameId(model.tool_frame)
    base_id = pin_model.getFrameId(base) if base else None
    err = 0.0
    for k, q in enumerate(Qp):
        pin.computeJointJacobians(pin_model, data, q)
        pin.updateFramePlacements(pin_model, data)
        B = np.linalg.inv(data.oMf[base_id].homogeneous) if base else np.eye(4)
        for mine, theirs in names:
            theirs_T = B @ data.oMf[pin_model.getFrameId(theirs)].homogeneous
            err = max(err, np.abs(ours[mine][k] - theirs_T).max())
        J = pin.getFrameJacobian(pin_model, data, tip_id, pin.LOCAL)[:, cols]
        err = max(err, np.abs(J_ours[k] - J).max())
    return err


def full(M):
    return np.triu(M) + np.triu(M, 1).T


def test_general_urdf_fk_and_jacobian_match_pinocchio():
    text = general_urdf()
    model = RobotModel.from_urdf(text, "world", "tool0")
    assert model.joint_names == ["j1", "j2", "j3", "j4", "j5", "j6"]
    assert list(model.is_revolute) == [True, True, False, True, True, True]
    assert list(model.is_continuous) == [False, False, False, True, False, False]
    pin_model = pin.buildModelFromXML(text)
    links = ["world", "base_link", "l1", "l2", "l2b", "l3", "camera", "l4", "l5", "l6", "tool0"]
    Q = sample(model, np.random.default_rng(20), 2000)
    assert compare_fk(model, pin_model, [(n, n) for n in links] + [("tool", "tool0")], Q) < TOL
    # link frame {i} is the child link of the i-th movable joint
    frames = model.link_frames_batch(Q[:50])
    for i, name in enumerate(["world", "l1", "l2", "l3", "l4", "l5", "l6"]):
        assert np.abs(frames[:, i] - model.fk_batch(Q[:50], name)).max() < TOL


def test_base_link_below_the_root_gives_poses_relative_to_it():
    text = general_urdf()
    model = RobotModel.from_urdf(text, "l1", "l5")
    assert model.joint_names == ["j2", "j3", "j4", "j5"]
    Q = sample(model, np.random.default_rng(21), 300)
    names = [(n, n) for n in ("l1", "l2", "l3", "camera", "l5")] + [("tool", "l5")]
    full_model = RobotModel.from_urdf(text, "world", "tool0")
    pin_model = pin.buildModelFromXML(text)
    # Pinocchio sees the whole tree: give j1 and j6 values of 0 by padding our Q
    Qfull = np.column_stack((np.zeros(len(Q)), Q, np.zeros(len(Q))))
    data = pin_model.createData()
    Qp = pinocchio_q(pin_model, full_model.joint_names, Qfull)
    for k, q in enumerate(Qp):
        pin.framesForwardKinematics(pin_model, data, q)
        base = np.linalg.inv(data.oMf[pin_model.getFrameId("l1")].homogeneous)
        for mine, theirs in names:
            expected = base @ data.oMf[pin_model.getFrameId(theirs)].homogeneous
            assert np.abs(model.fk(Q[k], mine) - expected).max() < TOL


def test_inertials_converted_and_merged_like_pinocchio():
    text = general_urdf(branch=False)     # a moving branch would add its own inertia to Pinocchio's
    model = RobotModel.from_urdf(text, "world", "tool0")
    pin_urdf = pin.buildModelFromXML(text)
    ours = build_pinocchio_model(model)
    d1, d2 = pin_urdf.createData(), ours.createData()
    rng = np.random.default_rng(22)
    Q = sample(model, rng, 50)
    for q, qp in zip(Q, pinocchio_q(pin_urdf, model.joint_names, Q), strict=True):
        assert np.abs(full(pin.crba(pin_urdf, d1, qp)) - full(pin.crba(ours, d2, q))).max() < TOL
    # masses: l2 + l2b (fixed to it) on joint 2, l3 + camera on joint 3
    assert [j.inertial.mass for j in model.joints] == pytest.approx([2.0, 2.0, 1.3, 0.8, 0.6, 0.4])
    assert model.joints[3].actuator.viscous_friction == 0.3
    assert model.joints[3].actuator.coulomb_friction == 0.1


def test_defaults_are_the_root_and_the_only_moved_leaf():
    text = ('<robot name="x">' + link("a") + link("b") + link("c") + link("side")
            + joint("j1", "revolute", "a", "b", axis="0 0 1")
            + joint("j2", "revolute", "b", "c", axis="0 1 0")
            + joint("s", "fixed", "a", "side", limit=False) + "</robot>")
    model = RobotModel.from_urdf(text)          # "side" is a leaf, but no joint moves it
    assert (model.base_frame, model.tool_frame, model.n) == ("a", "c", 2)
    assert RobotModel.from_urdf(text, "", "").tool_frame == "c"      # empty names (ROS parameters) too
    with pytest.raises(RobotDescriptionError, match="2 leaves are moved by joints: camera, tool0"):
        RobotModel.from_urdf(general_urdf(branch=False))


def test_ur5_urdf_equals_ur5_yaml_up_to_the_documented_base_turn():
    # config/robots/ur5.urdf (header comment): ^base_link_tool0 T(q) = Rz(pi) ^B_T T(q) of ur5.yaml.
    urdf = RobotModel.from_urdf(str(ROBOTS / "ur5.urdf"), "base_link", "tool0")
    yaml = RobotModel.from_yaml(ROBOTS / "ur5.yaml")
    assert urdf.joint_names == yaml.joint_names
    Q = sample(yaml, np.random.default_rng(23), 2000)
    Rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
    assert np.abs(urdf.fk_batch(Q) - Rz_pi @ yaml.fk_batch(Q)).max() < TOL


@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: pathlib.Path(p).stem)
def test_export_reimports_to_the_same_model(path):
    model = RobotModel.from_yaml(path)
    text = model.to_urdf()
    again = RobotModel.from_urdf(text, model.base_frame, model.tool_frame)
    assert again.joint_names == model.joint_names
    for key in ("lower", "upper", "velocity_limits", "effort_limits"):
        assert np.array_equal(getattr(again, key), getattr(model, key)), key
    Q = sample(model, np.random.default_rng(24), 1000)
    names = [f"link_{i}" for i in range(model.n + 1)] + ["tool"]
    for name in names:
        assert np.abs(again.fk_batch(Q, name) - model.fk_batch(Q, name)).max() < TOL, name
    pin_model = pin.buildModelFromXML(text)
    pairs = [(n, n) for n in names[:-1]] + [("tool", model.tool_frame)]
    assert compare_fk(model, pin_model, pairs, Q[:300], base=model.base_frame) < TOL
    # the exported inertials: Pinocchio's reading of the URDF has the same joint-space inertia
    ours = build_pinocchio_model(model)
    d1, d2 = pin_model.createData(), ours.createData()
    for q in Q[:20]:
        assert np.abs(full(pin.crba(pin_model, d1, q)) - full(pin.crba(ours, d2, q))).max() < TOL


def test_export_of_standard_dh_prismatic_and_station():
    lim = {"lower": -1.0, "upper": 1.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0, "effort": 1.0}
    inertial = {"mass": 1.0, "com": [0.1, 0.0, 0.05], "inertia": [0.2, 0.3, 0.25, 0.01, 0.0, 0.02]}
    rows = [(0.3, 0.2, 0.1, 0.4, "revolute"), (-1.2, 0.0, 0.3, 0.0, "prismatic"),
            (0.0, 0.5, 0.0, 0.2, "revolute")]
    tree = dict(name="std", dh_convention="standard", station={"xyz": [1, 2, 3], "rpy": [0.1, 0.2, 0.3]},
                tool={"xyz": [0, 0, 0.1], "rpy": [0, 0, 0]},
                joints=[dict(name=f"j{i}", type=t, alpha=al, a=a, d=d, theta=th, limits=lim,
                             inertial=inertial)
                        for i, (al, a, d, th, t) in enumerate(rows)])
    model = RobotModel(description_from_dict(tree))
    text = model.to_urdf()
    assert "axis_1" in text and 'name="station"' in text      # the joint-axis links of standard DH
    again = RobotModel.from_urdf(text, "base_link", "tool0")
    from_station = RobotModel.from_urdf(text, "station", "tool0")
    Q = sample(model, np.random.default_rng(25), 500)
    for name in ("link_1", "link_2", "link_3", "tool"):
        assert np.abs(again.fk_batch(Q, name) - model.fk_batch(Q, name)).max() < TOL
    assert np.abs(from_station.fk_batch(Q) - model.S_B_T @ model.fk_batch(Q)).max() < TOL
    pin_model = pin.buildModelFromXML(text)
    ours = build_pinocchio_model(model)
    d1, d2 = pin_model.createData(), ours.createData()
    for q in Q[:20]:
        assert np.abs(full(pin.crba(pin_model, d1, q)) - full(pin.crba(ours, d2, q))).max() < TOL


def test_rpy_from_matrix_reproduces_the_matrix_including_gimbal_lock():
    rng = np.random.default_rng(26)
    angles = rng.uniform(-np.pi, np.pi, size=(2000, 3))
    angles[:200, 1] = np.pi / 2
    angles[200:400, 1] = -np.pi / 2
    angles[400:600, 1] = np.pi / 2 - rng.uniform(0, 1e-7, 200)       # near gimbal lock
    for rpy in angles:
        R = matrix_from_rpy_urdf(rpy)
        back = rpy_from_matrix_urdf(R)
        assert np.abs(matrix_from_rpy_urdf(back) - R).max() < 1e-15 * 4
        assert -np.pi / 2 <= back[1] <= np.pi / 2


def test_rotation_aligning_z():
    rng = np.random.default_rng(27)
    for axis in list(np.eye(3)) + list(-np.eye(3)) + list(rng.normal(size=(50, 3))):
        u = axis / np.linalg.norm(axis)
        A = rotation_aligning_z(u)
        assert np.allclose(A @ [0, 0, 1], u, rtol=0, atol=1e-15)
        assert np.allclose(A.T @ A, np.eye(3), rtol=0, atol=1e-15) and np.isclose(np.linalg.det(A), 1.0)
    for axis in list(np.eye(3)) + list(-np.eye(3)):          # exact signed permutations
        assert set(np.abs(rotation_aligning_z(axis)).ravel()) == {0.0, 1.0}


BAD = [
    ("<robot", "not valid XML"),
    ('<model name="x"/>', "root element must be <robot>"),
    ('<robot name="x"><link name="a"/><link name="a"/></robot>', "link\\[a\\]: duplicate"),
    ('<robot name="x"><link name="a"/>' + joint("j", "revolute", "a", "b", axis="0 0 1") + "</robot>",
     "joint\\[j\\].child: unknown link 'b'"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "floating", "a", "b", limit=False)
     + "</robot>", "joint\\[j\\].type: 'floating'"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "revolute", "a", "b", limit=False)
     + "</robot>", "joint\\[j\\].limit: a revolute joint needs"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "revolute", "a", "b", axis="0 0 0")
     + "</robot>", "joint\\[j\\].axis: must be a non-zero"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "revolute", "a", "b", axis="0 1")
     + "</robot>", "joint\\[j\\].axis.xyz: must be 3"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "revolute", "a", "b", axis="0 0 1",
     extra='<mimic joint="k"/>') + "</robot>", "mimic"),
    ('<robot name="x"><link name="a"/><link name="b"/>'
     '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
     '<limit lower="1" upper="-1" effort="1" velocity="1"/></joint></robot>', "upper .* must be greater"),
    ('<robot name="x"><link name="a"/><link name="b"/>'
     '<joint name="j" type="prismatic"><parent link="a"/><child link="b"/>'
     '<limit lower="-1" upper="1" effort="1"/></joint></robot>', "limit.velocity: missing"),
    ('<robot name="x"><link name="a"/><link name="b"/>' + joint("j", "fixed", "a", "b", limit=False)
     + "</robot>", "0 leaves are moved"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_urdf_is_rejected_naming_the_problem(text, message):
    with pytest.raises(RobotDescriptionError, match=message):
        RobotModel.from_urdf(text)


def test_bad_base_tip_and_file_are_rejected(tmp_path):
    text = general_urdf()
    with pytest.raises(RobotDescriptionError, match="base_link: unknown link 'nope'"):
        RobotModel.from_urdf(text, "nope", "tool0")
    with pytest.raises(RobotDescriptionError, match="tip_link: unknown link"):
        RobotModel.from_urdf(text, "world", "nope")
    with pytest.raises(RobotDescriptionError, match="not below base_link"):
        RobotModel.from_urdf(text, "l3", "l2")
    with pytest.raises(RobotDescriptionError, match="no movable joint between 'l2' and 'l2b'"):
        RobotModel.from_urdf(text, "l2", "l2b")
    with pytest.raises(RobotDescriptionError, match="cannot be read"):
        RobotModel.from_urdf(str(tmp_path / "missing.urdf"))
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    assert RobotModel.from_urdf(path, "world", "tool0").n == 6        # a path object works too
    with pytest.raises(RobotDescriptionError, match=str(path)):
        path.write_text(text.replace('"0.6 0 0.8"', '"0.6 zero 0.8"'))
        RobotModel.from_urdf(path, "world", "tool0")
