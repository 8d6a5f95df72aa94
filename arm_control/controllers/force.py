"""Force control against a spring environment (Craig §11.4, F52–F55) and hybrid
position/force control in a constraint frame (§11.5–11.6, F51).

The 1-DOF model (F52): a mass m pushes on a spring k_e; f_e = k_e x is the force on the
environment, so the actuator force is f = m ẍ + k_e x + f_dist = m k_e⁻¹ f̈_e + f_e + f_dist.
Laws, with e_f = f_d − f_e and α = m k_e⁻¹ k_pf:
- F53: f = m k_e⁻¹ (f̈_d + k_vf ė_f + k_pf e_f) + f_e           steady error e_f = f_dist / α
- F54: f = m k_e⁻¹ (f̈_d + k_vf ė_f + k_pf e_f) + f_d           steady error e_f = f_dist / (1 + α)
- F55 (practical): f = m [k_pf k_e⁻¹ e_f − k_vf ẋ] + f_d        (ẋ in place of the noisy ḟ_e / k_e)
  Closed loop: m ẍ + m k_vf ẋ + (k_e + m k_pf) x = (1 + α) f_d − f_dist, critically damped
  when k_vf = 2 √(k_pf + k_e / m).

On the arm (the hybrid controller) each force-controlled axis of {C} runs F55 as an acceleration
ẍ* = k_pf k_e⁻¹ e_f − k_vf ẋ, the Cartesian decoupling of F56 supplies m (= M_x) and the dynamics,
and f_d is fed forward as a wrench. Craig's selection matrices: S (position axes) and S' = I − S
(force axes, ``HybridGains.force_axes``) are diagonal in {C} (F51: the natural constraints of the
task fix which axes are which; the artificial constraints are the set-points on them).
"""
import numpy as np

from arm_control.controllers.base import finite_matrix, finite_vector
from arm_control.controllers.cartesian import CartesianController
from arm_control.controllers.records import ControlOutput

LAWS = ("F53", "F54", "F55")


def force_law_f53(m, k_e, k_pf, k_vf, e_f, e_f_dot, f_e, f_d_ddot=0.0):
    """F53. f = m k_e⁻¹ (f̈_d + k_vf ė_f + k_pf e_f) + f_e (the disturbance not fed forward)."""
    return m / k_e * (f_d_ddot + k_vf * e_f_dot + k_pf * e_f) + f_e


def force_law_f54(m, k_e, k_pf, k_vf, e_f, e_f_dot, f_d, f_d_ddot=0.0):
    """F54. f = m k_e⁻¹ (f̈_d + k_vf ė_f + k_pf e_f) + f_d (f_d in place of f_e + f_dist)."""
    return m / k_e * (f_d_ddot + k_vf * e_f_dot + k_pf * e_f) + f_d


def practical_force_acceleration(k_e, k_pf, k_vf, e_f, xdot):
    """F55's servo as an acceleration: ẍ* = k_pf k_e⁻¹ e_f − k_vf ẋ (per axis, arrays or floats)."""
    return k_pf / k_e * e_f - k_vf * xdot


def practical_force_law(m, k_e, k_pf, k_vf, e_f, xdot, f_d):
    """F55. f = m [k_pf k_e⁻¹ e_f − k_vf ẋ] + f_d."""
    return m * practical_force_acceleration(k_e, k_pf, k_vf, e_f, xdot) + f_d


def steady_state_force_error(law, f_dist, m, k_e, k_pf):
    """F53/F54. e_f at rest under a constant disturbance: f_dist/α (F53), f_dist/(1+α) (F54, F55)."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    alpha = m * k_pf / k_e
    return f_dist / alpha if law == "F53" else f_dist / (1.0 + alpha)


def critical_force_damping(k_pf, k_e, m):
    """k_vf that makes F55's closed loop critically damped: 2 √(k_pf + k_e/m) (1/s)."""
    return 2.0 * np.sqrt(k_pf + k_e / m)


def mass_spring_acceleration(m, k_e, f, x, f_dist=0.0):
    """F52. ẍ of the mass on the spring environment: (f − k_e x − f_dist) / m."""
    return (f - k_e * x - f_dist) / m


def selection_matrices(force_axes):
    """F51. (S, S'): diagonal 6×6 in {C}, S = 1 on position-controlled axes, S' = I − S."""
    S_prime = np.diag(np.asarray(force_axes, dtype=float))
    return np.eye(6) - S_prime, S_prime


def _rotate6(R, v):
    """[R v_lin; R v_ang] of a twist or wrench (one matmul over the (2, 3) view)."""
    return (v.reshape(2, 3) @ R.T).reshape(6)


class HybridController(CartesianController):
    """F51 + F55 + F56. Position servo on the axes of {C} where ``force_axes`` is False, the
    practical force law on the others, decoupled by the arm's Cartesian dynamics.

    Needs the measured wrench ``MeasuredState.wrench_T`` (tool on environment, in {T}) and a
    :class:`CartesianReference` with the pose / twist / accel set-points (used on the position
    axes), ``wrench_C`` (used on the force axes) and the constraint frame ``R_B_C`` (^B_C R).
    """

    mode = "hybrid"

    def servo(self, state, reference, T, twist, e, ed, accel_d):
        g = self.gains
        R_B_C = finite_matrix(getattr(reference, "R_B_C", None), (3, 3))
        f_d = finite_vector(getattr(reference, "wrench_C", None), 6)
        wrench_T = finite_vector(getattr(state, "wrench_T", None), 6)
        if R_B_C is None or f_d is None:
            raise _Unusable("reference R_B_C (3×3) or wrench_C (6) is not finite with the right size")
        if wrench_T is None:
            raise _Unusable("the measured wrench_T is missing or not 6 finite values (force modes need it)")
        R_C_T = R_B_C.T @ T[:3, :3]
        f_C = _rotate6(R_C_T, wrench_T)                      # what the tool exerts, in {C}
        xdot_C = _rotate6(R_B_C.T, twist)
        position_C = _rotate6(R_B_C.T, accel_d + g.kv * ed + g.kp * e)
        e_f = f_d - f_C
        axes = g.force_axes
        force_C = practical_force_acceleration(g.environment_stiffness, g.k_pf, g.k_vf, e_f, xdot_C)
        if g.k_if.any():
            self.force_integral = np.clip(self.force_integral + np.where(axes, e_f * self.dt, 0.0),
                                          -g.force_integral_limit, g.force_integral_limit)
            force_C += g.k_if / g.environment_stiffness * self.force_integral
        xdd = _rotate6(R_B_C, np.where(axes, force_C, position_C))
        feedforward = _rotate6(R_B_C, np.where(axes, f_d, 0.0))
        return xdd, feedforward, np.where(axes, e_f, 0.0)

    def __init__(self, model, gains, actuators=True):
        super().__init__(model, gains, actuators)
        self.force_integral = np.zeros(6)        # ∫e_f dt in {C} (N·s), only with k_if > 0
        self.dt = 0.0

    def reset(self, state, tau=None):
        self.force_integral = np.zeros(6)
        return super().reset(state, tau)

    def _compute(self, q, qd, state, reference, dt):
        self.dt = dt
        try:
            return super()._compute(q, qd, state, reference, dt)
        except _Unusable as problem:
            return ControlOutput.invalid(self.n, str(problem))


class ForceController(HybridController):
    """Force regulation on ``force_axes`` while the pose reference holds the other axes still:
    the hybrid law under the name of arm_controller's ``force`` mode."""

    mode = "force"


class _Unusable(ValueError):
    """An unusable reference or measurement, turned into an invalid output."""
