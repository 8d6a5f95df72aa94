"""Executing a joint trajectory goal as ros2_controllers' joint_trajectory_controller does (pure).

Three pieces, each usable without a controller (the node is a thin adapter around them):
- :func:`validate_goal` checks a goal once, when it arrives (outside the control loop), and
  resolves it into a :class:`ResolvedGoal`: points in the model's joint order, the tolerances of
  every joint in one record, a result code of control_msgs/action/FollowJointTrajectory when it
  is refused;
- :class:`ActiveTrajectory` samples the reference in the loop. It starts from the reference the
  loop is following when the goal takes over (no jump: a new goal replaces a running one from
  where its reference is) and interpolates as the JTC does: linear between points that carry
  positions only, cubic with velocities, quintic with velocities and accelerations;
- :func:`check_tolerances` gives the outcome of a cycle: still running, path tolerance violated,
  goal reached, goal tolerance violated after goal_time_tolerance.
Times are in seconds of the loop's time base (the /joint_states stamps).
"""
from dataclasses import dataclass

import numpy as np

# control_msgs/action/FollowJointTrajectory result codes.
SUCCESSFUL, INVALID_GOAL, INVALID_JOINTS, OLD_HEADER_TIMESTAMP = 0, -1, -2, -3
PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED = -4, -5
RUNNING = 1     # not a result: the goal goes on
FLOAT_EPSILON = float(np.finfo(np.float32).eps)   # the JTC's test of "zero velocity at the end"


@dataclass
class Tolerances:
    """Per joint, in the model's order; inf = not checked. rad | m, rad/s | m/s, rad/s² | m/s²."""
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @classmethod
    def uniform(cls, n, position=np.inf, velocity=np.inf, acceleration=np.inf):
        def value(v):
            return np.full(n, np.inf if v <= 0.0 else float(v))
        return cls(value(position), value(velocity), value(acceleration))


@dataclass
class TrajectoryGoal:
    """A goal as plain arrays: what the node reads from the message."""
    joint_names: list
    times: np.ndarray                 # time_from_start of each point, s
    positions: list                   # per point, a sequence in joint_names order
    velocities: list
    accelerations: list
    start_time: float = 0.0           # header.stamp in s; 0 = start now
    path_tolerance: tuple = ()        # (name, position, velocity, acceleration) per entry
    goal_tolerance: tuple = ()
    goal_time_tolerance: float = 0.0  # s; 0 = the default
    multi_dof_points: int = 0


@dataclass
class ResolvedGoal:
    times: np.ndarray                 # (N,) s from the start
    positions: np.ndarray             # (N, n) model order
    velocities: np.ndarray | None
    accelerations: np.ndarray | None
    start_time: float | None          # None = when the loop takes the goal over
    path: Tolerances
    goal: Tolerances
    goal_time_tolerance: float


class GoalRejected(ValueError):
    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _field(points, names, what):
    """(N, n) array of a per-point field, or None when every point leaves it empty."""
    n = len(names)
    sizes = {len(p) for p in points}
    if sizes == {0}:
        return None
    if sizes != {n}:
        raise GoalRejected(INVALID_GOAL, f"every point needs {n} {what} (one per joint name) or none; "
                                         f"got sizes {sorted(sizes)}")
    values = np.array(points, dtype=float)
    if not np.isfinite(values).all():
        k, j = np.argwhere(~np.isfinite(values))[0]
        raise GoalRejected(INVALID_GOAL, f"point {k}: {what} of {names[j]} is not finite")
    return values


def _tolerances(model, entries, defaults, what):
    """The JTC rule: > 0 sets a joint's tolerance, 0 keeps the default, < 0 means none."""
    result = Tolerances(defaults.position.copy(), defaults.velocity.copy(), defaults.acceleration.copy())
    index = {name: i for i, name in enumerate(model.joint_names)}
    for name, *values in entries:
        if name not in index:
            raise GoalRejected(INVALID_GOAL, f"{what}: unknown joint {name!r}")
        for field, value in zip(("position", "velocity", "acceleration"), values, strict=True):
            if not np.isfinite(value):
                raise GoalRejected(INVALID_GOAL, f"{what}: {field} of {name!r} is not finite")
            if value != 0.0:
                getattr(result, field)[index[name]] = value if value > 0.0 else np.inf
    return result


