"""Shared by the controller tests: the PUMA 560 as filed, and with ideal drives (no friction)."""
import pytest
from robot_samples import ROBOTS

from arm_control.controllers import scaled_model
from arm_kinematics import RobotModel


@pytest.fixture(scope="module")
def puma():
    return RobotModel.from_yaml(ROBOTS / "puma560.yaml")


@pytest.fixture(scope="module")
def ideal_puma(puma):
    """The PUMA with ideal drives (gears and rotor inertias kept, no friction)."""
    return scaled_model(puma, 1.0, friction_factor=0.0)
