"""Joint-space controllers: independent-joint PD(+I) with gravity compensation, and Craig's
partitioned computed-torque law (F46, F47).

Both servo the joint error e = θ_d − θ, ė = θ̇_d − θ̇. The integral ∫e has two guards against
wind-up: it is clamped to ±integral_limit, and it stops growing on a joint whose effort was
clamped at its limit in the previous cycle while the error still pushes that way (conditional
integration).

Both run their servo on the sampled loop's terms (arm_control.controllers.sampling): the gains
are the nominal ones while the states come fast enough, and are scaled down as
(s K_v, s² K_p, s³ K_i) when the state interval grows, so that a late state cannot make the loop
unstable (docs/controllers.md, "The servo as a sampled loop"). Computed torque's servo acts on a
unit mass; PD's acts on the joint's own inertia, so its schedule is judged on the gains per unit
of the smallest inertia the joint shows (M's diagonal, with the rotor's), where a light distal
link (the Panda's last joint: 0.005 kg·m²) makes even 1 kHz too slow for the nominal gains.
"""
import numpy as np

from arm_control.controllers.base import Controller, finite_vector, finite_vectors
from arm_control.controllers.records import ControlOutput, JointReference
from arm_control.controllers.sampling import ServoSchedule

INERTIA_SAMPLES = 32     # seeded configurations over which PD's joint inertias are bounded below


class JointServo(Controller):
    """The integrator, the reference checks and the bumpless reset shared by the joint laws."""

    def __init__(self, model, gains, actuators=True):
        super().__init__(model, gains, actuators)
        self._saturated = np.zeros(self.n, dtype=bool)
        self._tau_raw = np.zeros(self.n)

    def set_gains(self, gains):
        previous = getattr(self, "schedule", None)
        super().set_gains(gains)
        g = self.gains
        self._bounded = bool(np.isfinite(g.integral_limit).any())
        self._integrating = bool(g.ki.any())
        # the gains the law uses this cycle (scaled with the state interval: _apply_scale)
        self.kp, self.kv, self.ki, self.integral_limit = g.kp, g.kv, g.ki, g.integral_limit
        per_unit_mass = self.unit_mass_inertia()
        self.schedule = ServoSchedule(g.kp / per_unit_mass, g.kv / per_unit_mass, g.ki / per_unit_mass)
        if previous is None or previous.interval is None:
            self.bandwidth_scale = np.ones(self.n)
            return
        # the link's timing stays; ∫e goes from the old scale to the new one
        self.schedule.interval = previous.interval
        self._apply_scale(self.schedule.update(previous.interval), changed_gains=True)

    def unit_mass_inertia(self):
        """What the servo's gains are divided by to act on a unit mass (per joint)."""
        return np.ones(self.n)

    def _apply_scale(self, scale, changed_gains=False):
        if not changed_gains and np.array_equal(scale, self.bandwidth_scale):
            return
        if self._integrating and hasattr(self, "integral"):
            self.integral *= (self.bandwidth_scale / scale) ** 3
        self.bandwidth_scale = scale.copy()
        g = self.gains
        cube = scale ** 3
        self.kp, self.kv, self.ki = g.kp * scale * scale, g.kv * scale, g.ki * cube
        self.integral_limit = g.integral_limit / cube

    _lead = 0.0      # s from the state to the middle of the hold its effort gets

    def _schedule(self, state, dt):
        """The cycle's gains from the state interval dt and the state's latency; the lead of
        the model terms (see ComputedTorqueController)."""
        latency = getattr(state, "latency", 0.0) or 0.0
        scale = self.schedule.update(dt, latency)
        if scale is not self.bandwidth_scale and not (scale == self.bandwidth_scale).all():
            self._apply_scale(scale)
        self._lead = latency + 0.5 * dt if 0.0 < latency < 1.0 else 0.5 * dt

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
        if not self._integrating:
            return self.integral
        step = e * dt
        if self._saturated.any():
            step *= ~self._saturated | (e * self._tau_raw <= 0.0)
        self.integral += step
        if self._bounded:
            np.minimum(self.integral, self.integral_limit, out=self.integral)
            np.maximum(self.integral, -self.integral_limit, out=self.integral)
        return self.integral

    def finish(self, tau_raw, e, ed):
        tau, saturated = self.model.clamp(tau_raw)
        self._saturated, self._tau_raw = saturated, tau_raw
        return ControlOutput(tau, True, "", e, ed, self.integral.copy(), saturated)

    def reset(self, state, tau=None):
        reference = super().reset(state)
        self._saturated = np.zeros(self.n, dtype=bool)
        ki = self.ki
        if tau is not None and ki.any() and (q := finite_vector(state.q, self.n)) is not None \
                and (qd := finite_vector(state.qd, self.n)) is not None \
                and (tau := finite_vector(tau, self.n)) is not None:
            zeros = np.zeros(self.n)
            tau_zero = self._law(q, qd, q, zeros, zeros, zeros)             # the output with ∫e = 0
            per_unit = self._integral_gain(q)                               # ∂τ/∂(∫e)
            preset = np.linalg.solve(per_unit, tau - tau_zero)
            self.integral = np.clip(np.where(ki > 0.0, preset, 0.0), -self.integral_limit,
                                    self.integral_limit)
        return reference

    def _compute(self, q, qd, state, reference, dt):
        self._schedule(state, dt)
        arrays, reason = self.reference_arrays(reference)
        if arrays is None:
            return ControlOutput.invalid(self.n, reason)
        q_d, qd_d, qdd_d = arrays
        e = q_d - q
        self.integrate(e, dt)
        return self.finish(self._law(q, qd, q_d, qd_d, qdd_d, self.integral), e, qd_d - qd)


