"""What a controller believes about the arm: its dynamics terms, on preallocated Pinocchio buffers.

A controller is built once from a :class:`arm_kinematics.RobotModel` (the robot file). The
model-based laws need M(θ) a + V(θ, θ̇) + G(θ) for one acceleration a per cycle; Pinocchio's RNEA
gives exactly that in one O(n) call (``rnea(q, q̇, a) = M a + V + G``, the identity the tests
check against CRBA + nonLinearEffects), which is what keeps computed torque inside its budget.

With ``actuators=True`` (default) the robot file's drive model is part of the belief (F50): the
reflected rotor inertias η² I_m on M's diagonal (Pinocchio's armature), the viscous friction
(b + η² b_m) θ̇ and the Coulomb friction f_c, compensated with the sign of the *reference*
velocity, smoothed by tanh(θ̇_d / v_s) (the measured velocity's sign chatters at rest).

:func:`scaled_model` makes the deliberately wrong model of a robustness test.
"""
import copy
import dataclasses

import numpy as np
import pinocchio as pin

from arm_dynamics.actuator import joint_damping
from arm_dynamics.pinocchio_backend import pinocchio_model_data

COULOMB_SMOOTHING = 0.01    # rad/s: v_s of the Coulomb compensation tanh(θ̇_d / v_s)


def scaled_model(model, mass_factor=1.0, friction_factor=1.0):
    """A copy of `model` whose link masses and inertia tensors are multiplied by `mass_factor`
    and whose drive friction (b, b_m, f_c) by `friction_factor` (COMs, kinematics, limits, gears
    and rotor inertias unchanged): a controller's model with a known error, or (friction_factor=0)
    an arm with ideal drives.

    >>> import pathlib
    >>> from arm_kinematics import RobotModel
    >>> m = RobotModel.from_yaml(pathlib.Path(__file__).parents[2] / "config/robots/puma560.yaml")
    >>> heavy = scaled_model(m, 1.1)
    >>> round(heavy.joints[1].inertial.mass / m.joints[1].inertial.mass, 12), heavy.n
    (1.1, 6)
    """
    for name, value in (("mass_factor", mass_factor), ("friction_factor", friction_factor)):
        if not (np.isfinite(value) and value >= 0.0) or (name == "mass_factor" and value == 0.0):
            raise ValueError(f"{name} must be finite and {'> 0' if name == 'mass_factor' else '>= 0'}, "
                             f"got {value}")

    def scaled(joint):
        changes = {}
        if joint.inertial is not None:
            changes["inertial"] = dataclasses.replace(
                joint.inertial, mass=joint.inertial.mass * mass_factor,
                inertia=np.asarray(joint.inertial.inertia) * mass_factor)
        if joint.actuator is not None:
            a = joint.actuator
            changes["actuator"] = dataclasses.replace(
                a, rotor_damping=a.rotor_damping * friction_factor,
                viscous_friction=a.viscous_friction * friction_factor,
                coulomb_friction=a.coulomb_friction * friction_factor)
        return dataclasses.replace(joint, **changes)

    joints = tuple(scaled(j) for j in model.joints)
    copy_of_model = copy.copy(model)            # kinematic constants are shared (they are read-only)
    copy_of_model.description = dataclasses.replace(model.description, joints=joints)
    copy_of_model.joints = joints
    copy_of_model._kernel = None
    return copy_of_model


class ControlModel:
    """Pinocchio model and Data of the controller's robot, tool frame, limits and friction.

    One instance per controller (a ``Data`` is a work buffer: not shared between threads).
    """

    def __init__(self, model, actuators=True):
        missing = [j.name for j in model.joints if j.inertial is None]
        if missing:
            raise ValueError(f"model-based control needs inertial data for every link; missing for "
                             f"joint(s) {', '.join(missing)}")
        self.robot = model
        self.n = model.n
        # the backend's cached Pinocchio model of this RobotModel, with a Data of our own
        self.pin_model, self.data = pinocchio_model_data(model, with_armature=actuators, fresh=True)
        self.tool_id = self.pin_model.getFrameId("tool")
        self.effort_limits = np.array(model.effort_limits, dtype=float)
        self.negative_limits = -self.effort_limits
        self.damping = joint_damping(model) if actuators else np.zeros(self.n)
        coulomb = [j.actuator.coulomb_friction if (actuators and j.actuator) else 0.0 for j in model.joints]
        self.coulomb = np.array(coulomb, dtype=float)
        self.has_friction = bool(self.damping.any() or self.coulomb.any())
        self.zeros = np.zeros(self.n)

    def inverse_dynamics(self, q, qd, qdd, qd_reference):
        """M(θ) θ̈ + V(θ, θ̇) + G(θ) + friction compensation (F46's α θ̈ + β), one RNEA call."""
        tau = pin.rnea(self.pin_model, self.data, q, qd, qdd)          # data.tau: a view, reused
        if self.has_friction:
            return tau + self.damping * qd + self.coulomb * np.tanh(qd_reference * (1.0 / COULOMB_SMOOTHING))
        return tau.copy()

    def gravity(self, q):
        """G(θ) (``computeGeneralizedGravity``)."""
        return pin.computeGeneralizedGravity(self.pin_model, self.data, q).copy()

    def mass_matrix(self, q):
        """M(θ) by CRBA (with the armature when actuators=True), symmetric (n, n)."""
        upper = np.triu(pin.crba(self.pin_model, self.data, q))
        return upper + np.triu(upper, 1).T

    def tool_kinematics(self, q, qd):
        """(^B_T T, J, J̇ q̇) of the tool origin, J and J̇q̇ in {B} ([v; ω], classical acceleration).

        One forward pass at zero acceleration gives J̇ q̇ as the tool's classical acceleration.
        """
        model, data = self.pin_model, self.data
        pin.forwardKinematics(model, data, q, qd, self.zeros)
        pin.computeJointJacobians(model, data, q)
        T = pin.updateFramePlacement(model, data, self.tool_id).homogeneous
        J = pin.getFrameJacobian(model, data, self.tool_id, pin.LOCAL_WORLD_ALIGNED)
        Jdqd = pin.getFrameClassicalAcceleration(model, data, self.tool_id, pin.LOCAL_WORLD_ALIGNED).vector
        return T, J, Jdqd

    def tool_jacobian(self, q, local=False):
        """6×n Jacobian of the tool origin, [v; ω] in {B} (local=False) or in {T} (local=True)."""
        reference = pin.LOCAL if local else pin.LOCAL_WORLD_ALIGNED
        return pin.computeFrameJacobian(self.pin_model, self.data, q, self.tool_id, reference)

    def clamp(self, tau):
        """τ clamped to ±effort limits, and the mask of clamped joints."""
        limit = self.effort_limits
        saturated = np.abs(tau) > limit
        if saturated.any():
            tau = np.maximum(np.minimum(tau, limit), self.negative_limits)   # np.clip: 5× slower here
        return tau, saturated