def validate_goal(model, goal, now, default_path, default_goal, default_goal_time):
    """A ResolvedGoal, or GoalRejected(code, message) naming the field at fault."""
    names = list(goal.joint_names)
    if goal.multi_dof_points:
        raise GoalRejected(INVALID_GOAL, "multi_dof_trajectory is not supported by this controller")
    if len(goal.times) == 0:
        raise GoalRejected(INVALID_GOAL, "the trajectory has no points")
    if len(set(names)) != len(names):
        raise GoalRejected(INVALID_JOINTS, f"joint_names has duplicates: {names}")
    unknown = [name for name in names if name not in model.joint_names]
    missing = [name for name in model.joint_names if name not in names]
    if unknown or missing:
        raise GoalRejected(INVALID_JOINTS, "joint_names must be the controller's joints "
                           f"({', '.join(model.joint_names)}); unknown: {unknown or 'none'}, "
                           f"missing: {missing or 'none'}")
    order = [names.index(name) for name in model.joint_names]
    times = np.asarray(goal.times, dtype=float)
    if not np.isfinite(times).all() or times[0] < 0.0 or np.any(np.diff(times) <= 0.0):
        raise GoalRejected(INVALID_GOAL, f"time_from_start must be >= 0 and strictly increasing, got "
                                         f"{times.tolist()}")
    positions = _field(goal.positions, names, "positions")
    if positions is None:
        raise GoalRejected(INVALID_GOAL, "every point needs positions")
    velocities = _field(goal.velocities, names, "velocities")
    accelerations = _field(goal.accelerations, names, "accelerations")
    positions = positions[:, order]
    velocities = None if velocities is None else velocities[:, order]
    accelerations = None if accelerations is None else accelerations[:, order]
    outside = (positions < model.lower) | (positions > model.upper)
    if outside.any():
        k, j = np.argwhere(outside)[0]
        raise GoalRejected(INVALID_GOAL, f"point {k}: joint {model.joint_names[j]} = {positions[k, j]:.6g} "
                           f"is outside its limits [{model.lower[j]:.6g}, {model.upper[j]:.6g}]")
    if velocities is not None and np.any(np.abs(velocities[-1]) > FLOAT_EPSILON):
        raise GoalRejected(INVALID_GOAL, "the last point's velocities must be zero (the arm must come "
                                         "to rest at the end)")
    if goal.start_time != 0.0 and goal.start_time + times[-1] < now:
        raise GoalRejected(OLD_HEADER_TIMESTAMP, f"the trajectory starts at {goal.start_time:.6f} s and "
                           f"ends at {goal.start_time + times[-1]:.6f} s, before now ({now:.6f} s)")
    if not np.isfinite(goal.goal_time_tolerance) or goal.goal_time_tolerance < 0.0:
        raise GoalRejected(INVALID_GOAL,
                           f"goal_time_tolerance must be >= 0 s, got {goal.goal_time_tolerance}")
    return ResolvedGoal(
        times, positions, velocities, accelerations, goal.start_time or None,
        _tolerances(model, goal.path_tolerance, default_path, "path_tolerance"),
        _tolerances(model, goal.goal_tolerance, default_goal, "goal_tolerance"),
        goal.goal_time_tolerance or default_goal_time)


def segment_coefficients(T, p0, v0, a0, p1, v1, a1, degree):
    """(6, n) coefficients c_k of p(τ) = Σ c_k τᵏ on [0, T] matching the end states: degree 1
    (positions), 3 (and velocities) or 5 (and accelerations), as the JTC interpolates."""
    c = np.zeros((6, len(p0)))
    if degree == 1:
        c[0], c[1] = p0, (p1 - p0) / T
        return c
    if degree == 3:
        c[0], c[1] = p0, v0
        c[2] = (3.0 * (p1 - p0) - (2.0 * v0 + v1) * T) / T**2
        c[3] = (-2.0 * (p1 - p0) + (v0 + v1) * T) / T**3
        return c
    h = p1 - p0
    c[0], c[1], c[2] = p0, v0, 0.5 * a0
    c[3] = (20.0 * h - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T**2) / (2.0 * T**3)
    c[4] = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T**2) / (2.0 * T**4)
    c[5] = (12.0 * h - 6.0 * (v1 + v0) * T - (a0 - a1) * T**2) / (2.0 * T**5)
    return c


