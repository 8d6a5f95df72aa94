"""One description, both ways: RobotModel.to_urdf() (with its MoveIt joint_limits.yaml companion)
reads back into the same model, and Pinocchio's own URDF parser reads the same robot."""
import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import ROBOT_FILES, load, pinocchio_q, sample

from arm_dynamics.dynamics import inverse_dynamics, mass_matrix
from arm_kinematics import RobotModel
from arm_kinematics.joint_limits import moveit_joint_limits_yaml
from arm_kinematics.robot_files import load_robot_source
from arm_kinematics.urdf import chain_from_urdf

TOL = 1e-12
LIMITS = ("lower", "upper", "velocity_limits", "acceleration_limits", "jerk_limits", "effort_limits")


def round_trip(model, tmp_path):
    """The model written as URDF + joint_limits.yaml and read back by the suite's loader."""
    urdf, limits = tmp_path / "robot.urdf", tmp_path / "joint_limits.yaml"
    urdf.write_text(model.to_urdf())
    limits.write_text(moveit_joint_limits_yaml(model))
    loaded = load_robot_source(str(urdf), base_link=model.base_frame, tip_link=model.tool_frame,
                               joint_limits=str(limits))
    stated = np.all(np.isfinite(model.acceleration_limits)) and np.all(np.isfinite(model.jerk_limits))
    assert (loaded.notes == []) == stated, "only limits the model lacks are defaulted"
    # A URDF states no gravity (readers take -9.81 ẑ of the root); give back the model's own.
    description, frames = chain_from_urdf(loaded.urdf, model.base_frame, model.tool_frame)
    description = dataclasses.replace(description, gravity=model.gravity_B,
                                      joints=loaded.model.description.joints)
    return RobotModel(description, extra_frames=frames), loaded.urdf


@pytest.mark.parametrize("path", ROBOT_FILES, ids=lambda p: p.rsplit("/", 1)[-1])
def test_to_urdf_reads_back_into_the_same_model(path, tmp_path):
    model = load(path)
    again, _ = round_trip(model, tmp_path)
    assert again.joint_names == model.joint_names and again.joint_types == model.joint_types
    for key in LIMITS:      # a URDF read without defaults has no acceleration/jerk limit: skip those
        stated = np.isfinite(getattr(model, key)) | (key not in ("acceleration_limits", "jerk_limits"))
        assert np.array_equal(getattr(again, key)[stated], getattr(model, key)[stated]), key
    rng = np.random.default_rng(31)
    for q in sample(model, rng, 20):
        qd, qdd = rng.normal(size=model.n), rng.normal(size=model.n)
        for frame in [f"link_{i}" for i in range(1, model.n + 1)] + ["tool"]:   # tool: ^B_T T
            np.testing.assert_allclose(again.fk(q, frame), model.fk(q, frame), atol=TOL)
        np.testing.assert_allclose(again.jacobian(q), model.jacobian(q), atol=TOL)
        np.testing.assert_allclose(mass_matrix(again, q), mass_matrix(model, q), atol=TOL)
        np.testing.assert_allclose(inverse_dynamics(again, q, qd, qdd), inverse_dynamics(model, q, qd, qdd),
                                   atol=TOL * max(1.0, np.abs(inverse_dynamics(model, q, qd, qdd)).max()))


@pytest.mark.parametrize("path", ROBOT_FILES, ids=lambda p: p.rsplit("/", 1)[-1])
def test_pinocchio_urdf_parser_reads_the_same_robot(path):
    model = load(path)
    text = model.to_urdf()
    pm = pin.buildModelFromXML(text)
    pm.gravity.linear = model.gravity_B       # the root of the export is {B} (no station here)
    data = pm.createData()
    assert [pm.names[i] for i in range(1, pm.njoints)] == model.joint_names
    rng = np.random.default_rng(32)
    Q = sample(model, rng, 20)
    for q, qp in zip(Q, pinocchio_q(pm, model.joint_names, Q), strict=True):
        qd, qdd = rng.normal(size=model.n), rng.normal(size=model.n)
        pin.framesForwardKinematics(pm, data, qp)
        np.testing.assert_allclose(data.oMf[pm.getFrameId(model.tool_frame)].homogeneous, model.fk(q),
                                   atol=TOL)
        tau = pin.rnea(pm, data, qp, qd, qdd)
        np.testing.assert_allclose(tau, inverse_dynamics(model, q, qd, qdd),
                                   atol=TOL * max(1.0, np.abs(tau).max()))
    # the limits Pinocchio reads from <limit>
    finite = np.isfinite(model.velocity_limits)
    np.testing.assert_array_equal(pm.velocityLimit[finite], model.velocity_limits[finite])


@pytest.mark.parametrize("path", ROBOT_FILES, ids=lambda p: p.rsplit("/", 1)[-1])
def test_exported_visuals_are_a_stick_figure_through_the_link_origins(path):
    """Pinocchio's geometry parser reads the visuals; every stick joins two link origins."""
    model = load(path)
    text = model.to_urdf()
    pm = pin.buildModelFromXML(text)
    geometry = pin.buildGeomFromUrdfString(pm, text, pin.GeometryType.VISUAL)
    data, gdata = pm.createData(), geometry.createData()
    pin.framesForwardKinematics(pm, data, pin.neutral(pm))
    pin.updateGeometryPlacements(pm, data, geometry, gdata)
    origins = np.array([data.oMf[i].translation for i in range(pm.nframes)
                        if pm.frames[i].type == pin.FrameType.BODY])
    sticks = 0
    for obj, placement in zip(geometry.geometryObjects, gdata.oMg, strict=True):
        if obj.geometry.__class__.__name__ != "Cylinder":
            continue
        half = obj.geometry.halfLength
        for end in (-half, half):
            point = placement.act(np.array([0.0, 0.0, end]))
            assert np.min(np.linalg.norm(origins - point, axis=1)) < 1e-9, obj.name
        sticks += 1
    offsets = [np.array([float(v) for v in j.find("origin").get("xyz").split()])
               for j in ET.fromstring(text).findall("joint")]
    assert sticks == sum(np.linalg.norm(p) > 1e-9 for p in offsets) > 0   # one per joint offset
