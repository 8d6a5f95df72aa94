"""The servo as the sampled-data loop it is: gains stated in continuous time, run at whatever
period the states arrive, each effort held until the next one (zero-order hold, as the driver
and a real drive do), and sometimes applied a period or two late.

With an exact model, computed torque leaves each joint a unit-mass double integrator
q̈ = u under the servo u = −(K_p q + K_v q̇ + K_i ∫q) (error coordinates). Sampled at period T,
the effort held over each period and applied d periods late, its characteristic equation is

    2 z^d (z − 1)³ + T² (z + 1) (K_p (z − 1) + K_i T z) + 2 K_v T (z − 1)² = 0

(divided by (z − 1) when K_i = 0), and the loop is stable when every root has |z| < 1. Its
roots depend only on (K_v T, K_p T², K_i T³): scaling the gains as (s K_v, s² K_p, s³ K_i) (every
closed-loop pole times s, the damping unchanged) is the same loop as the nominal gains at
period s T. So one number per joint, the critical period T_c (the shortest T at which some
delay d ≤ DESIGN_DELAY destabilises the nominal gains), gives the scale that keeps the loop
stable at any period: s = min(1, T_c / (PERIOD_MARGIN · T̂)), T̂ the longest state interval
seen lately (:class:`ServoSchedule`). docs/controllers.md has the analysis and the figures.
"""
import math

import numpy as np

DESIGN_DELAY = 2        # periods: the loop stays stable with the effort applied up to this late
PERIOD_MARGIN = 2.0     # T̂ may be this many times longer than the longest interval seen lately
RELEASE_TIME = 2.0      # s: the peak-held interval T̂ decays by e per RELEASE_TIME of state time


def loop_matrix(kp, kv, ki, period, delay=0):
    """The closed-loop transition matrix of one joint over one period, in error coordinates
    (q is the error's negative, the reference at rest at 0): state [q, q̇, the controller's
    ∫e of the previous cycle (if K_i > 0), the efforts u_{k−1} … u_{k−d} not applied yet]. The law
    is the controllers' own: ∫e takes e_k T first, then u_k = K_p e_k + K_v ė_k + K_i ∫e."""
    T, d = float(period), int(delay)
    integral = ki > 0.0
    m = 2 + integral
    A = np.zeros((m + d, m + d))
    law = np.zeros(m + d)                                # u_k as a function of the state at k
    law[:2] = -kp, -kv
    if integral:
        law[0] -= ki * T
        law[2] = ki
        A[2, 0], A[2, 2] = -T, 1.0                       # ∫e_k = ∫e_{k−1} − T q_k
    applied = law if d == 0 else np.eye(m + d)[m + d - 1]
    A[0, 0], A[0, 1] = 1.0, T                            # the plant q̈ = u, u held over T
    A[0] += 0.5 * T * T * applied
    A[1, 1] = 1.0
    A[1] += T * applied
    if d:
        A[m] = law                                       # u_k joins the queue; the oldest is applied
        for j in range(1, d):
            A[m + j, m + j - 1] = 1.0
    return A


def characteristic_polynomial(kp, kv, ki, period, delay=0):
    """Coefficients (highest power first) of the loop's characteristic polynomial in z (module
    docstring): the second formulation the tests hold the matrix to."""
    T, d = float(period), int(delay)
    z_to_d = np.eye(1, d + 1).ravel()                     # z^d
    z_minus_1 = np.array([1.0, -1.0])
    if kp <= 0.0 and ki <= 0.0:            # velocity loop only: z^d (z − 1) + K_v T = 0
        return np.polyadd(np.polymul(z_to_d, z_minus_1), [kv * T])
    if ki > 0.0:
        lhs = 2.0 * np.polymul(z_to_d, np.poly([1.0, 1.0, 1.0]))                   # 2 z^d (z − 1)³
        servo = np.polyadd(kp * z_minus_1, [ki * T, 0.0])                         # K_p (z − 1) + K_i T z
        rhs = np.polyadd(T * T * np.polymul([1.0, 1.0], servo), 2.0 * kv * T * np.poly([1.0, 1.0]))
    else:
        lhs = 2.0 * np.polymul(z_to_d, np.poly([1.0, 1.0]))
        rhs = np.polyadd(kp * T * T * np.array([1.0, 1.0]), 2.0 * kv * T * z_minus_1)
    return np.polyadd(lhs, rhs)


