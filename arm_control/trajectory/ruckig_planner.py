"""Time-optimal, jerk-limited, synchronised multi-joint trajectories with Ruckig (the default
planner), offline from a state to a target and online re-planning from the current state.

Ruckig (Berscheid & Kröger 2021) computes the time-optimal third-order profile for every joint
and synchronises them to the slowest. Its Python module is used as is:
``Ruckig(dofs).calculate(InputParameter, Trajectory)`` offline, ``Ruckig(dofs, dt).update`` in a
control loop. The community build plans one target at a time (intermediate waypoints need its
cloud service), so a path through waypoints here is a chain of segments, each ending at a
waypoint with a velocity chosen by Craig's via-point heuristic (F43) and zero acceleration.
"""
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, RuckigError, Trajectory

from arm_control.trajectory.records import JointState, TrajectoryError
from arm_control.trajectory.sampling import ConcatenatedTrajectory
from arm_control.trajectory.via_points import via_velocities_continuous_acceleration

_ERROR_CODES = {
    Result.ErrorInvalidInput: "INVALID_REQUEST",
    Result.ErrorPositionalLimits: "JOINT_LIMIT_VIOLATED",
    Result.ErrorExecutionTimeCalculation: "PLANNING_FAILED",
    Result.ErrorSynchronizationCalculation: "PLANNING_FAILED",
    Result.Error: "PLANNING_FAILED",
}


@dataclass(frozen=True)
class RuckigInput:
    """The input record, with Ruckig's field names (current_*, target_*, max_*).

    Arrays of n entries; missing velocities and accelerations are zero; ``max_jerk`` may be
    infinite (acceleration-limited profiles); ``minimum_duration`` (s) stretches the profile.
    """

    current_position: np.ndarray
    target_position: np.ndarray
    max_velocity: np.ndarray
    max_acceleration: np.ndarray
    max_jerk: np.ndarray
    current_velocity: np.ndarray = None
    current_acceleration: np.ndarray = None
    target_velocity: np.ndarray = None
    target_acceleration: np.ndarray = None
    minimum_duration: float = None
    names: tuple = ()
    min_position: np.ndarray = None
    max_position: np.ndarray = None

    def validate(self):
        """Raise TrajectoryError('INVALID_REQUEST') naming the field and joint that is unusable."""
        n = np.asarray(self.current_position).size
        names = self.names or tuple(f"joint {i}" for i in range(n))
        for field in ("current_position", "target_position", "max_velocity", "max_acceleration", "max_jerk",
                      "current_velocity", "current_acceleration", "target_velocity", "target_acceleration"):
            value = getattr(self, field)
            if value is None:
                continue
            value = np.asarray(value, dtype=float).reshape(-1)
            if value.size != n:
                raise TrajectoryError("INVALID_REQUEST", f"{field} must have {n} entries, got {value.size}",
                                      field=field)
            finite_required = field != "max_jerk"
            bad = ~np.isfinite(value) if finite_required else np.isnan(value)
            if field.startswith("max_"):
                bad |= ~(value > 0.0)
            if np.any(bad):
                j = int(np.flatnonzero(bad)[0])
                problem = "limits must be > 0" if field.startswith("max_") else "must be finite"
                raise TrajectoryError("INVALID_REQUEST", f"{field} of {names[j]} is {value[j]}; {problem}",
                                      field=field, joint=names[j])
        for field in ("min_position", "max_position"):
            value = getattr(self, field)
            if value is not None and (np.size(value) != n or np.any(np.isnan(np.asarray(value, float)))):
                raise TrajectoryError("INVALID_REQUEST", f"{field} must hold {n} numbers, got {value}",
                                      field=field)
        if self.minimum_duration is not None and not (self.minimum_duration >= 0.0):
            raise TrajectoryError("INVALID_REQUEST", "minimum_duration must be >= 0 s, got "
                                  f"{self.minimum_duration}", field="minimum_duration")

    def to_ruckig(self):
        n = np.asarray(self.current_position).size
        inp = InputParameter(n)
        zeros = [0.0] * n
        for field in ("current_position", "target_position", "max_velocity", "max_acceleration", "max_jerk",
                      "current_velocity", "current_acceleration", "target_velocity", "target_acceleration"):
            value = getattr(self, field)
            setattr(inp, field, zeros if value is None else [float(x) for x in np.reshape(value, -1)])
        if self.minimum_duration:
            inp.minimum_duration = float(self.minimum_duration)
        for field in ("min_position", "max_position"):       # Ruckig then reports an overshoot
            value = getattr(self, field)
            if value is not None:
                setattr(inp, field, [float(x) for x in np.reshape(value, -1)])
        return inp


