"""Shared by the controller tests: the PUMA 560 as filed, and with ideal drives (no friction)."""
import functools

import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_control.controllers import HybridGains, scaled_model
from arm_kinematics import RobotModel

Q0 = np.array([0.0, -0.5, -1.0, 0.0, 0.4, 0.0])     # a PUMA pose away from singularities
DT = 0.001                                           # s: the controllers' cycle in one-cycle checks


@functools.lru_cache(maxsize=None)
def puma_model():
    return RobotModel.from_yaml(ROBOTS / "puma560.yaml")


@functools.lru_cache(maxsize=None)
def ideal_puma_model():
    """The PUMA with ideal drives (gears and rotor inertias kept, no friction)."""
    return scaled_model(puma_model(), 1.0, friction_factor=0.0)


def raises_exactly(message, call, *args):
    """call(*args) raises ValueError with exactly `message` (the field named, the value shown)."""
    with pytest.raises(ValueError) as caught:
        call(*args)
    assert str(caught.value) == message


def hybrid_gains(**changes):
    """Hybrid gains of the force tests (a 5,000 N/m environment), with `changes`."""
    fields = dict(kp=900.0, kv=60.0, k_pf=400.0, k_vf=60.0, environment_stiffness=5000.0)
    return HybridGains(**{**fields, **changes})
