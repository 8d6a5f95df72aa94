"""Checking a joint trajectory goal as ros2_controllers' joint_trajectory_controller (jazzy) does,
and resolving its tolerances (pure).

:func:`validate_goal` runs in the action server's goal callback, so it must stay cheap (no
planning): a goal it refuses is rejected in the goal response, with one log line naming the field
(GoalRejected; its code is the control_msgs code the suite gives the refusal in its log and on
``~/joint_trajectory``). JTC's checks come first and in JTC's order (joint_trajectory_controller.cpp,
``validate_trajectory_msg``), so a goal with several faults is refused for the one JTC names;
then the suite's own, which JTC does not have: a joint named twice, non-finite values, a first
time_from_start below 0, positions outside the joint limits, velocities or accelerations beyond
theirs, a field given on some points only, multi-DOF points, effort fields (the laws compute their
own torque).

Tolerances follow JTC's ``get_segment_tolerances`` (tolerances.hpp): a goal's value > 0 sets
the joint's tolerance, 0 keeps the default, -1 erases it (not checked); an unknown joint or any
other negative value makes the whole goal fall back to the defaults, with a warning, and the goal
still runs. Internally "not checked" is inf (a JTC tolerance of 0); a goal_time_tolerance of inf
waits for ever for the goal tolerances (JTC's goal_time 0).
"""
from dataclasses import dataclass

import numpy as np

# control_msgs/action/FollowJointTrajectory result codes.
SUCCESSFUL, INVALID_GOAL, INVALID_JOINTS, OLD_HEADER_TIMESTAMP = 0, -1, -2, -3
PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED = -4, -5
FLOAT_EPSILON = float(np.finfo(np.float32).eps)   # JTC's "zero" (end velocity, the -1 of a tolerance)
LIMIT_MARGIN = 1.01       # a point's velocity or acceleration may pass its limit by a planner's rounding


@dataclass
class Tolerances:
    """Per joint, in the model's order; inf = not checked. rad | m, rad/s | m/s, rad/s² | m/s²."""
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @classmethod
    def of(cls, n, position=0.0, velocity=0.0, acceleration=0.0):
        """From JTC-style values (one for every joint, or one per joint): 0 = not checked."""
        def value(v):
            v = np.broadcast_to(np.asarray(v, dtype=float), (n,))
            return np.where(v > 0.0, v, np.inf)
        return cls(value(position), value(velocity), value(acceleration))

    def copy(self):
        return Tolerances(self.position.copy(), self.velocity.copy(), self.acceleration.copy())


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
    goal_time_tolerance: float = 0.0  # s; 0 = the default, -1 = wait for ever
    multi_dof_points: int = 0
    efforts: list = ()                # per point (only its size is read: refused when given)


@dataclass
class GoalDefaults:
    """What a goal leaves unsaid: the node's parameters (constraints.*, allow_partial_joints_goal)."""
    path: Tolerances
    goal: Tolerances
    goal_time_tolerance: float        # s; inf = wait for ever
    allow_partial: bool = False


@dataclass
class ResolvedGoal:
    times: np.ndarray                 # (N,) s from the start
    positions: np.ndarray             # (N, n) model order; NaN in the columns of joints not given
    velocities: np.ndarray | None
    accelerations: np.ndarray | None
    start_time: float | None          # None = when the loop takes the goal over
    path: Tolerances
    goal: Tolerances
    goal_time_tolerance: float
    given: np.ndarray | None = None   # (n,) bool: the joints the goal names (None = all)
    warning: str = ""                 # why the goal's tolerances were replaced by the defaults


class GoalRejected(ValueError):
    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _check_joint_names(model, names, allow_partial):
    joints = list(model.joint_names)
    if not allow_partial and len(names) != len(joints):
        raise GoalRejected(INVALID_JOINTS, f"joint_names: {len(names)} names for the controller's "
                           f"{len(joints)} joints ({', '.join(joints)}); allow_partial_joints_goal is false")
    if not names:
        raise GoalRejected(INVALID_JOINTS, "joint_names is empty")