class RuckigTrajectory:
    """A calculated Ruckig trajectory: ``duration``, ``evaluate(times)``, and the per-joint
    ``independent_min_durations`` (which joint sets the synchronised duration)."""

    def __init__(self, trajectory, result, names=()):
        self.trajectory = trajectory
        self.result = result
        self.duration = float(trajectory.duration)
        self.independent_min_durations = np.array(trajectory.independent_min_durations)
        self.n = trajectory.degrees_of_freedom
        self.names = tuple(names) or tuple(f"joint {i}" for i in range(self.n))

    @property
    def limiting_joint(self):
        return self.names[int(np.argmax(self.independent_min_durations))]

    def evaluate(self, times):
        times = np.atleast_1d(np.asarray(times, dtype=float))
        out = np.empty((3, times.size, self.n))
        at_time = self.trajectory.at_time
        for k, t in enumerate(times):
            out[:, k, :] = at_time(float(t))
        return out[0], out[1], out[2]

    def state_at(self, t):
        p, v, a = self.trajectory.at_time(float(t))
        return JointState(p, v, a)


def plan_ruckig(inp):
    """Offline time-optimal trajectory for a :class:`RuckigInput` (validated first).

    >>> inp = RuckigInput([0.0], [1.0], [1.0], [2.0], [np.inf])
    >>> plan_ruckig(inp).duration      # trapezoid: 1/1 + 1/2
    1.5
    """
    inp.validate()
    n = np.asarray(inp.current_position).size
    trajectory = Trajectory(n)
    try:
        result = Ruckig(n).calculate(inp.to_ruckig(), trajectory)
    except RuckigError as error:
        message = f"ruckig rejected the input: {str(error).strip()}"
        raise TrajectoryError("INVALID_REQUEST", message) from error
    if result not in (Result.Working, Result.Finished):
        raise TrajectoryError(_ERROR_CODES.get(result, "PLANNING_FAILED"), f"ruckig failed: {result.name}")
    return RuckigTrajectory(trajectory, result, inp.names)


def ruckig_input(start, target, limits, minimum_duration=None):
    """A :class:`RuckigInput` from two :class:`JointState` and a :class:`JointLimits` record."""
    start = start if isinstance(start, JointState) else JointState(start)
    target = target if isinstance(target, JointState) else JointState(target)
    return RuckigInput(start.position, target.position, limits.velocity, limits.acceleration, limits.jerk,
                       start.velocity, start.acceleration, target.velocity, target.acceleration,
                       minimum_duration, limits.names)


def via_velocities(points, durations, velocity_limits, start_velocity=None):
    """Craig's via-point velocity heuristic (F43) for the Ruckig chain: at each interior point,
    per joint, zero where the slope Δθ/h changes sign (or is zero), else the average of the two
    adjacent slopes, clipped to the velocity limit. Returns (m+1, n): the start velocity, the
    interior ones, and zero at the goal (rest).

    >>> via_velocities(np.array([[0.0], [1.0], [3.0], [2.0]]), [1.0, 1.0, 1.0], [1.5]).ravel().tolist()
    [0.0, 1.5, 0.0, 0.0]
    """
    points = np.asarray(points, dtype=float)
    slopes = np.diff(points, axis=0) / np.asarray(durations, dtype=float)[:, None]
    velocities = np.zeros_like(points)
    if start_velocity is not None:
        velocities[0] = start_velocity
    same_sign = slopes[:-1] * slopes[1:] > 0.0
    average = 0.5 * (slopes[:-1] + slopes[1:])
    limit = np.asarray(velocity_limits, dtype=float)
    velocities[1:-1] = np.where(same_sign, np.clip(average, -limit, limit), 0.0)
    return velocities


def _segment(start, target_position, target_velocity, limits, minimum_duration=None):
    """One Ruckig segment (position limits on, so an overshoot is an error), or None if Ruckig
    finds no profile."""
    inp = ruckig_input(start, JointState(target_position, target_velocity), limits, minimum_duration)
    inp = RuckigInput(**{**inp.__dict__, "min_position": limits.lower, "max_position": limits.upper})
    try:
        return plan_ruckig(inp)
    except TrajectoryError:
        return None


