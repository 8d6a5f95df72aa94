"""The dispatcher the trajectory_server node calls: one request record, validate_input(), and
either ``plan()`` (raises TrajectoryError) or ``plan_request()`` (returns a PlanResult value).

Methods: ruckig (default; jerk-limited, time-optimal), cubic, quintic, lspb (point to point,
stopping at every waypoint), cubic_via, cubic_via_continuous, lspb_via (through the waypoints
without stopping; lspb_via passes near the interior ones), cartesian_line (pose waypoints).
``duration`` 0 means the fastest within the (scaled) limits; a duration that breaks a limit
raises JOINT_LIMIT_VIOLATED naming the joint and the shortest feasible duration.
"""
from dataclasses import dataclass, field

import numpy as np

from arm_control.trajectory import cartesian, lspb, polynomial, via_points
from arm_control.trajectory.limits import check_limits
from arm_control.trajectory.records import JointState, JointTrajectorySamples, TrajectoryError
from arm_control.trajectory.ruckig_planner import plan_ruckig_waypoints
from arm_control.trajectory.sampling import ConcatenatedTrajectory, check_sample_count, sample_trajectory

METHODS = ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via",
           "cartesian_line")
_JERK_LIMITED = ("ruckig", "quintic")
_ACCEPTS_START_VELOCITY = ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous")
#: keyword options passed through to :func:`cartesian.cartesian_line`
CARTESIAN_OPTIONS = ("max_joint_step", "jacobian", "max_condition_number", "position_tolerance",
                     "orientation_tolerance")


@dataclass(frozen=True)
class TrajectoryRequest:
    """What to plan. ``waypoints``: (m, n) joint positions after the start, or for
    cartesian_line a sequence of 4×4 tool poses in {B}. ``model`` (RobotModel) and ``ik``
    (``ik(T_goal, seed) -> q``) are needed by cartesian_line only."""

    method: str
    start: JointState
    waypoints: object
    limits: object
    duration: float = 0.0
    velocity_scaling: float = 1.0
    acceleration_scaling: float = 1.0
    sample_period: float = 0.01
    model: object = None
    ik: object = None
    cartesian_limits: object = None
    time_scaling: str = "quintic"
    options: dict = field(default_factory=dict)
    #: most samples the answer may hold (None: no bound); more is INVALID_REQUEST before sampling
    max_samples: int = None


@dataclass(frozen=True)
class PlanResult:
    """``code`` 'SUCCESS' or a TrajectoryError code; ``samples`` None on failure."""

    code: str
    message: str
    samples: JointTrajectorySamples = None
    details: dict = field(default_factory=dict)

    @property
    def success(self):
        return self.code == "SUCCESS"


def _invalid(message, **details):
    return TrajectoryError("INVALID_REQUEST", message, **details)