class JointPDController(JointServo):
    """τ = K_p e + K_v ė + K_i ∫e + G(θ): each joint its own servo, gravity fed forward.

    The gains are scheduled on the state interval as computed torque's are, judged per unit of
    the joint's smallest inertia m_j (K_p / m_j, ...: the loop each joint closes on itself); G is
    evaluated at θ + θ̇ (L + dt/2), the middle of the hold, as computed torque's model terms.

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

    def unit_mass_inertia(self):
        """Per joint, the smallest diagonal of M (rotors included) over the joint centres and
        INERTIA_SAMPLES seeded configurations within the limits (±π for a revolute joint
        without them): the lightest the joint can be, where its servo is fastest. Once per model."""
        cached = getattr(self, "_unit_mass", None)
        if cached is None:
            robot = self.robot
            lower, upper = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
            rng = np.random.default_rng(0)
            poses = [0.5 * (lower + upper)] + [rng.uniform(lower, upper) for _ in range(INERTIA_SAMPLES)]
            cached = self._unit_mass = np.min([np.diag(self.model.mass_matrix(q)) for q in poses], axis=0)
        return cached

    def _law(self, q, qd, q_d, qd_d, qdd_d, integral):
        return (self.kp * (q_d - q) + self.kv * (qd_d - qd) + self.ki * integral
                + self.model.gravity(q + qd * self._lead))

    def _integral_gain(self, q):
        return np.diag(np.where(self.ki > 0.0, self.ki, 1.0))


class ComputedTorqueController(JointServo):
    """F46/F47. τ = α τ' + β with α = M(θ), β = V(θ, θ̇) + G(θ) (+ the drive friction),
    τ' = θ̈_d + K_v ė + K_p e + K_i ∫e. With an exact model every joint's error then obeys
    ë + K_v ė + K_p e + K_i ∫e = 0, independently of the others and of the configuration.

    The model is the robot file's (pass ``scaled_model(model, 1.1)`` for a 10 % mass error).

    The gains are the nominal servo; each cycle's dt (the state interval) feeds a
    :class:`ServoSchedule`, whose scale s ≤ 1 per joint gives the gains used: s K_v, s² K_p, s³ K_i,
    and integral_limit / s³ with ∫e rescaled by (s_old / s)³ when s changes, so the integral's
    action K_i ∫e and its authority K_i · integral_limit stay what they were (no bump).
    ``bandwidth_scale`` is the current s.

    The model terms α, β are evaluated where the arm will be in the middle of the hold this
    effort gets, θ + θ̇ (L + dt/2) (L: the state's latency, dt: the last state interval), not
    where it was: over a long or late hold the arm moves, and gravity compensation computed at
    the old pose is off by ∂G/∂θ θ̇ (L + dt/2), a negative damping where gravity pulls the arm
    away (an anti-spring: −37 1/s² at the Panda's default pose), which the scaled-down servo
    could not outweigh. At rest this is the plain law.
    """

    mode = "computed_torque"

    def _law(self, q, qd, q_d, qd_d, qdd_d, integral):
        servo = qdd_d + self.kv * (qd_d - qd) + self.kp * (q_d - q) + self.ki * integral
        return self.model.inverse_dynamics(q + qd * self._lead, qd, servo, qd_d)

    def _integral_gain(self, q):
        return self.model.mass_matrix(q) @ np.diag(np.where(self.ki > 0.0, self.ki, 1.0))
