"""Input and output records of the controllers (Ruckig style: plain records in, a result out).

Conventions (SI, as everywhere in the suite):
- joint arrays are (n,) in ``model.joint_names`` order (rad | m, rad/s | m/s, ...);
- a twist or Cartesian acceleration is [v; ω] / [a; α] of the tool origin, expressed in {B};
- a wrench is [f; n] (N, N·m) that the tool exerts ON the environment (the force sensor's
  reading, as in docs/design.md), moment about the tool origin. ``MeasuredState.wrench_T`` is in {T};
  a force set-point ``CartesianReference.wrench_C`` is in the constraint frame {C}, whose
  orientation in {B} is ``CartesianReference.R_B_C`` (^B_C R; default: {B}'s axes).
"""
import dataclasses
from dataclasses import dataclass, field

import numpy as np


def _vector(value, size, name):
    """A float copy of a scalar (broadcast) or a `size`-vector; ValueError naming `name`."""
    array = np.array(value, dtype=float)
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,):
        raise ValueError(f"{name} must be a number or {size} numbers, got shape {array.shape}")
    return array


@dataclass
class MeasuredState:
    """What the controller sees each cycle: joint positions and rates, (force modes) the
    wrench [f; n] the tool exerts on the environment, in {T} (None: no sensor), and the state's
    latency (s): how old it is when the controller computes on it (receive time − stamp, on the
    same clock; 0 = unknown or none, e.g. lockstep). Computed torque keeps its loop stable for
    that delay too (arm_control.controllers.sampling)."""

    q: np.ndarray
    qd: np.ndarray
    wrench_T: np.ndarray = None
    latency: float = 0.0