def validate_input(request):
    """Check a request; returns (start JointState, waypoints) normalised, or raises
    TrajectoryError naming the field, joint and waypoint index at fault."""
    if request.method not in METHODS:
        raise _invalid(f"method must be one of {', '.join(METHODS)}; got {request.method!r}", field="method")
    for name in ("duration", "velocity_scaling", "acceleration_scaling", "sample_period"):
        value = getattr(request, name)
        if not isinstance(value, (int, float, np.floating, np.integer)) or not np.isfinite(value):
            raise _invalid(f"{name} must be a finite number, got {value!r}", field=name)
    if request.duration < 0.0:
        raise _invalid(f"duration must be >= 0 s (0 = fastest), got {request.duration}", field="duration")
    if not request.sample_period > 0.0:
        raise _invalid(f"sample_period must be > 0 s, got {request.sample_period}", field="sample_period")
    for name in ("velocity_scaling", "acceleration_scaling"):
        if not 0.0 < getattr(request, name) <= 1.0:
            raise _invalid(f"{name} must be in (0, 1], got {getattr(request, name)}", field=name)
    limits = request.limits
    names = limits.names
    try:
        start = request.start if isinstance(request.start, JointState) else JointState(request.start)
    except ValueError as error:
        raise _invalid(f"start: {error}", field="start") from error
    if start.position.size != limits.n:
        raise _invalid(f"start must have {limits.n} joint positions ({', '.join(names)}), got "
                       f"{start.position.size}", field="start")
    for kind, values in (("position", start.position), ("velocity", start.velocity),
                         ("acceleration", start.acceleration)):
        if not np.all(np.isfinite(values)):
            j = int(np.flatnonzero(~np.isfinite(values))[0])
            raise _invalid(f"start {kind} of {names[j]} is not finite", field="start", joint=names[j])
    outside = (start.position < limits.lower - 1e-9) | (start.position > limits.upper + 1e-9)
    if np.any(outside):
        j = int(np.flatnonzero(outside)[0])
        raise TrajectoryError("START_STATE_INVALID", f"start position of {names[j]} = "
                              f"{start.position[j]:.6g} is outside [{limits.lower[j]:.6g}, "
                              f"{limits.upper[j]:.6g}]", joint=names[j])
    fast = np.abs(start.velocity) > limits.velocity * (1.0 + 1e-9)
    if np.any(fast):
        j = int(np.flatnonzero(fast)[0])
        raise TrajectoryError("START_STATE_INVALID", f"start velocity of {names[j]} = "
                              f"{start.velocity[j]:.6g} exceeds its limit {limits.velocity[j]:.6g}",
                              joint=names[j])
    if request.method not in _ACCEPTS_START_VELOCITY and np.any(start.velocity != 0.0):
        raise _invalid(f"method {request.method} starts at rest; the start velocity must be zero "
                       f"(use ruckig or cubic to start from a moving state)", field="start.velocity")
    if request.method != "quintic" and request.method != "ruckig" and np.any(start.acceleration != 0.0):
        raise _invalid(f"method {request.method} cannot match a start acceleration; it must be zero "
                       f"(use ruckig or quintic)", field="start.acceleration")
    unknown = set(request.options) - (set(CARTESIAN_OPTIONS) if request.method == "cartesian_line" else set())
    if unknown:
        raise _invalid(f"unknown option(s) {', '.join(sorted(unknown))} for method {request.method}",
                       field="options")
    if request.method == "cartesian_line":
        return start, _validate_poses(request)
    waypoints = np.asarray(request.waypoints, dtype=float)
    if waypoints.ndim == 1 and waypoints.size == limits.n:
        waypoints = waypoints[None]
    if waypoints.ndim != 2 or waypoints.shape[0] < 1 or waypoints.shape[1] != limits.n:
        raise _invalid(f"waypoints must be (m >= 1, {limits.n}) joint positions, got shape {waypoints.shape}",
                       field="waypoints")
    bad = ~np.isfinite(waypoints)
    if np.any(bad):
        k, j = (int(x[0]) for x in np.nonzero(bad))
        raise _invalid(f"waypoint {k}: {names[j]} is not finite", field="waypoints", waypoint_index=k)
    outside = (waypoints < limits.lower - 1e-9) | (waypoints > limits.upper + 1e-9)
    if np.any(outside):
        k, j = (int(x[0]) for x in np.nonzero(outside))
        raise TrajectoryError("GOAL_STATE_INVALID", f"waypoint {k}: {names[j]} = {waypoints[k, j]:.6g} is "
                              f"outside its limits [{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]",
                              waypoint_index=k, joint=names[j], value=float(waypoints[k, j]))
    return start, waypoints


def _validate_poses(request):
    if request.model is None:
        raise _invalid("cartesian_line needs the robot model (request.model)", field="model")
    poses = [np.asarray(T, dtype=float) for T in (request.waypoints if len(np.shape(request.waypoints)) != 2
                                                    else [request.waypoints])]
    if not poses:
        raise _invalid("waypoints must hold at least one 4×4 pose", field="waypoints")
    for k, T in enumerate(poses):
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise _invalid(f"waypoint {k} must be a finite 4×4 pose, got shape {T.shape}", field="waypoints",
                           waypoint_index=k)
    return poses