def _check_point_sizes(goal, k, m):
    """JTC's per-point size checks (integration not allowed: positions required)."""
    for what, values, may_be_empty in (("positions", goal.positions[k], False),
                                       ("velocities", goal.velocities[k], True),
                                       ("accelerations", goal.accelerations[k], True)):
        if len(values) != m and not (may_be_empty and len(values) == 0):
            raise GoalRejected(INVALID_GOAL, f"points[{k}].{what}: {len(values)} values for {m} joint_names")
    if k < len(goal.efforts) and len(goal.efforts[k]):
        raise GoalRejected(INVALID_GOAL, f"points[{k}].effort: effort fields are not supported (the "
                           "control laws compute their own torque; JTC takes them only with its effort "
                           "command interface)")


def _jtc_checks(model, goal, now, allow_partial):
    """validate_trajectory_msg of JTC jazzy, in its order."""
    names = list(goal.joint_names)
    _check_joint_names(model, names, allow_partial)
    if len(goal.times) == 0:
        raise GoalRejected(INVALID_GOAL, "points: the trajectory has no points")
    unknown = next((name for name in names if name not in model.joint_names), None)
    if unknown is not None:
        raise GoalRejected(INVALID_JOINTS, f"joint_names: unknown joint {unknown!r} (the controller's "
                           f"joints: {', '.join(model.joint_names)})")
    for name, v in zip(names, goal.velocities[-1], strict=False):   # sizes: checked below
        if abs(v) > FLOAT_EPSILON:
            raise GoalRejected(INVALID_GOAL, f"points[-1].velocities: {name} is {v:.15g}, not zero (the arm "
                               "must come to rest at the end)")
    times = goal.times
    if goal.start_time != 0.0 and goal.start_time + times[-1] < now:
        raise GoalRejected(OLD_HEADER_TIMESTAMP, f"header.stamp: the trajectory starts at "
                           f"{goal.start_time:.6f} s and ends at {goal.start_time + times[-1]:.6f} s, "
                           f"before now ({now:.6f} s)")
    for k in range(len(times)):
        if k > 0 and not times[k] > times[k - 1]:
            raise GoalRejected(INVALID_GOAL, f"points[{k}].time_from_start: {times[k]:g} s after "
                               f"{times[k - 1]:g} s of point {k - 1}: must be strictly increasing")
        _check_point_sizes(goal, k, len(names))


def _field(values, names, what):
    """(N, m) array of a per-point field in joint_names order, or None when no point gives it."""
    sizes = [len(p) for p in values]
    if not any(sizes):
        return None
    if not all(sizes):
        k = sizes.index(0)
        raise GoalRejected(INVALID_GOAL, f"points[{k}].{what}: empty, but other points give {what}: "
                           "every point or none")
    array = np.array(values, dtype=float)
    if not np.isfinite(array).all():
        k, j = np.argwhere(~np.isfinite(array))[0]
        raise GoalRejected(INVALID_GOAL, f"points[{k}].{what} of {names[j]} is not finite ({array[k, j]})")
    return array


