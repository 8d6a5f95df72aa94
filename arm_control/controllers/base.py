"""What every controller shares: construction from the robot model, gains swapped only when
valid, the no-exception ``compute`` wrapper, input checks, and the clamp of the efforts.

``compute(state, reference, dt)`` never raises: unusable input (a NaN, a wrong size, dt ≤ 0)
gives a ``ControlOutput`` with ``valid=False`` and the reason, which the node answers by holding.
"""
import math

import numpy as np

from arm_control.controllers.model_terms import ControlModel
from arm_control.controllers.records import ControlOutput

FLOAT64 = np.dtype(float)    # builtin dtypes are singletons: `is` is 20× cheaper than ==


def finite_vector(value, size):
    """`value` as a float (size,) array if it is one and finite, else None (cheap: one sum)."""
    try:
        ready = isinstance(value, np.ndarray) and value.dtype is FLOAT64
        array = value if ready else np.asarray(value, dtype=float)
        if array.shape == (size,) and math.isfinite(sum(array.tolist())):
            return array
    except (TypeError, ValueError):
        pass
    return None


def finite_vectors(values, size):
    """The fast path of the hot loop: True when every value is already a float ndarray of shape
    (size,) and all are finite (one Python sum over them all: NaN and ±inf propagate)."""
    shape = (size,)
    total = 0.0
    for value in values:
        if not (isinstance(value, np.ndarray) and value.shape == shape and value.dtype is FLOAT64):
            return False
        total += sum(value.tolist())
    return math.isfinite(total)


def finite_matrix(value, shape):
    try:
        array = np.asarray(value, dtype=float)
        if array.shape == shape and math.isfinite(float(array.sum())):
            return array
    except (TypeError, ValueError):
        pass
    return None


class Controller:
    """Base of the controllers. Subclasses set ``mode`` and implement ``_compute`` and ``hold``."""

    mode = ""

    def __init__(self, model, gains, actuators=True):
        self.model = ControlModel(model, actuators)
        self.robot = model
        self.n = model.n
        self.gains = None
        self.set_gains(gains)
        self.integral = np.zeros(self.n)

    def set_gains(self, gains):
        """Validate and take new gains (outside the loop); ValueError naming the field if bad."""
        self.gains = gains.sized(self.n)

    def compute(self, state, reference, dt):
        """One control cycle → :class:`ControlOutput`. Never raises."""
        n = self.n
        q, qd = state.q, state.qd
        if not finite_vectors((q, qd), n):
            q, qd = finite_vector(q, n), finite_vector(qd, n)
        if q is None or qd is None:
            return ControlOutput.invalid(n, f"measured {'q' if q is None else 'qd'} is not {n} finite values")
        if not (isinstance(dt, (int, float)) and 0.0 < dt < math.inf):
            return ControlOutput.invalid(n, f"dt must be finite and > 0 s, got {dt!r}")
        try:
            return self._compute(q, qd, state, reference, dt)
        except Exception as error:   # a bug must not take the loop down: report and let the node hold
            return ControlOutput.invalid(n, f"{type(error).__name__}: {error}")

    def output(self, tau, **diagnostics):
        tau, saturated = self.model.clamp(tau)
        return ControlOutput(tau, True, "", saturated=saturated, **diagnostics)

    def reset(self, state, tau=None):
        """Bumpless switch into this controller: clear its memory and return the hold reference
        (the measured pose). ``tau`` (the efforts last sent, optional) presets the integrator
        where there is one, so that the first output equals it. Outside the loop: a non-finite
        or mis-sized measured q raises ValueError."""
        q = getattr(state, "q", None)
        if finite_vector(q, self.n) is None:
            raise ValueError(f"reset needs the measured q as {self.n} finite values, got {q!r}")
        self.integral = np.zeros(self.n)
        return self.hold(state)