def plan(method, start, waypoints, limits, duration=0.0, velocity_scaling=1.0, acceleration_scaling=1.0,
         sample_period=0.01, **options):
    """Plan and sample a trajectory; see :class:`TrajectoryRequest` for the arguments.

    ``options`` may hold model, ik, cartesian_limits, time_scaling. Raises TrajectoryError.

    >>> from arm_control.trajectory.limits import JointLimits
    >>> limits = JointLimits([-3.0], [3.0], [1.0], [2.0], [np.inf])
    >>> s = plan("lspb", [0.0], [[1.0]], limits, sample_period=0.5)
    >>> s.duration, s.times.tolist()
    (1.5, [0.0, 0.5, 1.0, 1.5])
    """
    extra = {k: options.pop(k) for k in ("model", "ik", "cartesian_limits", "time_scaling") if k in options}
    request = TrajectoryRequest(method, start, waypoints, limits, float(duration), float(velocity_scaling),
                                float(acceleration_scaling), float(sample_period), options=options, **extra)
    return _plan(request)


def plan_request(request):
    """:func:`plan` for a request record, returning a PlanResult instead of raising."""
    try:
        samples = _plan(request)
    except TrajectoryError as error:
        return PlanResult(error.code, error.message, None, error.details)
    except Exception as error:       # a Result value, never an exception, for the node's callback
        return PlanResult("PLANNING_FAILED", f"{request.method}: {type(error).__name__}: {error}")
    message = f"{request.method}: {len(samples)} samples over {samples.duration:.6g} s"
    return PlanResult("SUCCESS", message, samples)


def _plan(request):
    try:
        return _plan_checked(request)
    except TrajectoryError:
        raise
    except ValueError as error:      # a bad argument found deeper down: still the request's fault
        raise _invalid(f"{request.method}: {error}") from error


def _plan_checked(request):
    start, waypoints = validate_input(request)
    if request.max_samples is not None and len(waypoints) + 1 > request.max_samples:
        raise _invalid(f"waypoints: {len(waypoints)} waypoints and the start need more samples than "
                       f"max_samples {request.max_samples}", field="waypoints")
    if request.duration > 0.0:           # a fixed duration is known before planning: refuse at once
        check_sample_count(request.duration, request.sample_period, request.max_samples,
                           "the requested duration")
    limits = request.limits.scaled(request.velocity_scaling, request.acceleration_scaling)
    if request.method == "cartesian_line":
        scale = (request.velocity_scaling, request.acceleration_scaling)
        options = dict(request.options)
        if request.max_samples is not None:
            options["max_samples"] = request.max_samples
        samples = cartesian.cartesian_path(request.model, start.position, waypoints, request.ik, limits,
                                           request.cartesian_limits, request.duration, request.sample_period,
                                           request.time_scaling, scale, **options)
    else:
        points = np.vstack((start.position, waypoints))
        keep = np.concatenate(([True], np.any(np.abs(np.diff(points, axis=0)) > 1e-12, axis=1)))
        keep[1] |= not start.at_rest          # a moving start must still come back to its goal
        points = points[keep]
        if points.shape[0] == 1:
            zeros = np.zeros((1, limits.n))
            return JointTrajectorySamples(np.zeros(1), points.copy(), zeros, zeros.copy(), request.method,
                                          0.0, limits.names, np.zeros(1))
        timing = (f"(timed by duration {request.duration:g}, velocity_scaling {request.velocity_scaling:g}, "
                  f"acceleration_scaling {request.acceleration_scaling:g})")
        if request.max_samples is not None and start.at_rest:
            # no method is faster than the rest-to-rest bang-coast-bang time of every segment:
            # refuse a motion stretched past max_samples before planning it (scalings of 1e-300
            # overflow the planners' arithmetic)
            with np.errstate(all="ignore"):
                fastest = float(np.sum(np.max(polynomial.rest_to_rest_minimum_time(
                    np.diff(points, axis=0), limits.velocity, limits.acceleration), axis=1)))
            check_sample_count(fastest, request.sample_period, request.max_samples,
                               f"the fastest motion within the scaled limits {timing}")
        trajectory, via_times = _JOINT_PLANNERS[request.method](start, points, limits, request.duration)
        check_sample_count(trajectory.duration, request.sample_period, request.max_samples,
                           f"the {request.method} trajectory {timing}")
        samples = sample_trajectory(trajectory, request.sample_period, request.method, limits.names,
                                    via_times)
    jerk = limits.jerk if request.method in _JERK_LIMITED and np.all(np.isfinite(limits.jerk)) else None
    broken = check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration, jerk,
                          limits.names)
    if broken:
        worst = broken[0]
        raise TrajectoryError("JOINT_LIMIT_VIOLATED", f"{request.method}: {worst.describe()}",
                              joint=worst.joint_name, kind=worst.kind, time=worst.time, value=worst.value,
                              limit=worst.limit)
    return samples


