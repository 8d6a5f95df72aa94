"""Tool wrenches on arms whose joint frames are not the DH frames (found by mutation testing,
docs/mutation/arm_dynamics.md): every robot of the other dynamics tests is a DH arm with every
`post` the identity, so Pinocchio could take the tool's placement from any joint's `post`. The
UR5 (URDF: `post` ≠ identity) and the Panda (a tool offset and rotation) against Newton–Euler
and Lagrange; and a link without inertial data (massless), which no robot file has. Pure, seeded."""
import numpy as np
import pytest
import yaml
from robot_samples import ROBOTS

from arm_dynamics import inverse_dynamics
from arm_kinematics import RobotModel


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_a_tool_wrench_gives_the_same_torques_by_every_method(robot):
    model = RobotModel.from_yaml(ROBOTS / f"{robot}.yaml")
    assert robot == "panda" or not np.allclose(model.post[-1], np.eye(4))
    rng = np.random.default_rng(1414)
    q, qd, qdd = rng.uniform(-1.0, 1.0, (3, 2, model.n))
    wrench_T = rng.uniform(-30.0, 30.0, 6)
    reference = inverse_dynamics(model, q, qd, qdd, tool_wrench=wrench_T)
    free = inverse_dynamics(model, q, qd, qdd)
    assert np.abs(reference - free).max() > 1.0            # the wrench matters here
    for method in ("lagrange", "pinocchio"):
        np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd, method=method, tool_wrench=wrench_T),
                                   reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())
        np.testing.assert_allclose(inverse_dynamics(model, q[0], qd[0], qdd[0], method=method,
                                                    tool_wrench=wrench_T), reference[0], rtol=1e-9,
                                   atol=1e-9 * np.abs(reference).max())


def test_a_link_without_inertial_data_is_massless_in_every_method(tmp_path):
    """A robot file may leave out a link's inertial block (a massless link, joint_frame_inertials):
    every robot of the other tests has all of them. Newton–Euler and Lagrange share
    joint_frame_inertials; Pinocchio's model is built on its own path, so it is the reference."""
    data = yaml.safe_load((ROBOTS / "puma560.yaml").read_text())
    del data["joints"][2]["inertial"]                    # the middle link: later ones still count
    (tmp_path / "puma_no_link_3.yaml").write_text(yaml.safe_dump(data))
    model = RobotModel.from_yaml(tmp_path / "puma_no_link_3.yaml")
    assert model.joints[2].inertial is None and model.joints[5].inertial is not None
    rng = np.random.default_rng(1415)
    q, qd, qdd = rng.uniform(-1.0, 1.0, (3, 2, model.n))
    reference = inverse_dynamics(model, q, qd, qdd, method="pinocchio")
    full = inverse_dynamics(RobotModel.from_yaml(ROBOTS / "puma560.yaml"), q, qd, qdd, method="pinocchio")
    assert np.abs(reference - full).max() > 0.1           # link 3's mass mattered
    for method in ("newton_euler", "lagrange"):
        np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd, method=method), reference,
                                   rtol=1e-9, atol=1e-9 * np.abs(reference).max())
