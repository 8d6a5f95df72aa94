"""Linear segments with parabolic blends (Craig §7.3): between two points (F44) and through via
points (F45). Multi-joint; positions in rad (or m), times in s, accelerations as magnitudes.
"""
import numpy as np

from arm_control.trajectory.polynomial import rest_to_rest_minimum_time
from arm_control.trajectory.records import TrajectoryError


def _joint_names(names, n):
    return tuple(names) if names else tuple(f"joint {i}" for i in range(n))


def lspb_blend_time(theta_0, theta_f, t_f, thetaddot, names=None):
    """F44. Blend time t_b of the symmetric LSPB, per joint.

    From θ̈ t_b² − θ̈ t_f t_b + (θ_f − θ_0) = 0 (with θ̈ of the sign of θ_f − θ_0):
    t_b = t_f/2 − √(θ̈² t_f² − 4 θ̈ (θ_f − θ_0)) / (2θ̈). A solution exists only when
    |θ̈| ≥ 4|θ_f − θ_0|/t_f²; otherwise TrajectoryError('JOINT_LIMIT_VIOLATED') names the
    joint and that minimum acceleration.

    >>> float(lspb_blend_time(15.0, 75.0, 3.0, 48.0)[0])
    0.5
    """
    delta = np.abs(np.atleast_1d(np.asarray(theta_f, float) - np.asarray(theta_0, float)))
    acc = np.broadcast_to(np.abs(np.asarray(thetaddot, dtype=float)), delta.shape)
    t_f = float(t_f)
    if not np.isfinite(t_f) or t_f <= 0.0:
        raise ValueError(f"t_f must be a finite duration > 0 s, got {t_f}")
    minimum = 4.0 * delta / t_f**2
    short = acc < minimum * (1.0 - 1e-12)
    if np.any(short):
        j = int(np.flatnonzero(short)[0])
        name = _joint_names(names, delta.size)[j]
        raise TrajectoryError(
            "JOINT_LIMIT_VIOLATED",
            f"LSPB of {name}: blend acceleration {acc[j]:.6g} is below the minimum "
            f"4|θf − θ0|/t_f² = {minimum[j]:.6g} for t_f = {t_f:.6g} s",
            joint=name, joint_index=j, value=float(acc[j]), minimum=float(minimum[j]))
    moving = delta > 0.0
    safe = np.where(moving, acc, 1.0)
    discriminant = np.maximum(safe**2 * t_f**2 - 4.0 * safe * delta, 0.0)   # ≥ 0 up to roundoff
    return np.where(moving, t_f / 2.0 - np.sqrt(discriminant) / (2.0 * safe), 0.0)


class LSPB:
    """F44. Symmetric LSPB from θ0 to θf in t_f with blend acceleration magnitudes |θ̈| (n,).

    Blend [0, t_b]: θ0 + ½θ̈t²; linear: velocity θ̈ t_b; blend [t_f − t_b, t_f]: θf − ½θ̈(t_f − t)².
    """

    def __init__(self, theta_0, theta_f, t_f, thetaddot, names=None):
        self.theta_0 = np.atleast_1d(np.asarray(theta_0, dtype=float))
        self.theta_f = np.atleast_1d(np.asarray(theta_f, dtype=float))
        self.duration = float(t_f)
        self.blend_time = lspb_blend_time(self.theta_0, self.theta_f, t_f, thetaddot, names)
        self.acceleration = np.sign(self.theta_f - self.theta_0) * np.abs(thetaddot)
        self.velocity = self.acceleration * self.blend_time        # of the linear segment

    def evaluate(self, times):
        t = np.atleast_1d(np.asarray(times, dtype=float))[:, None]
        a, tb, v, T = self.acceleration, self.blend_time, self.velocity, self.duration
        first = t < tb
        last = t > T - tb
        mid_position = 0.5 * (self.theta_0 + self.theta_f) + v * (t - 0.5 * T)
        position = np.where(first, self.theta_0 + 0.5 * a * t**2,
                            np.where(last, self.theta_f - 0.5 * a * (T - t)**2, mid_position))
        velocity = np.where(first, a * t, np.where(last, a * (T - t), v))
        acceleration = np.where(first, a, np.where(last, -a, 0.0)) * np.ones_like(t)
        return position, velocity * np.ones_like(t), acceleration