def _nominal_durations(points, limits, start):
    """Per segment, the slowest joint's rest-to-rest minimum time: how the time is shared. A
    moving start adds its stopping time |θ̇0|/a to the first segment (which may have no length)."""
    delta = np.diff(points, axis=0)
    nominal = polynomial.rest_to_rest_minimum_time(delta, limits.velocity, limits.acceleration).max(axis=1)
    nominal[0] += np.max(np.abs(start.velocity) / limits.acceleration)
    return nominal


def _fit_durations(build, nominal, limits, duration, use_jerk, at_rest, method):
    """Scale the segment durations so the polynomial trajectory is fastest within the limits
    (duration 0) or lasts ``duration`` (raising if that breaks a limit)."""
    jerk = limits.jerk if use_jerk and np.all(np.isfinite(limits.jerk)) else None

    def feasible(c):
        v, a, j = build(nominal * c).derivative_peaks()
        ok = np.all(v <= limits.velocity * (1 + 1e-9)) and np.all(a <= limits.acceleration * (1 + 1e-9))
        return ok and (jerk is None or np.all(j <= jerk * (1 + 1e-9)))

    if at_rest:
        c = polynomial.time_scale_for_limits(build(nominal), limits.velocity, limits.acceleration, jerk)
    else:                                # a moving start breaks time-scale invariance: bisect
        low, high = 0.0, 1.0
        while not feasible(high):
            low, high = high, high * 2.0
            if high > 1e6:
                raise TrajectoryError("PLANNING_FAILED", f"{method}: no duration brings the start velocity "
                                      "within the limits")
        for _ in range(60):
            middle = 0.5 * (low + high)
            low, high = (low, middle) if feasible(middle) else (middle, high)
        c = high
    fastest = float(np.sum(nominal) * c)
    if duration > 0.0:
        durations = _share(nominal, duration)
        trajectory = build(durations)
        if duration < fastest * (1.0 - 1e-9) and not feasible(duration / np.sum(nominal)):
            peaks = trajectory.derivative_peaks()
            bounds = (limits.velocity, limits.acceleration, jerk if jerk is not None else np.inf)
            ratios = np.array([p / b for p, b in zip(peaks, bounds, strict=True)])
            kind, j = np.unravel_index(np.argmax(ratios), ratios.shape)
            name = ("velocity", "acceleration", "jerk")[kind]
            _too_short(method, duration, fastest, f"its peak {name} of {limits.names[j]} is "
                       f"{peaks[kind][j]:.6g}, beyond the limit {bounds[kind][j]:.6g}", limits.names[j])
        return trajectory, durations
    return build(nominal * c), nominal * c


def _too_short(method, duration, fastest, cause, joint):
    raise TrajectoryError("JOINT_LIMIT_VIOLATED", f"{method}: duration {duration:.6g} s is shorter than the "
                          f"fastest within the limits, {fastest:.6g} s: {cause}", joint=joint,
                          value=float(duration), minimum=float(fastest))


def _share(nominal, total):
    """``nominal`` durations scaled to sum to ``total`` exactly (the last absorbs roundoff)."""
    durations = np.asarray(nominal, dtype=float) * (total / np.sum(nominal))
    durations[-1] = total - np.sum(durations[:-1])
    return durations


def _times(durations):
    return np.concatenate(([0.0], np.cumsum(durations)))


def _plan_ruckig(start, points, limits, duration):
    trajectory = plan_ruckig_waypoints(start, points[1:], limits, duration)
    return trajectory, trajectory.starts


