"""Joint limits as a record, and the check every planner's output goes through.

Limits are per joint: position range [lower, upper] (rad or m), |velocity| ≤ velocity,
|acceleration| ≤ acceleration, |jerk| ≤ jerk (jerk may be infinite: not limited).
"""
from dataclasses import dataclass

import numpy as np

_KINDS = ("position", "velocity", "acceleration", "jerk")


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in SI units; ``names`` label the joints in messages."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray = None
    names: tuple = ()

    def __post_init__(self):
        lower = np.array(self.lower, dtype=float).reshape(-1)
        n = lower.size
        for name in ("lower", "upper", "velocity", "acceleration", "jerk"):
            value = getattr(self, name)
            value = np.full(n, np.inf) if value is None else np.array(value, dtype=float).reshape(-1)
            if value.size == 1 and n > 1:
                value = np.full(n, value[0])
            if value.size != n:
                raise ValueError(f"JointLimits.{name} must have {n} entries, got {value.size}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        names = tuple(self.names) or tuple(f"joint {i}" for i in range(n))
        if len(names) != n:
            raise ValueError(f"JointLimits.names must have {n} entries, got {len(names)}")
        object.__setattr__(self, "names", names)
        self.validate()

    @property
    def n(self):
        return self.lower.size

    def validate(self):
        """Raise ValueError naming the joint and limit that is not usable."""
        for i, name in enumerate(self.names):
            with np.errstate(invalid="ignore"):        # −∞ + ∞ is NaN, and refused, silently
                span_undefined = np.isnan(self.lower[i] + self.upper[i])
            if not (self.lower[i] <= self.upper[i]) or span_undefined:
                raise ValueError(f"limits of {name}: lower {self.lower[i]} must be <= upper {self.upper[i]}")
            for kind in ("velocity", "acceleration", "jerk"):
                value = getattr(self, kind)[i]
                if not value > 0.0:
                    raise ValueError(f"limits of {name}: {kind} limit must be > 0, got {value}")
            for kind in ("velocity", "acceleration"):
                if not np.isfinite(getattr(self, kind)[i]):
                    raise ValueError(f"limits of {name}: {kind} limit must be finite")

    @classmethod
    def from_model(cls, model):
        """The limits of a :class:`arm_kinematics.RobotModel`, in its joint order."""
        return cls(model.lower, model.upper, model.velocity_limits, model.acceleration_limits,
                   model.jerk_limits, tuple(model.joint_names))

    def scaled(self, velocity_scaling=1.0, acceleration_scaling=1.0):
        """Velocity and acceleration limits scaled by factors in (0, 1]; jerk is kept."""
        for name, value in (("velocity_scaling", velocity_scaling),
                            ("acceleration_scaling", acceleration_scaling)):
            if not (0.0 < value <= 1.0):
                raise ValueError(f"{name} must be in (0, 1], got {value}")
        return JointLimits(self.lower, self.upper, self.velocity * velocity_scaling,
                           self.acceleration * acceleration_scaling, self.jerk, self.names)


@dataclass(frozen=True)
class LimitViolation:
    """One broken limit: which kind, which joint, when, how much, and the limit itself."""

    kind: str
    joint_index: int
    joint_name: str
    time: float
    value: float
    limit: float

    def describe(self):
        return (f"{self.kind} of {self.joint_name} is {self.value:.6g} at t = {self.time:.6g} s, "
                f"beyond its limit {self.limit:.6g}")


def check_limits(samples, lower, upper, vmax, amax, jmax=None, names=None, rtol=1e-7, atol=1e-12):
    """Every broken limit of a sampled trajectory, worst sample per (kind, joint); [] if none.

    Position is checked against [lower, upper], |velocity| against vmax, |acceleration| against
    amax and, if ``jmax`` is given, |jerk| estimated by differencing consecutive acceleration
    samples (exact bound for a jerk-limited trajectory, by the mean value theorem). A value
    counts as broken when it exceeds the limit by more than rtol·|limit| + atol.

    >>> from arm_control.trajectory.records import JointTrajectorySamples
    >>> s = JointTrajectorySamples(np.array([0.0, 1.0]), np.array([[0.0], [2.0]]),
    ...     np.array([[0.0], [3.0]]), np.zeros((2, 1)), "demo", 1.0)
    >>> [v.kind for v in check_limits(s, [-1.0], [1.0], [2.5], [1.0])]
    ['position', 'velocity']
    """
    n = samples.positions.shape[1]
    names = tuple(names) if names else tuple(samples.joint_names) or tuple(f"joint {i}" for i in range(n))
    times = samples.times
    checks = [("position", samples.positions, np.asarray(lower, float), np.asarray(upper, float)),
              ("velocity", samples.velocities, -np.asarray(vmax, float), np.asarray(vmax, float)),
              ("acceleration", samples.accelerations, -np.asarray(amax, float), np.asarray(amax, float))]
    if jmax is not None and len(times) > 1:
        dt = np.diff(times)
        keep = dt > 1e-3 * np.max(dt)          # a sliver before t = duration would amplify roundoff
        jerk = np.diff(samples.accelerations, axis=0)[keep] / dt[keep, None]
        jerk_times = times[1:][keep]
        checks.append(("jerk", jerk, -np.asarray(jmax, float), np.asarray(jmax, float)))
    violations = []
    for kind, values, low, high in checks:
        low = np.broadcast_to(low, (n,))
        high = np.broadcast_to(high, (n,))
        t = jerk_times if kind == "jerk" else times
        if values.shape[0] == 0:
            continue
        excess = np.maximum(values - high - (rtol * np.abs(high) + atol),
                            low - values - (rtol * np.abs(low) + atol))
        excess = np.where(np.isnan(excess), np.inf, excess)
        for j in np.flatnonzero(np.max(excess, axis=0) > 0.0):
            k = int(np.argmax(excess[:, j]))
            limit = high[j] if values[k, j] > high[j] else low[j]
            violations.append(LimitViolation(kind, int(j), names[j], float(t[k]), float(values[k, j]),
                                             float(abs(limit) if kind != "position" else limit)))
    return violations


def peak_ratios(samples, limits):
    """max over samples of |v|/vmax, |a|/amax per joint: how much of each limit is used."""
    return (np.max(np.abs(samples.velocities), axis=0) / limits.velocity,
            np.max(np.abs(samples.accelerations), axis=0) / limits.acceleration)