def _chain(start, points, velocities, limits, minimum_durations=None):
    """Ruckig segments from ``start`` through ``points[1:]`` arriving with ``velocities[1:]`` and
    zero acceleration; a target via velocity that makes its segment infeasible is halved (down
    to zero). Returns (segments, velocities used), or None if a segment fails even at zero."""
    velocities = np.array(velocities, dtype=float)
    state, segments = start, []
    for k in range(1, points.shape[0]):
        minimum = None if minimum_durations is None else minimum_durations[k - 1]
        segment = None
        for halving in range(12):
            target = velocities[k] * 0.5 ** halving if halving < 11 else np.zeros_like(velocities[k])
            segment = _segment(state, points[k], target, limits, minimum)
            if segment is not None:
                velocities[k] = target
                break
        if segment is None:
            return None
        segments.append(segment)
        state = JointState(points[k], velocities[k])
    return segments, velocities


def _too_short_error(duration, minimum, segments):
    worst = max(segments, key=lambda s: s.duration)
    return TrajectoryError(
        "JOINT_LIMIT_VIOLATED",
        f"duration {duration:.6g} s is shorter than the fastest within the velocity, acceleration "
        f"and jerk limits, {minimum:.6g} s (limited by {worst.limiting_joint})",
        value=float(duration), minimum=float(minimum), joint=worst.limiting_joint)


#: scale factors on the heuristic via velocities tried for the fastest chain (0 = stop at each)
VIA_VELOCITY_SCALES = (1.5, 1.0, 0.5)
#: factors tried on one via velocity at a time, then on one joint's, to shorten the chain further
LOCAL_FACTORS = (1.5, 0.5, 0.0)


def _improve(start, points, segments, velocities, limits, sweeps=1):
    """Coordinate descent on the via velocities: change one waypoint's velocity (all joints, then
    one joint at a time) by :data:`LOCAL_FACTORS`, re-plan the two segments it joins, keep it if
    their time drops. Each accepted step shortens the chain, so the result is never slower."""
    segments, velocities = list(segments), velocities.copy()
    n = velocities.shape[1]
    for _ in range(sweeps):
        improved = False
        for k in range(1, points.shape[0] - 1):
            before = start if k == 1 else JointState(points[k - 1], velocities[k - 1])
            for mask in [np.ones(n, bool)] + [np.arange(n) == j for j in range(n)]:
                for factor in LOCAL_FACTORS:
                    trial = velocities[k].copy()
                    trial[mask] = np.clip(trial[mask] * factor, -limits.velocity[mask], limits.velocity[mask])
                    if np.array_equal(trial, velocities[k]):
                        continue
                    first = _segment(before, points[k], trial, limits)
                    second = first and _segment(JointState(points[k], trial), points[k + 1],
                                                velocities[k + 1], limits)
                    if second and first.duration + second.duration < (
                            segments[k - 1].duration + segments[k].duration) * (1.0 - 1e-12):
                        segments[k - 1], segments[k], velocities[k] = first, second, trial
                        improved = True
        if not improved:
            break
    return segments, velocities