def _suite_checks(model, goal):
    """The suite's own checks (JTC has none of these); the fields in the model's order."""
    names = list(goal.joint_names)
    twice = next((name for k, name in enumerate(names) if name in names[:k]), None)
    if twice is not None:
        raise GoalRejected(INVALID_JOINTS, f"joint_names: {twice!r} appears twice")
    if goal.multi_dof_points:
        raise GoalRejected(INVALID_GOAL, "multi_dof_trajectory: not supported by this controller")
    times = np.asarray(goal.times, dtype=float)
    if not np.isfinite(times).all() or times[0] < 0.0:
        raise GoalRejected(INVALID_GOAL, f"points[0].time_from_start: {times[0]:g} s, must be >= 0")
    fields = [_field(getattr(goal, what), names, what)
              for what in ("positions", "velocities", "accelerations")]
    n = model.n
    column = [names.index(joint) if joint in names else None for joint in model.joint_names]
    given = np.array([c is not None for c in column])

    def model_order(values, missing):
        if values is None:
            return None
        out = np.full((len(times), n), missing)
        for j, c in enumerate(column):
            if c is not None:
                out[:, j] = values[:, c]
        return out
    positions = model_order(fields[0], np.nan)
    outside = (positions < model.lower) | (positions > model.upper)
    if outside.any():
        k, j = np.argwhere(outside)[0]
        raise GoalRejected(INVALID_GOAL, f"points[{k}].positions: joint {model.joint_names[j]} = "
                           f"{positions[k, j]:.6g} is outside its limits [{model.lower[j]:.6g}, "
                           f"{model.upper[j]:.6g}]")
    velocities, accelerations = model_order(fields[1], 0.0), model_order(fields[2], 0.0)
    for what, values, limits in (("velocities", velocities, model.velocity_limits),
                                 ("accelerations", accelerations, model.acceleration_limits)):
        above = None if values is None else np.abs(values) > LIMIT_MARGIN * limits
        if above is not None and above.any():
            k, j = np.argwhere(above)[0]
            raise GoalRejected(INVALID_GOAL, f"points[{k}].{what}: joint {model.joint_names[j]} = "
                               f"{values[k, j]:.6g} is beyond its limit {limits[j]:.6g} (the robot's "
                               "limits, or the joint_limits file's)")
    return times, positions, velocities, accelerations, None if given.all() else given


class _Fallback(Exception):
    """JTC: this goal's tolerances are replaced by the defaults (the message says why)."""


def _resolve(default, value, what):
    """JTC's resolve_tolerance_source with inf for "not checked"."""
    if value > 0.0:
        return value
    if abs(value + 1.0) < FLOAT_EPSILON:
        return np.inf          # erased: not checked
    if value < 0.0:
        raise _Fallback(f"{what} is {value:g} (only > 0, 0 = default and -1 = none are legal)")
    return default


FIELDS = ("position", "velocity", "acceleration")


def _tolerances(model, goal, defaults):
    """(path, goal, goal_time_tolerance, warning) of a goal, as JTC resolves them."""
    lists = ((goal.path_tolerance, "path_tolerance"), (goal.goal_tolerance, "goal_tolerance"))
    for entries, what in lists:         # the suite's check: NaN is refused, never a default
        for name, *values in entries:
            for field, value in zip(FIELDS, values, strict=True):
                if np.isnan(value):
                    raise GoalRejected(INVALID_GOAL, f"{what}: {field} of {name!r} is NaN")
    index = {name: i for i, name in enumerate(model.joint_names)}
    resolved = {"path_tolerance": defaults.path.copy(), "goal_tolerance": defaults.goal.copy()}
    try:
        goal_time = _resolve(defaults.goal_time_tolerance, goal.goal_time_tolerance, "goal_time_tolerance")
        for entries, what in lists:
            for name, *values in entries:
                if name not in index:
                    raise _Fallback(f"{what}: joint {name!r} does not exist")
                for field, value in zip(FIELDS, values, strict=True):
                    array = getattr(resolved[what], field)
                    array[index[name]] = _resolve(array[index[name]], value, f"{what}: {field} of {name!r}")
    except _Fallback as e:
        return (defaults.path, defaults.goal, defaults.goal_time_tolerance,
                f"{e}: using the default tolerances for this goal")
    return resolved["path_tolerance"], resolved["goal_tolerance"], goal_time, ""


def validate_goal(model, goal, now, defaults):
    """A ResolvedGoal, or GoalRejected(code, message) naming the field at fault. now: the loop's
    time (s, the state stamps' time base), for a stamped goal that ended already."""
    _jtc_checks(model, goal, now, defaults.allow_partial)
    times, positions, velocities, accelerations, given = _suite_checks(model, goal)
    path, final, goal_time, warning = _tolerances(model, goal, defaults)
    return ResolvedGoal(times, positions, velocities, accelerations, goal.start_time or None, path, final,
                        goal_time, given, warning)
