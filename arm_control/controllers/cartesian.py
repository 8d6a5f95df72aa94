"""Cartesian-space controllers: decoupled control (F56) and active stiffness (F57, F58).

Cartesian decoupling (Craig §10.8): F = M_x(θ) ẍ* + V_x(θ, θ̇) + G_x(θ), τ = Jᵀ F, with
M_x = J⁻ᵀ M J⁻¹, V_x = J⁻ᵀ (V − M J⁻¹ J̇ θ̇), G_x = J⁻ᵀ G and the servo
ẍ* = ẍ_d + K_v ė + K_p e per axis of {B}. Substituting, τ = M J⁻¹ (ẍ* − J̇ θ̇) + V + G, which is
how the loop evaluates it: one 6×6 solve and one RNEA, no M_x formed (:func:`cartesian_dynamics`
forms the three terms explicitly, for the tests and for diagnostics).

The pose error e = [p_d − p; log(R_d Rᵀ)] is in {B} (orientation as an angle-axis vector),
ė = [v_d; ω_d] − J θ̇. J is the geometric Jacobian of the tool origin, [v; ω] in {B}.
"""
import math

import numpy as np
import pinocchio as pin

from arm_control.controllers.base import Controller, finite_matrix, finite_vector
from arm_control.controllers.records import CartesianReference, ControlOutput, JointReference
from arm_control.trajectory.cartesian import StraightLine
from arm_control.trajectory.polynomial import quintic_trajectory


def pose_error(T_d, T):
    """[p_d − p; log(R_d Rᵀ)] (m, rad) in {B}: the displacement that takes T to T_d."""
    e = np.empty(6)
    e[:3] = T_d[:3, 3] - T[:3, 3]
    e[3:] = pin.log3(T_d[:3, :3] @ T[:3, :3].T)
    return e


def cartesian_dynamics(control_model, q, qd):
    """F56. (M_x, V_x, G_x) of the tool origin in {B}, from M, V, G and J (square J only)."""
    M = control_model.mass_matrix(q)
    G = control_model.gravity(q)
    V = pin.nonLinearEffects(control_model.pin_model, control_model.data, q, qd) - G
    _, J, Jdqd = control_model.tool_kinematics(q, qd)
    J_inv = np.linalg.inv(J)
    M_x = J_inv.T @ M @ J_inv
    return M_x, J_inv.T @ V - M_x @ Jdqd, J_inv.T @ G


def joint_stiffness(J, stiffness):
    """F57. K_θ = Jᵀ K_px J: the joint stiffness that gives the Cartesian stiffness diag(K_px)."""
    return J.T @ (np.asarray(stiffness)[:, None] * J)


def line_reference(T_0, T_1, duration):
    """reference_at(t) → CartesianReference on the straight line T_0 → T_1 (Craig §7.6: the
    trajectory package's :class:`StraightLine`), timed by a rest-to-rest quintic s(t) of
    `duration` s; held at T_1 afterwards."""
    line = StraightLine(T_0, T_1)
    scaling = quintic_trajectory([0.0], [1.0], float(duration))

    def reference_at(t):
        if t >= duration:
            return CartesianReference.hold(line.T_1)
        s, sdot, sddot = (float(x[0, 0]) for x in scaling.evaluate([max(t, 0.0)]))
        return CartesianReference(line.pose(s), line.twist(sdot), line.twist(sddot))
    return reference_at


class CartesianController(Controller):
    """F56. Decoupled control of the tool pose; the reference is a :class:`CartesianReference`."""

    mode = "cartesian"

    def hold(self, state):
        q = np.asarray(state.q, dtype=float)
        return CartesianReference.hold(self.model.tool_kinematics(q, self.model.zeros)[0])

    def cartesian_arrays(self, reference):
        T_d = finite_matrix(getattr(reference, "T_B_T", None), (4, 4))
        twist = finite_vector(getattr(reference, "twist", None), 6)
        accel = finite_vector(getattr(reference, "accel", None), 6)
        for name, value in (("T_B_T", T_d), ("twist", twist), ("accel", accel)):
            if value is None:
                return None, f"reference {name} is not finite with the right size"
        return (T_d, twist, accel), ""

    def _compute(self, q, qd, state, reference, dt):
        arrays, reason = self.cartesian_arrays(reference)
        if arrays is None:
            return ControlOutput.invalid(self.n, reason)
        T_d, twist_d, accel_d = arrays
        T, J, Jdqd = self.model.tool_kinematics(q, qd)
        e = pose_error(T_d, T)
        twist = J @ qd
        ed = twist_d - twist
        xdd, F_feedforward, force_error = self.servo(state, reference, T, twist, e, ed, accel_d)
        return self.decoupled(q, qd, J, Jdqd, xdd, twist_d, F_feedforward, e, ed, force_error)

    def servo(self, state, reference, T, twist, e, ed, accel_d):
        """ẍ* (6, {B}), a feedforward wrench (or None) and the force error (or None)."""
        return accel_d + self.gains.kv * ed + self.gains.kp * e, None, None

    def decoupled(self, q, qd, J, Jdqd, xdd, twist_d, F_feedforward, e, ed, force_error):
        """τ = Jᵀ (M_x ẍ* + V_x + G_x [+ F_ff]) = M J⁻¹ (ẍ* − J̇θ̇) + V + G [+ Jᵀ F_ff]."""
        rhs = np.array((xdd - Jdqd, twist_d)).T          # (6, 2); np.column_stack costs 3× more
        try:
            solved = np.linalg.solve(J, rhs) if self.n == 6 else np.linalg.lstsq(J, rhs, rcond=None)[0]
        except np.linalg.LinAlgError:
            return ControlOutput.invalid(self.n, "the Jacobian is singular at this configuration")
        tau = self.model.inverse_dynamics(q, qd, solved[:, 0], solved[:, 1])
        if F_feedforward is not None:
            tau += J.T @ F_feedforward
        if not math.isfinite(sum(tau.tolist())):
            return ControlOutput.invalid(self.n, "the Jacobian is too close to singular here")
        return self.output(tau, error=e, error_rate=ed, force_error=force_error)


class ComplianceController(Controller):
    """F57/F58. τ = Jᵀ K_px J E + K_v Ė + G(θ), E = θ_d − θ: a position servo whose stiffness,
    seen at the tool, is K_px per Cartesian axis (in {B} or {T}, ``ComplianceGains.frame``).
    Under a wrench F applied to the tool the arm settles displaced by K_px⁻¹ F (to first order).
    The reference is a :class:`JointReference` (θ̈_d unused)."""

    mode = "compliance"

    def hold(self, state):
        return JointReference.hold(state.q)

    def _compute(self, q, qd, state, reference, dt):
        q_d, qd_d = finite_vector(getattr(reference, "q", None), self.n), finite_vector(
            getattr(reference, "qd", None), self.n)
        if q_d is None or qd_d is None:
            return ControlOutput.invalid(self.n, f"reference {'q' if q_d is None else 'qd'} is not "
                                         f"{self.n} finite values")
        g = self.gains
        J = self.model.tool_jacobian(q, local=g.frame == "tool")
        E, E_dot = q_d - q, qd_d - qd
        tau = J.T @ (g.stiffness * (J @ E)) + g.damping * E_dot + self.model.gravity(q)
        return self.output(tau, error=E, error_rate=E_dot)