def _point_to_point(kind):
    """cubic / quintic chained through the waypoints, at rest at each (the first may move)."""
    def planner(start, points, limits, duration):
        nominal = _nominal_durations(points, limits, start)

        def build(durations):
            segments = []
            for k, h in enumerate(durations):
                v0 = start.velocity if k == 0 else 0.0
                if kind == "cubic":
                    segments.append(polynomial.cubic_coefficients(points[k], points[k + 1], h, v0))
                else:
                    a0 = start.acceleration if k == 0 else 0.0
                    segments.append(polynomial.quintic_coefficients(points[k], points[k + 1], h, v0, 0.0, a0))
            return polynomial.PiecewisePolynomial(_times(durations), np.stack(segments))

        trajectory, durations = _fit_durations(build, nominal, limits, duration, kind == "quintic",
                                               start.at_rest, kind)
        return trajectory, _times(durations)
    return planner


def _spline(continuous):
    def planner(start, points, limits, duration):
        spline = via_points.cubic_via_continuous if continuous else via_points.cubic_via_heuristic
        nominal = _nominal_durations(points, limits, start)
        trajectory, durations = _fit_durations(lambda h: spline(points, _times(h), start.velocity), nominal,
                                               limits, duration, False, start.at_rest,
                                               "cubic_via_continuous" if continuous else "cubic_via")
        return trajectory, _times(durations)
    return planner


def _plan_lspb(start, points, limits, duration):
    fastest = [lspb.fastest_lspb(a, b, limits.velocity, limits.acceleration, limits.names)
               for a, b in zip(points[:-1], points[1:], strict=True)]
    minimum = sum(s.duration for s in fastest)
    segments = fastest
    if duration > 0.0:
        shares = _share([s.duration for s in fastest], duration)
        segments = []
        for k, (a, b, h) in enumerate(zip(points[:-1], points[1:], shares, strict=True)):
            try:          # F44's minimum-acceleration check names the joint
                segment = lspb.LSPB(a, b, h, limits.acceleration, limits.names)
            except TrajectoryError as error:
                _too_short("lspb", duration, minimum, f"segment {k}: {error}", error.details.get("joint"))
            fast = np.abs(segment.velocity) > limits.velocity * (1 + 1e-9)
            if np.any(fast):
                j = int(np.argmax(np.abs(segment.velocity) / limits.velocity))
                _too_short("lspb", duration, minimum, f"segment {k}: the velocity of {limits.names[j]} is "
                           f"{abs(segment.velocity[j]):.6g}, beyond its limit {limits.velocity[j]:.6g}",
                           limits.names[j])
            segments.append(segment)
    trajectory = ConcatenatedTrajectory(segments)
    return trajectory, trajectory.starts


def _plan_lspb_via(start, points, limits, duration):
    fastest = lspb.fastest_lspb_via(points, limits.velocity, limits.acceleration, limits.names)
    if duration <= 0.0:
        return fastest, fastest.via_times
    durations = _share(fastest.durations, duration)
    try:              # F45's checks name the joint and the segment
        via = lspb.LSPBVia(points, durations, limits.acceleration, limits.names)
    except TrajectoryError as error:
        _too_short("lspb_via", duration, fastest.duration, str(error), error.details.get("joint"))
    ratio = np.abs(via.velocities) / limits.velocity
    if np.any(ratio > 1 + 1e-9):
        k, j = np.unravel_index(np.argmax(ratio), ratio.shape)
        _too_short("lspb_via", duration, fastest.duration, f"segment {k}: the velocity of {limits.names[j]} "
                   f"is {abs(via.velocities[k, j]):.6g}, beyond its limit {limits.velocity[j]:.6g}",
                   limits.names[j])
    return via, via.via_times


_JOINT_PLANNERS = {
    "ruckig": _plan_ruckig, "cubic": _point_to_point("cubic"), "quintic": _point_to_point("quintic"),
    "cubic_via": _spline(False), "cubic_via_continuous": _spline(True), "lspb": _plan_lspb,
    "lspb_via": _plan_lspb_via,
}