def plan_ruckig_waypoints(start, waypoints, limits, duration=0.0):
    """Ruckig through waypoints (m, n) without stopping at the interior ones, at rest at the
    last; total ``duration`` (0 = fastest).

    Each interior waypoint gets a velocity from Craig's heuristic (F43, :func:`via_velocities`)
    on the rest-to-rest segment times; each segment is Ruckig's time-optimal, time-synchronised
    profile from (θ_k, θ̇_k, 0) to (θ_k+1, θ̇_k+1, 0). The heuristic velocities are tried scaled
    by :data:`VIA_VELOCITY_SCALES`, as are the velocities of the continuous-acceleration cubic spline
    on the same times (clipped to the limits), then improved by coordinate descent (:func:`_improve`);
    the fastest chain is kept, the stop-at-every-waypoint chain included, so never slower than
    stopping. A requested duration stretches the
    fastest chain: segment times scaled by c = duration / fastest and via velocities by 1/c (the
    time-scaled path, so within the limits). A duration shorter than the fastest raises
    TrajectoryError('JOINT_LIMIT_VIOLATED') naming the limiting joint.
    """
    start = start if isinstance(start, JointState) else JointState(start)
    waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
    points = np.vstack((start.position, waypoints))
    states = [start] + [JointState(w) for w in waypoints]
    stopping = [plan_ruckig(ruckig_input(a, b, limits)) for a, b in zip(states[:-1], states[1:], strict=True)]
    best, best_velocities = stopping, np.vstack((start.velocity, np.zeros_like(waypoints)))
    if points.shape[0] > 2:
        heuristic = via_velocities(points, [max(s.duration, 1e-12) for s in stopping], limits.velocity,
                                   start.velocity)
        times = np.concatenate(([0.0], np.cumsum([max(s.duration, 1e-12) for s in stopping])))
        spline = np.clip(via_velocities_continuous_acceleration(points, times, start.velocity, 0.0),
                         -limits.velocity, limits.velocity)      # F43's continuous-acceleration variant
        spline[0] = start.velocity
        for base, scale in [(heuristic, c) for c in VIA_VELOCITY_SCALES] + [(spline, 1.0), (spline, 0.5)]:
            velocities = base.copy()
            velocities[1:] *= scale
            chained = _chain(start, points, velocities, limits)
            if chained is not None and sum(s.duration for s in chained[0]) < sum(s.duration for s in best):
                best, best_velocities = chained
        best, best_velocities = _improve(start, points, best, best_velocities, limits)
    minimum = sum(s.duration for s in best)
    if not (duration and duration > 0.0):
        return ConcatenatedTrajectory(best)
    if duration < minimum * (1.0 - 1e-9):
        raise _too_short_error(duration, minimum, best)
    if duration <= minimum:       # within the 1e-9 allowance: Ruckig has no faster chain to stretch
        return ConcatenatedTrajectory(best)
    c = duration / minimum
    shares = np.array([s.duration for s in best]) * c
    shares[-1] = duration - np.sum(shares[:-1])
    velocities = best_velocities.copy()
    velocities[1:] /= c
    chained = _chain(start, points, velocities, limits, shares)
    if chained is not None and abs(sum(s.duration for s in chained[0]) - duration) <= 1e-12 * duration:
        return ConcatenatedTrajectory(chained[0])
    # the stretched chain missed the duration: stop at every waypoint, if that is fast enough
    rest_minimum = sum(s.duration for s in stopping)
    if duration < rest_minimum * (1.0 - 1e-9):
        raise TrajectoryError("PLANNING_FAILED", f"ruckig found no chain through the waypoints lasting "
                              f"{duration:.6g} s (the fastest takes {minimum:.6g} s)", value=float(duration))
    shares = np.array([s.duration for s in stopping]) * (duration / rest_minimum)
    shares[-1] = duration - np.sum(shares[:-1])
    return ConcatenatedTrajectory([plan_ruckig(ruckig_input(a, b, limits, h))
                                   for a, b, h in zip(states[:-1], states[1:], shares, strict=True)])


def replan_from(trajectory, time, target, limits, minimum_duration=None):
    """Online re-plan: a new time-optimal trajectory from the state of ``trajectory`` at ``time``
    (position, velocity and acceleration, so the switch is smooth) to ``target``."""
    p, v, a = trajectory.evaluate([float(time)])
    return plan_ruckig(ruckig_input(JointState(p[0], v[0], a[0]), target, limits, minimum_duration))


class OnlineRuckig:
    """Ruckig in a control loop: ``step(current, target)`` → (Result, next JointState).

    Ruckig's habit: a Result value instead of exceptions inside the loop; re-plans whenever the
    target changes, from the state it last output (or from ``current`` on the first step).
    """

    def __init__(self, limits, delta_time):
        if not delta_time > 0.0:
            raise ValueError(f"delta_time must be > 0 s, got {delta_time}")
        self.limits = limits
        self.generator = Ruckig(limits.n, float(delta_time))
        self.output = OutputParameter(limits.n)
        self.input = None

    def step(self, current, target):
        target = target if isinstance(target, JointState) else JointState(target)
        if self.input is None:
            self.input = ruckig_input(current, target, self.limits).to_ruckig()
        else:
            self.input.target_position = list(target.position)
            self.input.target_velocity = list(target.velocity)
            self.input.target_acceleration = list(target.acceleration)
        try:
            result = self.generator.update(self.input, self.output)
        except RuckigError:
            return Result.ErrorInvalidInput, None
        if result in (Result.Working, Result.Finished):
            self.output.pass_to_input(self.input)
        state = JointState(self.output.new_position, self.output.new_velocity, self.output.new_acceleration)
        return result, state