def fastest_lspb(theta_0, theta_f, vmax, amax, names=None):
    """F44 within limits: the synchronised LSPB of least duration with |θ̇| ≤ vmax, |θ̈| ≤ amax.

    t_f is the largest per-joint trapezoidal minimum time (|Δ|/v + v/a, or 2√(|Δ|/a) when the
    joint never reaches v); every joint blends at its amax, so the others cruise below vmax.

    >>> lspb = fastest_lspb([0.0, 0.0], [4.0, 1.0], 2.0, 1.0)
    >>> lspb.duration, float(lspb.velocity[0])
    (4.0, 2.0)
    """
    delta = np.asarray(theta_f, dtype=float) - np.asarray(theta_0, dtype=float)
    t_f = float(np.max(rest_to_rest_minimum_time(delta, vmax, amax)))
    if t_f <= 0.0:
        raise ValueError("fastest_lspb: theta_0 equals theta_f; there is no motion to time")
    return LSPB(theta_0, theta_f, t_f, np.broadcast_to(amax, delta.shape), names)


class LSPBVia:
    """F45. Linear segments with parabolic blends through m via points (Craig eq. 7.24–7.32).

    thetas (m, n); segment durations t_d (m−1,) s; blend acceleration magnitudes |θ̈_k| (n,) or
    (m, n). Interior segments: θ̇_jk = (θ_k − θ_j)/t_djk, θ̈_k = SGN(θ̇_kl − θ̇_jk)|θ̈_k|,
    t_k = (θ̇_kl − θ̇_jk)/θ̈_k, t_jk = t_djk − ½t_j − ½t_k. First segment: θ̈_1 = SGN(θ_2 − θ_1)|θ̈_1|,
    t_1 = t_d12 − √(t_d12² − 2(θ_2 − θ_1)/θ̈_1), θ̇_12 = (θ_2 − θ_1)/(t_d12 − ½t_1),
    t_12 = t_d12 − t_1 − ½t_2. Last segment: θ̈_n = SGN(θ_{n−1} − θ_n)|θ̈_n|,
    t_n = t_d(n−1)n − √(t_d(n−1)n² + 2(θ_n − θ_{n−1})/θ̈_n), θ̇_(n−1)n = (θ_n − θ_{n−1})/(t_d(n−1)n − ½t_n),
    t_(n−1)n = t_d(n−1)n − t_n − ½t_{n−1}. The path passes through the first and last points and
    near (not through) the interior ones. With two points it is the LSPB of F44.

    Arrays (0-based): ``velocities`` (m−1, n) θ̇_jk; ``accelerations`` (m, n) θ̈_k;
    ``blend_times`` (m, n) t_k; ``linear_times`` (m−1, n) t_jk; ``via_times`` (m,).
    ``check=True`` raises TrajectoryError('JOINT_LIMIT_VIOLATED') naming the joint and segment
    when an acceleration is too small for a segment or two blends overlap.
    """

    def __init__(self, thetas, durations, thetaddot, names=None, check=True):
        thetas = np.asarray(thetas, dtype=float)
        t_d = np.asarray(durations, dtype=float).reshape(-1)
        m, n = thetas.shape
        if m < 2 or t_d.shape != (m - 1,) or np.any(~(t_d > 0.0)) or not np.all(np.isfinite(t_d)):
            raise ValueError(f"LSPBVia needs m >= 2 via points and m − 1 durations > 0, got {thetas.shape}"
                             f" and {t_d.shape}")
        acc = np.broadcast_to(np.asarray(thetaddot, dtype=float), (m, n))
        if not np.all(acc > 0.0) or not np.all(np.isfinite(acc)):
            raise ValueError("LSPBVia: blend accelerations |θ̈_k| must be finite and > 0")
        self.names = _joint_names(names, n)
        self.thetas, self.durations = thetas, t_d
        self.via_times = np.concatenate(([0.0], np.cumsum(t_d)))
        self.duration = float(self.via_times[-1])
        self.minimum_end_accelerations = np.zeros((2, n))
        delta = np.diff(thetas, axis=0)
        self.velocities = delta / t_d[:, None]
        self.accelerations = np.zeros((m, n))
        self.blend_times = np.zeros((m, n))
        if m == 2:
            tb = lspb_blend_time(thetas[0], thetas[1], t_d[0], acc[0], self.names)
            self.accelerations[0] = np.sign(delta[0]) * acc[0]
            self.accelerations[1] = -self.accelerations[0]
            self.blend_times[:] = tb
            self.velocities[0] = self.accelerations[0] * tb
            self.linear_times = t_d[None, :] - 2.0 * tb[None, :]
            self._build_pieces()
            return
        # first segment (eq. 7.27–7.29): the blend starts at rest at θ_1
        self.accelerations[0] = np.sign(delta[0]) * acc[0]
        self.blend_times[0], self.velocities[0] = self._end_blend(delta[0], t_d[0], acc[0], 0, check)
        # last segment (eq. 7.30–7.32): the blend ends at rest at θ_n
        self.accelerations[-1] = -np.sign(delta[-1]) * acc[-1]
        self.blend_times[-1], self.velocities[-1] = self._end_blend(delta[-1], t_d[-1], acc[-1], m - 2, check)
        # interior blends (eq. 7.24–7.26)
        change = np.diff(self.velocities, axis=0)                   # θ̇_kl − θ̇_jk, (m−2, n)
        self.accelerations[1:-1] = np.sign(change) * acc[1:-1]
        safe = np.where(change != 0.0, self.accelerations[1:-1], 1.0)
        self.blend_times[1:-1] = np.where(change != 0.0, change / safe, 0.0)
        half = 0.5 * self.blend_times
        self.linear_times = t_d[:, None] - half[:-1] - half[1:]
        self.linear_times[0] -= half[0]                              # t_12 = t_d12 − t_1 − ½t_2
        self.linear_times[-1] -= half[-1]
        if check:
            self._check_overlap()
        self._build_pieces()

    def _end_blend(self, delta, t_d, acc, segment, check):
        """t_1 and θ̇_12 of eq. 7.28–7.29 (or t_n and θ̇_(n−1)n of eq. 7.31–7.32)."""
        moving = delta != 0.0
        safe = np.where(acc > 0.0, acc, np.inf)
        discriminant = t_d**2 - 2.0 * np.abs(delta) / safe
        minimum = 2.0 * np.abs(delta) / t_d**2
        index = 0 if segment == 0 else 1
        self.minimum_end_accelerations[index] = minimum
        # acc below 2|Δθ|/t_d² leaves no real root; the relative margin, as in F44, accepts the
        # roundoff of a t_d computed as √(2|Δθ|/θ̈) (fastest_lspb_via's short end segments)
        bad = moving & (acc < minimum * (1.0 - 1e-12))
        if check and np.any(bad):
            j = int(np.flatnonzero(bad)[0])
            raise TrajectoryError(
                "JOINT_LIMIT_VIOLATED",
                f"LSPB via points, {self.names[j]}: blend acceleration {acc[j]:.6g} at via point "
                f"{0 if segment == 0 else segment + 1} is below the minimum 2|Δθ|/t_d² = {minimum[j]:.6g} "
                f"for segment {segment} (t_d = {t_d:.6g} s)",
                joint=self.names[j], joint_index=j, segment=segment, minimum=float(minimum[j]))
        blend = np.where(moving, t_d - np.sqrt(np.maximum(discriminant, 0.0)), 0.0)
        velocity = np.where(moving, delta / (t_d - 0.5 * blend), 0.0)
        return blend, velocity

    def _check_overlap(self, tolerance=1e-12):
        bad = self.linear_times < -tolerance * self.durations[:, None]
        if np.any(bad):
            k, j = (int(x[0]) for x in np.nonzero(bad))
            raise TrajectoryError(
                "JOINT_LIMIT_VIOLATED",
                f"LSPB via points, {self.names[j]}: the blends at via points {k} and {k + 1} overlap "
                f"(linear time t_jk = {self.linear_times[k, j]:.6g} s < 0); raise the blend acceleration "
                f"or lengthen segment {k} (t_d = {self.durations[k]:.6g} s)",
                joint=self.names[j], joint_index=j, segment=k, value=float(self.linear_times[k, j]))

    def _build_pieces(self):
        """Alternating blend / linear pieces per joint, integrated from rest at θ_1."""
        m, n = self.thetas.shape
        lengths = np.zeros((2 * m - 1, n))
        lengths[0::2] = self.blend_times
        lengths[1::2] = np.maximum(self.linear_times, 0.0)
        accel = np.zeros((2 * m - 1, n))
        accel[0::2] = self.accelerations
        starts = np.vstack((np.zeros(n), np.cumsum(lengths, axis=0)))
        v0 = np.zeros((2 * m, n))
        p0 = np.zeros((2 * m, n))
        p0[0] = self.thetas[0]
        # linear pieces move at the textbook's θ̇_jk; blends change the velocity by θ̈_k t_k
        for i in range(2 * m - 1):
            v_start = v0[i] if i % 2 == 0 else self.velocities[i // 2]
            v0[i] = v_start
            p0[i + 1] = p0[i] + v_start * lengths[i] + 0.5 * accel[i] * lengths[i]**2
            v0[i + 1] = v_start + accel[i] * lengths[i]
        self._starts, self._p0, self._v0, self._accel = starts, p0[:-1], v0[:-1], accel

    def evaluate(self, times):
        t = np.atleast_1d(np.asarray(times, dtype=float))
        n = self.thetas.shape[1]
        P, V, A = (np.empty((t.size, n)) for _ in range(3))
        for j in range(n):
            piece = np.searchsorted(self._starts[:, j], t, side="right") - 1
            piece = np.clip(piece, 0, self._accel.shape[0] - 1)
            tau = t - self._starts[piece, j]
            a = self._accel[piece, j]
            P[:, j] = self._p0[piece, j] + self._v0[piece, j] * tau + 0.5 * a * tau**2
            V[:, j] = self._v0[piece, j] + a * tau
            A[:, j] = a
        return P, V, A


def fastest_lspb_via(thetas, vmax, amax, names=None, max_iterations=500):
    """F45 within limits: segment durations (near) least with |θ̇_jk| ≤ vmax and blends at amax.

    Start from per-segment lower bounds (interior |Δθ|/v; end segments |Δθ|/v + v/(2a), which
    keeps the end-blend velocity θ̇_12 = 2Δθ/(t_d + √(t_d² − 2Δθ/θ̈)) ≤ v, or √(2|Δθ|/a), the
    least t_d with a real root, when |Δθ| < v²/(2a)), then lengthen each segment whose blends
    overlap by its deficit until none do. Near-fastest: the overlap repair is greedy.
    """
    thetas = np.asarray(thetas, dtype=float)
    vmax = np.broadcast_to(np.asarray(vmax, float), thetas.shape[1:])
    amax = np.broadcast_to(np.asarray(amax, float), thetas.shape[1:])
    if thetas.shape[0] == 2:
        lspb = fastest_lspb(thetas[0], thetas[1], vmax, amax, names)
        return LSPBVia(thetas, [lspb.duration], amax, names)
    delta = np.abs(np.diff(thetas, axis=0))
    t_d = np.max(delta / vmax, axis=1)
    end = delta[[0, -1]]
    ends = np.where(end >= vmax**2 / (2.0 * amax), end / vmax + vmax / (2.0 * amax),
                    np.sqrt(2.0 * end / amax))
    t_d[[0, -1]] = np.maximum(t_d[[0, -1]], np.max(ends, axis=1))
    if np.any(t_d <= 0.0):
        k = int(np.flatnonzero(t_d <= 0.0)[0])
        raise ValueError(f"fastest_lspb_via: via points {k} and {k + 1} are equal; remove the duplicate")
    for _ in range(max_iterations):
        via = LSPBVia(thetas, t_d, amax, names, check=False)
        deficit = np.max(-via.linear_times, axis=1)
        if np.all(deficit <= 1e-12 * t_d):
            return LSPBVia(thetas, t_d, amax, names)
        t_d = t_d + np.where(deficit > 0.0, deficit + 1e-9 * t_d, 0.0)
    raise TrajectoryError("PLANNING_FAILED", f"fastest_lspb_via: blends still overlap after "
                          f"{max_iterations} iterations")