def spectral_radius(kp, kv, ki, period, delays=range(DESIGN_DELAY + 1)):
    """max |z| of the loop over the given delays (periods). Without K_p and K_i the position is
    not servoed (an eigenvalue at 1 at every period): only the velocity loop is judged."""
    if kp <= 0.0 and ki <= 0.0:
        return max(float(np.abs(np.roots(characteristic_polynomial(kp, kv, ki, period, d))).max())
                   for d in delays)
    return max(float(np.abs(np.linalg.eigvals(loop_matrix(kp, kv, ki, period, d))).max()) for d in delays)


def critical_period(kp, kv, ki, max_delay=DESIGN_DELAY):
    """The shortest period T (s) at which the loop with these gains is not stable for some delay
    d ≤ max_delay. Found by stepping T up on a geometric grid from far inside the stable region
    (ρ → 1⁻ as T → 0, so the first unstable grid point brackets the first crossing) and
    bisecting. inf when the period cannot be the cause: zero gains, or gains whose loop is
    unstable even when sampled fast (unstable in continuous time: not ours to fix by scaling)."""
    if kp <= 0.0 and kv <= 0.0 and ki <= 0.0:
        return math.inf
    delays = range(max_delay + 1)
    # a time scale of the gains: the fastest of 1/K_v, 1/√K_p, 1/∛K_i
    scale = min(1.0 / g for g in (kv, math.sqrt(kp), ki ** (1.0 / 3.0)) if g > 0.0)

    def unstable(T):
        return spectral_radius(kp, kv, ki, T, delays) >= 1.0

    low = 1e-3 * scale
    if unstable(low):
        return math.inf
    high = low * 1.1
    while not unstable(high):
        low, high = high, high * 1.1
        if high > 1e6 * scale:        # a loop stable at every period (K_v alone, no delay)
            return math.inf
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (low, middle) if unstable(middle) else (middle, high)
    return low


class ServoSchedule:
    """Per joint (or axis): the scale s of the servo bandwidth for the state intervals measured
    so far. ``update(dt)`` after each state; ``scale`` is the current s (n,), 1 while the states
    come fast enough for the nominal gains."""

    def __init__(self, kp, kv, ki):
        kp, kv, ki = (np.broadcast_to(np.asarray(g, dtype=float), np.shape(kp)) for g in (kp, kv, ki))
        cache = {}
        for gains in zip(kp.ravel(), kv.ravel(), ki.ravel(), strict=True):
            if gains not in cache:
                cache[gains] = critical_period(*gains) / PERIOD_MARGIN
        self.safe_period = np.array([cache[g] for g in zip(kp.ravel(), kv.ravel(), ki.ravel(), strict=True)])
        self.interval = None         # T̂, s
        self.scale = np.ones_like(self.safe_period)

    def update(self, dt, latency=0.0):
        """Take a measured state interval dt (s) and the state's latency (s, 0 = unknown);
        returns the scale s per joint. An effort computed `latency` after its state is applied
        floor(latency / T) periods late; the loop judged at period T̂ ≥ latency / DESIGN_DELAY
        with up to DESIGN_DELAY periods of delay has at least that delay covered (the same delay
        at a shorter hold is no less stable: test_stability_sampling checks it)."""
        period = max(dt, latency / DESIGN_DELAY) if 0.0 < latency < math.inf else dt
        if self.interval is None or period >= self.interval:
            self.interval = period
        else:
            self.interval = max(period, self.interval * math.exp(-dt / RELEASE_TIME))
        np.minimum(1.0, self.safe_period / self.interval, out=self.scale)
        return self.scale
