"""Joint-space controllers: independent-joint PD(+I) with gravity compensation, and Craig's
partitioned computed-torque law (F46, F47).

Both servo the joint error e = θ_d − θ, ė = θ̇_d − θ̇. The integral ∫e has two guards against
wind-up: it is clamped to ±integral_limit, and it stops growing on a joint whose effort was
clamped at its limit in the previous cycle while the error still pushes that way (conditional
integration).
"""
import numpy as np

from arm_control.controllers.base import Controller, finite_vector, finite_vectors
from arm_control.controllers.records import ControlOutput, JointReference


class JointServo(Controller):
    """The integrator, the reference checks and the bumpless reset shared by the joint laws."""

    def __init__(self, model, gains, actuators=True):
        super().__init__(model, gains, actuators)
        self._saturated = np.zeros(self.n, dtype=bool)
        self._tau_raw = np.zeros(self.n)

    def set_gains(self, gains):
        super().set_gains(gains)
        self._bounded = bool(np.isfinite(self.gains.integral_limit).any())
        self._integrating = bool(self.gains.ki.any())

    def hold(self, state):
        return JointReference.hold(state.q)

    def reference_arrays(self, reference):
        n = self.n
        try:
            arrays = reference.q, reference.qd, reference.qdd
            if finite_vectors(arrays, n):
                return arrays, ""
        except AttributeError:
            pass
        arrays = [finite_vector(getattr(reference, name, None), n) for name in ("q", "qd", "qdd")]
        for name, array in zip(("q", "qd", "qdd"), arrays, strict=True):
            if array is None:
                return None, f"reference {name} is not {n} finite values"
        return arrays, ""

    def integrate(self, e, dt):
        """∫e dt with the clamp and the conditional integration (see the module docstring)."""
        gains = self.gains
        if not self._integrating:
            return self.integral
        step = e * dt
        if self._saturated.any():
            step *= ~self._saturated | (e * self._tau_raw <= 0.0)
        self.integral += step
        if self._bounded:
            np.minimum(self.integral, gains.integral_limit, out=self.integral)
            np.maximum(self.integral, -gains.integral_limit, out=self.integral)
        return self.integral

    def finish(self, tau_raw, e, ed):
        tau, saturated = self.model.clamp(tau_raw)
        self._saturated, self._tau_raw = saturated, tau_raw
        return ControlOutput(tau, True, "", e, ed, self.integral.copy(), saturated)

    def reset(self, state, tau=None):
        reference = super().reset(state)
        self._saturated = np.zeros(self.n, dtype=bool)
        ki = self.gains.ki
        if tau is not None and ki.any() and (q := finite_vector(state.q, self.n)) is not None \
                and (qd := finite_vector(state.qd, self.n)) is not None \
                and (tau := finite_vector(tau, self.n)) is not None:
            zeros = np.zeros(self.n)
            tau_zero = self._law(q, qd, q, zeros, zeros, zeros)             # the output with ∫e = 0
            per_unit = self._integral_gain(q)                               # ∂τ/∂(∫e)
            preset = np.linalg.solve(per_unit, tau - tau_zero)
            self.integral = np.clip(np.where(ki > 0.0, preset, 0.0), -self.gains.integral_limit,
                                    self.gains.integral_limit)
        return reference

    def _compute(self, q, qd, state, reference, dt):
        arrays, reason = self.reference_arrays(reference)
        if arrays is None:
            return ControlOutput.invalid(self.n, reason)
        q_d, qd_d, qdd_d = arrays
        e = q_d - q
        self.integrate(e, dt)
        return self.finish(self._law(q, qd, q_d, qd_d, qdd_d, self.integral), e, qd_d - qd)


class JointPDController(JointServo):
    """τ = K_p e + K_v ė + K_i ∫e + G(θ): each joint its own servo, gravity fed forward.

    >>> import pathlib
    >>> from arm_kinematics import RobotModel
    >>> from arm_control.controllers import JointPDGains, MeasuredState
    >>> m = RobotModel.from_yaml(pathlib.Path(__file__).parents[2] / "config/robots/planar_3r.yaml")
    >>> pd = JointPDController(m, JointPDGains(kp=100.0, kv=20.0))
    >>> state = MeasuredState(np.zeros(3), np.zeros(3))
    >>> out = pd.compute(state, pd.reset(state), 0.001)   # hold: only gravity (last rod m g l_c)
    >>> out.valid, round(float(out.tau[2]), 4)
    (True, 0.4905)
    """

    mode = "joint_pd"

    def _law(self, q, qd, q_d, qd_d, qdd_d, integral):
        g = self.gains
        return g.kp * (q_d - q) + g.kv * (qd_d - qd) + g.ki * integral + self.model.gravity(q)

    def _integral_gain(self, q):
        return np.diag(np.where(self.gains.ki > 0.0, self.gains.ki, 1.0))


class ComputedTorqueController(JointServo):
    """F46/F47. τ = α τ' + β with α = M(θ), β = V(θ, θ̇) + G(θ) (+ the drive friction),
    τ' = θ̈_d + K_v ė + K_p e + K_i ∫e. With an exact model every joint's error then obeys
    ë + K_v ė + K_p e + K_i ∫e = 0, independently of the others and of the configuration.

    The model is the robot file's (pass ``scaled_model(model, 1.1)`` for a 10 % mass error).
    """

    mode = "computed_torque"

    def _law(self, q, qd, q_d, qd_d, qdd_d, integral):
        g = self.gains
        servo = qdd_d + g.kv * (qd_d - qd) + g.kp * (q_d - q) + g.ki * integral
        return self.model.inverse_dynamics(q, qd, servo, qd_d)

    def _integral_gain(self, q):
        return self.model.mass_matrix(q) @ np.diag(np.where(self.gains.ki > 0.0, self.gains.ki, 1.0))