class ActiveTrajectory:
    """The reference of one goal, from the state (q, q̇, q̈) the loop followed at ``start``."""

    def __init__(self, goal, start, q, qd, qdd):
        self.goal = goal
        self.start = start
        n = len(q)
        zero = np.zeros((len(goal.times), n))
        V = goal.velocities if goal.velocities is not None else zero
        A = goal.accelerations if goal.accelerations is not None else zero
        self.degree = 5 if goal.accelerations is not None else 3 if goal.velocities is not None else 1
        times, positions = list(goal.times), goal.positions
        if len(times) > 1 and times[0] == 0.0:
            # A first point at t = 0 is the state the planner started from (MoveIt's start
            # state), already behind a moving arm: start from the reference being followed
            # instead, so the reference never jumps.
            times, positions, V, A = times[1:], positions[1:], V[1:], A[1:]
        knots = [0.0] + times
        P = np.vstack([q, positions])
        V = np.vstack([qd, V])
        A = np.vstack([qdd, A])
        keep = np.diff(knots) > 0.0          # a single point at t = 0: a step to it
        self.knots = start + np.array(knots)
        self.coefficients = [segment_coefficients(knots[k + 1] - knots[k], P[k], V[k], A[k],
                                                  P[k + 1], V[k + 1], A[k + 1], self.degree)
                             if keep[k] else None for k in range(len(keep))]
        self.hold_start = (np.asarray(q, float).copy(), np.zeros(n), np.zeros(n))
        self.hold_end = (goal.positions[-1].copy(), np.zeros(n), np.zeros(n))
        self.end = float(self.knots[-1])

    def sample(self, t):
        """(q_d, q̇_d, q̈_d) at time t: the start state before the start, the last point after."""
        if t < self.start:
            return self.hold_start
        if t >= self.end:
            return self.hold_end
        k = int(np.searchsorted(self.knots, t, side="right")) - 1
        c = self.coefficients[k]
        tau = t - self.knots[k]
        p = ((((c[5] * tau + c[4]) * tau + c[3]) * tau + c[2]) * tau + c[1]) * tau + c[0]
        v = (((5.0 * c[5] * tau + 4.0 * c[4]) * tau + 3.0 * c[3]) * tau + 2.0 * c[2]) * tau + c[1]
        a = ((20.0 * c[5] * tau + 12.0 * c[4]) * tau + 6.0 * c[3]) * tau + 2.0 * c[2]
        return p, v, a


def _violation(error, tolerance, names, what):
    bad = np.abs(error) > tolerance
    if not bad.any():
        return None
    j = int(np.flatnonzero(bad)[0])
    return f"{what} of {names[j]} is {error[j]:.6g}, beyond its tolerance {tolerance[j]:.6g}"


def check_tolerances(trajectory, t, desired, q, qd, names):
    """(RUNNING | SUCCESSFUL | PATH_TOLERANCE_VIOLATED | GOAL_TOLERANCE_VIOLATED, message)."""
    goal = trajectory.goal
    if t < trajectory.end:
        if t < trajectory.start:
            return RUNNING, ""
        for error, tol, what in ((desired[0] - q, goal.path.position, "position error"),
                                 (desired[1] - qd, goal.path.velocity, "velocity error")):
            message = _violation(error, tol, names, what)
            if message:
                return PATH_TOLERANCE_VIOLATED, f"path tolerance violated: {message}"
        return RUNNING, ""
    final = trajectory.hold_end[0]
    message = (_violation(final - q, goal.goal.position, names, "final position error")
               or _violation(qd, goal.goal.velocity, names, "final velocity"))
    if message is None:
        return SUCCESSFUL, "goal reached within tolerance"
    if t > trajectory.end + goal.goal_time_tolerance:
        return GOAL_TOLERANCE_VIOLATED, (f"goal tolerance violated {goal.goal_time_tolerance:g} s "
                                         f"after the end: {message}")
    return RUNNING, ""
