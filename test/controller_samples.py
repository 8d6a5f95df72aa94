"""Shared by the controller tests: the PUMA 560 as filed, and with ideal drives (no friction)."""
import functools

from robot_samples import ROBOTS

from arm_control.controllers import scaled_model
from arm_kinematics import RobotModel


@functools.lru_cache(maxsize=None)
def puma_model():
    return RobotModel.from_yaml(ROBOTS / "puma560.yaml")


@functools.lru_cache(maxsize=None)
def ideal_puma_model():
    """The PUMA with ideal drives (gears and rotor inertias kept, no friction)."""
    return scaled_model(puma_model(), 1.0, friction_factor=0.0)