@dataclass
class JointReference:
    """Desired joint positions, velocities and accelerations θ_d, θ̇_d, θ̈_d."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @classmethod
    def hold(cls, q):
        """Stand still at q (the reference of a bumpless switch)."""
        q = np.array(q, dtype=float)
        return cls(q, np.zeros_like(q), np.zeros_like(q))


@dataclass
class CartesianReference:
    """Desired tool pose ^B_T T (4×4), twist and acceleration (6, in {B}), and for the force
    modes the wrench set-point [f; n] the tool should exert, in the constraint frame {C}."""

    T_B_T: np.ndarray
    twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    accel: np.ndarray = field(default_factory=lambda: np.zeros(6))
    wrench_C: np.ndarray = field(default_factory=lambda: np.zeros(6))
    R_B_C: np.ndarray = field(default_factory=lambda: np.eye(3))

    @classmethod
    def hold(cls, T_B_T, R_B_C=None):
        return cls(np.array(T_B_T, dtype=float), R_B_C=np.eye(3) if R_B_C is None else R_B_C)


@dataclass
class ControlOutput:
    """The result of one ``compute``: the joint efforts to command and the diagnostics.

    valid False: the inputs were unusable (non-finite, wrong size, dt ≤ 0, singular Jacobian);
    ``reason`` says which, ``tau`` is zeros and must not be sent (hold instead).
    error / error_rate: e = reference − measured (joint modes: n; Cartesian modes: 6, position
    and orientation error in {B}); integral: ∫e dt (joint modes); saturated: joints whose
    effort was clamped at the model's limit; force_error: e_f = f_d − f in {C} (force modes).
    """

    tau: np.ndarray
    valid: bool = True
    reason: str = ""
    error: np.ndarray = None
    error_rate: np.ndarray = None
    integral: np.ndarray = None
    saturated: np.ndarray = None
    force_error: np.ndarray = None

    @classmethod
    def invalid(cls, n, reason):
        return cls(np.zeros(n), False, reason)


class Gains:
    """Base of the per-mode gain records: ``check()`` returns '' or the reason naming the field;
    ``validate()`` raises ValueError with it (and returns the record, so it chains)."""

    _JOINT = ()      # fields with one value per joint (a number is broadcast)
    _AXIS = ()       # fields with one value per Cartesian axis [x y z rx ry rz]

    def sized(self, n):
        """A validated copy with every per-joint field n long and every per-axis field 6 long."""
        name = type(self).__name__
        changes = {f: _vector(getattr(self, f), n, f"{name}.{f}") for f in self._JOINT}
        changes.update({f: _vector(getattr(self, f), 6, f"{name}.{f}") for f in self._AXIS})
        return dataclasses.replace(self, **changes).validate()

    def check(self):
        raise NotImplementedError

    def validate(self):
        reason = self.check()
        if reason:
            raise ValueError(reason)
        return self

    def _nonnegative(self, *names, positive=()):
        for name in names:
            value = np.asarray(getattr(self, name), dtype=float)
            if np.isnan(value).any() or (value < 0.0).any():
                return f"{type(self).__name__}.{name} must be >= 0 (no NaN), got {value.tolist()}"
            if not name.endswith("integral_limit") and not np.isfinite(value).all():
                return f"{type(self).__name__}.{name} must be finite, got {value.tolist()}"
        for name in positive:
            value = np.asarray(getattr(self, name), dtype=float)
            if not (value > 0.0).all() or not np.isfinite(value).all():
                return f"{type(self).__name__}.{name} must be finite and > 0, got {value.tolist()}"
        return ""


@dataclass
class JointServoGains(Gains):
    """Per-joint kp, kv, ki and the bound |∫e| ≤ integral_limit (rad·s) of a joint servo."""

    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray = 0.0
    integral_limit: np.ndarray = np.inf

    _JOINT = ("kp", "kv", "ki", "integral_limit")

    def check(self):
        return self._nonnegative(*self._JOINT)


@dataclass
class JointPDGains(JointServoGains):
    """Independent-joint PD(+I) with gravity compensation: τ = K_p e + K_v ė + K_i ∫e + G(θ).

    kp N·m/rad, kv N·m·s/rad, ki N·m/(rad·s) (per joint); integral_limit rad·s bounds |∫e|."""


@dataclass
class ComputedTorqueGains(JointServoGains):
    """Servo gains of the partitioned law θ̈* = θ̈_d + K_v ė + K_p e + K_i ∫e (F46, F47), in the
    unit-mass system: kp 1/s², kv 1/s, ki 1/s³; integral_limit rad·s bounds |∫e|."""

    @classmethod
    def from_bandwidth(cls, bandwidth, integral=False, integral_limit=np.inf):
        """Critically damped: K_p = ω², K_v = 2ω (double pole at −ω). integral=True places a
        triple pole at −ω instead: K_v = 3ω, K_p = 3ω², K_i = ω³ (s³ + K_v s² + K_p s + K_i)."""
        w = np.asarray(bandwidth, dtype=float)
        if integral:
            return cls(3.0 * w**2, 3.0 * w, w**3, integral_limit)
        return cls(w**2, 2.0 * w, 0.0 * w, integral_limit)


@dataclass
class CartesianGains(Gains):
    """Cartesian servo ẍ* = ẍ_d + K_v ė + K_p e per axis [x, y, z, rx, ry, rz] of {B} (F56):
    kp 1/s², kv 1/s (6 values or one)."""

    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def from_bandwidth(cls, bandwidth):
        w = np.asarray(bandwidth, dtype=float)
        return cls(w**2, 2.0 * w)

    _AXIS = ("kp", "kv")

    def check(self):
        return self._nonnegative("kp", "kv")


@dataclass
class ComplianceGains(Gains):
    """Active stiffness τ = Jᵀ K_px J E + K_v Ė + G(θ) (F57, F58): ``stiffness`` K_px per
    Cartesian axis (N/m ×3, N·m/rad ×3) in ``frame`` ('base' {B} or 'tool' {T}); ``damping``
    K_v per joint (N·m·s/rad)."""

    stiffness: np.ndarray
    damping: np.ndarray
    frame: str = "base"

    _JOINT = ("damping",)
    _AXIS = ("stiffness",)

    def check(self):
        if self.frame not in ("base", "tool"):
            return f"ComplianceGains.frame must be 'base' or 'tool', got {self.frame!r}"
        return self._nonnegative("stiffness", "damping")


@dataclass
class HybridGains(Gains):
    """Hybrid position/force control in the constraint frame {C} (F51, F55).

    force_axes: 6 booleans [x, y, z, rx, ry, rz] of {C}, True = force-controlled (Craig's S'),
    False = position-controlled (S). Position axes: the Cartesian servo kp (1/s²), kv (1/s).
    Force axes, the practical law per axis ẍ* = k_pf k_e⁻¹ e_f − k_vf ẋ with the feedforward
    f_d (F55): k_pf (1/s²), k_vf (1/s), environment_stiffness k_e (N/m, N·m/rad) > 0.
    k_if (1/s³, default 0 = the textbook law) adds k_if k_e⁻¹ ∫e_f, |∫e_f| ≤ force_integral_limit
    (N·s): not in Craig's law, it removes the steady error a constant disturbance or the drives'
    stiction leaves (F54/F55 predict that error for k_if = 0).
    """

    kp: np.ndarray
    kv: np.ndarray
    k_pf: np.ndarray
    k_vf: np.ndarray
    environment_stiffness: np.ndarray
    force_axes: np.ndarray = field(default_factory=lambda: np.array([False, False, True] + [False] * 3))
    k_if: np.ndarray = 0.0
    force_integral_limit: np.ndarray = np.inf

    _AXIS = ("kp", "kv", "k_pf", "k_vf", "environment_stiffness", "k_if", "force_integral_limit")

    def sized(self, n):
        axes = np.array(self.force_axes)
        if axes.shape != (6,) or axes.dtype != bool:
            raise ValueError(f"HybridGains.force_axes must be 6 booleans, got {self.force_axes!r}")
        return dataclasses.replace(super().sized(n), force_axes=axes)

    def check(self):
        return (self._nonnegative("kp", "kv", "k_pf", "k_vf", "k_if", positive=("environment_stiffness",))
                or self._nonnegative("force_integral_limit"))
