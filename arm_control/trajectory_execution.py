"""Executing a joint trajectory goal as ros2_controllers' joint_trajectory_controller does (pure).

Three pieces, each usable without a controller (the node is a thin adapter around them):
- :func:`validate_goal` (arm_control/goal_validation.py) checks a goal once, in the action
  server's goal callback, as the JTC does, and resolves it into a :class:`ResolvedGoal`: points
  in the model's joint order, the tolerances of every joint in one record;
- :class:`ActiveTrajectory` samples the reference in the loop. It starts from the reference the
  loop is following when the goal takes over (no jump: a new goal replaces a running one from
  where its reference is) and interpolates as the JTC does: linear between points that carry
  positions only, cubic with velocities, quintic with velocities and accelerations;
- :func:`check_tolerances` gives the outcome of a cycle: still running, path tolerance violated,
  goal reached, goal tolerance violated after goal_time_tolerance (inf: never, JTC's 0).
Times are in seconds of the loop's time base (the /joint_states stamps).
"""
import numpy as np

# The goal's records and its checks live in goal_validation; the loop and the node import them
# from here too.
from arm_control.goal_validation import (
    FLOAT_EPSILON,
    GOAL_TOLERANCE_VIOLATED,
    INVALID_GOAL,
    INVALID_JOINTS,
    OLD_HEADER_TIMESTAMP,
    PATH_TOLERANCE_VIOLATED,
    SUCCESSFUL,
    GoalDefaults,
    GoalRejected,
    ResolvedGoal,
    Tolerances,
    TrajectoryGoal,
    validate_goal,
)

__all__ = ["FLOAT_EPSILON", "GOAL_TOLERANCE_VIOLATED", "INVALID_GOAL", "INVALID_JOINTS",
           "OLD_HEADER_TIMESTAMP", "PATH_TOLERANCE_VIOLATED", "RUNNING", "SUCCESSFUL", "ActiveTrajectory",
           "GoalDefaults", "GoalRejected", "ResolvedGoal", "Tolerances", "TrajectoryGoal",
           "check_tolerances", "segment_coefficients", "validate_goal"]

RUNNING = 1     # not a result: the goal goes on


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
        if goal.given is not None:
            # A partial goal (allow_partial_joints_goal): the joints it leaves out hold the
            # reference they follow now, JTC's "last commanded position" (fill_partial_goal).
            positions = positions.copy()
            positions[:, ~goal.given] = np.asarray(q, float)[~goal.given]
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
        self.hold_end = (positions[-1].copy(), np.zeros(n), np.zeros(n))
        self.checked = False         # JTC checks the path tolerance of the first sample always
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
    if t < trajectory.start:
        return RUNNING, ""
    first, trajectory.checked = not trajectory.checked, True
    if t < trajectory.end or first:
        # The first sample too, though it be past the end (a single point at t = 0), as the JTC.
        for error, tol, what in ((desired[0] - q, goal.path.position, "position error"),
                                 (desired[1] - qd, goal.path.velocity, "velocity error")):
            message = _violation(error, tol, names, what)
            if message:
                return PATH_TOLERANCE_VIOLATED, f"path tolerance violated: {message}"
        if t < trajectory.end:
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
