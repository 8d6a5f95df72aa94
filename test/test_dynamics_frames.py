"""Tool wrenches on arms whose joint frames are not the DH frames (found by mutation testing,
docs/mutation/arm_dynamics.md): every robot of the other dynamics tests is a DH arm with every
`post` the identity, so Pinocchio could take the tool's placement from any joint's `post`. The
UR5 (URDF: `post` ≠ identity) and the Panda (a tool offset and rotation) against Newton–Euler
and Lagrange. Pure, seeded."""
import numpy as np
import pytest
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
