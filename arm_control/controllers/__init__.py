"""The controllers of Craig's chapters 9–11, pure (no ROS): records in, efforts out.

Modes (``Controller.mode``, the names of arm_controller's ``mode`` parameter) and the
reference each takes:
``joint_pd`` (:class:`JointPDController`, PD(+I) + gravity; JointReference), ``computed_torque``
(:class:`ComputedTorqueController`, F46/F47; JointReference), ``cartesian``
(:class:`CartesianController`, F56; CartesianReference), ``compliance``
(:class:`ComplianceController`, F57/F58; JointReference), ``force`` / ``hybrid``
(:class:`ForceController` / :class:`HybridController`, F51–F55; CartesianReference with
``wrench_C`` and ``R_B_C``, and ``MeasuredState.wrench_T`` from the force sensor).
``CONTROLLERS[mode]`` and ``GAINS[mode]`` give the classes by name. Each controller is created once from the
:class:`arm_kinematics.RobotModel` with its gains record (validated: ValueError naming the
field); per cycle ``compute(MeasuredState, reference, dt) -> ControlOutput`` never raises — a
non-finite or mis-sized input gives ``valid=False`` with a ``reason`` (then hold, do not send).
``reset(state, tau=None)`` on a mode switch returns the hold reference (the measured pose) and
clears the integrator (or presets it so the first output equals ``tau``: bumpless).
``set_gains(gains)`` swaps gains between cycles.

>>> import pathlib
>>> import numpy as np
>>> from arm_kinematics import RobotModel
>>> from arm_control.controllers import (ComputedTorqueController, ComputedTorqueGains,
...                                      JointReference, MeasuredState)
>>> m = RobotModel.from_yaml(pathlib.Path(__file__).parents[2] / "config/robots/puma560.yaml")
>>> ct = ComputedTorqueController(m, ComputedTorqueGains.from_bandwidth(20.0))   # K_p = ω², K_v = 2ω
>>> state = MeasuredState(q=np.zeros(6), qd=np.zeros(6))        # wrench_T only for force modes
>>> reference = ct.reset(state)                                  # JointReference(q, qd, qdd): hold
>>> out = ct.compute(state, JointReference(np.full(6, 0.01), np.zeros(6), np.zeros(6)), 0.001)
>>> out.valid, out.tau.shape, bool(out.saturated.any()), bool(np.allclose(out.error, 0.01))
(True, (6,), False, True)
>>> ct.compute(MeasuredState(np.full(6, np.nan), np.zeros(6)), reference, 0.001).reason
'measured q is not 6 finite values'
"""
from arm_control.controllers.cartesian import (
    CartesianController,
    ComplianceController,
    cartesian_dynamics,
    joint_stiffness,
    line_reference,
    pose_error,
)
from arm_control.controllers.force import ForceController, HybridController, selection_matrices
from arm_control.controllers.joint import ComputedTorqueController, JointPDController
from arm_control.controllers.model_terms import ControlModel, scaled_model
from arm_control.controllers.records import (
    CartesianGains,
    CartesianReference,
    ComplianceGains,
    ComputedTorqueGains,
    ControlOutput,
    HybridGains,
    JointPDGains,
    JointReference,
    MeasuredState,
)

CONTROLLERS = {c.mode: c for c in (JointPDController, ComputedTorqueController, CartesianController,
                                    ComplianceController, ForceController, HybridController)}
GAINS = {"joint_pd": JointPDGains, "computed_torque": ComputedTorqueGains, "cartesian": CartesianGains,
         "compliance": ComplianceGains, "force": HybridGains, "hybrid": HybridGains}

__all__ = [
    "CONTROLLERS", "GAINS", "CartesianController", "ComplianceController", "cartesian_dynamics",
    "joint_stiffness", "line_reference", "pose_error", "ForceController", "HybridController",
    "selection_matrices", "ComputedTorqueController", "JointPDController", "ControlModel", "scaled_model",
    "CartesianGains", "CartesianReference", "ComplianceGains", "ComputedTorqueGains", "ControlOutput",
    "HybridGains", "JointPDGains", "JointReference", "MeasuredState",
]
