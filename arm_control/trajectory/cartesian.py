"""Cartesian straight-line motion of the tool (Craig §7.6, "Cartesian straight-line motion").

The tool origin moves on the straight line from ^B P_0 to ^B P_1 while its orientation turns
about one fixed axis (slerp): ^B_T R(s) = R_0 · Rot(K̂, s·Θ), where K̂, Θ are the axis and angle
of R_0ᵀ R_1. The path parameter s(t) ∈ [0, 1] is time-scaled by a rest-to-rest quintic or LSPB
(F44) within Cartesian speed limits and then stretched, if needed, until the joint velocities
and accelerations are within their limits. Each sample is converted to joints through an IK
callable ``ik(T_goal, seed) -> q`` (raise or return None when there is no solution), seeded with
the previous sample so the motion stays on one solution branch. Failures name the sample.
"""
from dataclasses import dataclass

import numpy as np

from arm_control.trajectory.limits import check_limits
from arm_control.trajectory.lspb import LSPB
from arm_control.trajectory.polynomial import quintic_trajectory, rest_to_rest_minimum_time
from arm_control.trajectory.records import JointTrajectorySamples, TrajectoryError
from arm_control.trajectory.sampling import check_sample_count, concatenate_samples, sample_times
from arm_kinematics.quaternions import quaternion_wxyz_from_matrix
from arm_kinematics.rotations import axis_angle_from_matrix, check_rotation_matrix, matrix_from_axis_angle

#: peak |ṡ|·T and |s̈|·T² of the rest-to-rest quintic 10s³ − 15s⁴ + 6s⁵ (at T/2 and T(1/2 ± √3/6))
_QUINTIC_PEAK_VELOCITY = 1.875
_QUINTIC_PEAK_ACCELERATION = 10.0 / np.sqrt(3.0)


@dataclass(frozen=True)
class CartesianLimits:
    """Limits on the tool's linear (m/s, m/s²) and angular (rad/s, rad/s²) speed and acceleration."""

    linear_velocity: float = 0.25
    angular_velocity: float = 1.0
    linear_acceleration: float = 1.0
    angular_acceleration: float = 3.0

    def __post_init__(self):
        for name in ("linear_velocity", "angular_velocity", "linear_acceleration", "angular_acceleration"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"CartesianLimits.{name} must be finite and > 0, got {value}")


def axis_angle_between(R_0, R_1):
    """Axis K̂ (in the frame of R_0) and angle Θ ∈ [0, π] of the rotation R_0ᵀ R_1 (F8).

    >>> from arm_kinematics.rotations import rotation_z
    >>> k, angle = axis_angle_between(np.eye(3), rotation_z(0.5))
    >>> np.round(k, 12), round(angle, 12)
    (array([0., 0., 1.]), 0.5)
    """
    K, angle = axis_angle_from_matrix(np.asarray(R_0).T @ np.asarray(R_1))
    return K, float(angle)


class StraightLine:
    """The geometric path T(s), s ∈ [0, 1], between two tool poses (4×4, in {B})."""

    def __init__(self, T_0, T_1):
        self.T_0, self.T_1 = np.asarray(T_0, dtype=float), np.asarray(T_1, dtype=float)
        for name, T in (("start pose", self.T_0), ("goal pose", self.T_1)):
            # the rotation code below (axis_angle_from_matrix) has its own, tighter tolerance: check
            # with it, so a pose that passes here cannot fail there with a plain ValueError
            try:
                valid = T.shape == (4, 4) and bool(np.all(np.isfinite(T))) \
                    and check_rotation_matrix(T[:3, :3]) is not None
            except ValueError:
                valid = False
            if not valid:
                raise TrajectoryError("INVALID_REQUEST", f"cartesian_line: the {name} is not a 4×4 "
                                      f"homogeneous transform with a proper rotation", field=name)
        self.displacement = self.T_1[:3, 3] - self.T_0[:3, 3]
        self.length = float(np.linalg.norm(self.displacement))
        self.axis, self.angle = axis_angle_between(self.T_0[:3, :3], self.T_1[:3, :3])
        self.axis_B = self.T_0[:3, :3] @ self.axis                 # K̂ in {B}

    def pose(self, s):
        T = np.eye(4)
        T[:3, :3] = self.T_0[:3, :3] @ matrix_from_axis_angle(self.axis, s * self.angle)
        T[:3, 3] = self.T_0[:3, 3] + s * self.displacement
        return T

    def twist(self, sdot):
        """[v; ω] of the tool in {B} at path speed ṡ (the line and the axis are fixed)."""
        return np.concatenate((self.displacement * sdot, self.axis_B * self.angle * sdot))

    def path_limits(self, limits):
        """Largest ṡ and s̈ allowed by the Cartesian limits."""
        sdot, sddot = np.inf, np.inf
        if self.length > 0.0:
            sdot = min(sdot, limits.linear_velocity / self.length)
            sddot = min(sddot, limits.linear_acceleration / self.length)
        if self.angle > 0.0:
            sdot = min(sdot, limits.angular_velocity / self.angle)
            sddot = min(sddot, limits.angular_acceleration / self.angle)
        return sdot, sddot


def _time_scaling(kind, sdot_max, sddot_max, duration):
    """Rest-to-rest s(t) from 0 to 1: fastest within ṡ, s̈ limits, or of the given duration."""
    if kind == "quintic":
        fastest = max(_QUINTIC_PEAK_VELOCITY / sdot_max, np.sqrt(_QUINTIC_PEAK_ACCELERATION / sddot_max))
        T = fastest if duration <= 0.0 else duration
        return (lambda c: quintic_trajectory([0.0], [1.0], T * c)), fastest
    if kind == "lspb":
        fastest = float(rest_to_rest_minimum_time(1.0, sdot_max, sddot_max))
        T = fastest if duration <= 0.0 else duration
        # blending at the largest s̈ keeps the cruise ṡ lowest for a given duration (F44)
        return (lambda c: LSPB([0.0], [1.0], T * c, sddot_max / c**2)), fastest
    raise TrajectoryError("INVALID_REQUEST", f"time_scaling must be 'quintic' or 'lspb', got {kind!r}",
                          field="time_scaling")


def ik_from_solver(solve_ik, model, **options):
    """Adapt ``solve_ik(model, T_goal, seed=..., **options)`` (returning r.success, r.q) to the
    ``ik(T_goal, seed)`` callable taken here."""
    def ik(T_goal, seed):
        result = solve_ik(model, T_goal, seed=seed, **options)
        if not result.success:
            error = getattr(result, "position_error", "?")
            raise ValueError(f"solve_ik found no solution (position error {error})")
        return result.q
    return ik


def _describe_pose(T):
    w, x, y, z = quaternion_wxyz_from_matrix(T[:3, :3])
    p = np.round(T[:3, 3], 6).tolist()
    return f"position {p} m, orientation quaternion wxyz {np.round([w, x, y, z], 6).tolist()}"


def cartesian_line(model, q_start, T_goal, ik, limits, cartesian_limits=None, duration=0.0,
                   sample_period=0.01, time_scaling="quintic", max_joint_step=None, jacobian=None,
                   max_condition_number=1e4, position_tolerance=1e-5, orientation_tolerance=1e-5,
                   T_start=None, max_samples=None):
    """Straight line of the tool from FK(q_start) (or ``T_start``) to ``T_goal``, in joints.

    ``model`` gives ``fk(q)`` (every IK sample is checked against the path pose) and, unless a
    ``jacobian(q)`` callable is given, ``jacobian(q)``; the Jacobian's condition number above
    ``max_condition_number`` raises SINGULAR_CONFIGURATION, an IK failure or an FK mismatch
    NO_IK_SOLUTION, and a joint step larger than ``max_joint_step`` (default: max(0.25,
    2·v_max·period) per joint) NO_IK_SOLUTION (the branch is left) — each naming the sample
    index, time and pose (also in ``error.details``). More than ``max_samples`` samples (an IK
    solve each) is INVALID_REQUEST before the first is solved. Velocities are J⁺·[v; ω] (finite
    differences for redundant arms); accelerations are central differences of velocities.
    """
    cartesian_limits = cartesian_limits or CartesianLimits()
    jacobian = jacobian or model.jacobian
    q_start = np.asarray(q_start, dtype=float)
    line = StraightLine(model.fk(q_start) if T_start is None else T_start, T_goal)
    if line.length < 1e-12 and line.angle < 1e-12:
        zeros = np.zeros((1, q_start.size))
        return JointTrajectorySamples(np.zeros(1), q_start[None].copy(), zeros, zeros.copy(),
                                      "cartesian_line", 0.0, tuple(limits.names), np.zeros(2))
    sdot_max, sddot_max = line.path_limits(cartesian_limits)
    build, fastest = _time_scaling(time_scaling, sdot_max, sddot_max, float(duration))
    if duration > 0.0 and duration < fastest * (1.0 - 1e-9):
        raise TrajectoryError("INVALID_REQUEST", f"cartesian_line: duration {duration:.6g} s is shorter "
                              f"than the fastest within the Cartesian limits, {fastest:.6g} s",
                              field="duration", minimum=float(fastest))
    step = (np.maximum(0.25, 2.0 * limits.velocity * sample_period) if max_joint_step is None
            else np.broadcast_to(np.asarray(max_joint_step, float), q_start.shape))
    stretch = 1.0
    for _ in range(6):
        check_sample_count(build(stretch).duration, sample_period, max_samples, "the cartesian_line segment")
        samples = _solve_samples(model, line, build(stretch), ik, q_start, sample_period, step, jacobian,
                                 max_condition_number, position_tolerance, orientation_tolerance, limits)
        broken = check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration,
                              names=limits.names)
        if not broken:
            return samples
        if duration > 0.0 or any(v.kind == "position" for v in broken):
            worst = broken[0]
            raise TrajectoryError("JOINT_LIMIT_VIOLATED", f"cartesian_line: {worst.describe()}",
                                  joint=worst.joint_name, time=worst.time, value=worst.value,
                                  limit=worst.limit)
        ratio = max(max(np.max(np.abs(samples.velocities) / limits.velocity),
                        np.sqrt(np.max(np.abs(samples.accelerations) / limits.acceleration))), 1.0)
        stretch *= ratio * 1.02      # the 2 % absorbs the finite-difference error of the estimate
    raise TrajectoryError("PLANNING_FAILED",
                          "cartesian_line: could not time the path within the joint limits")


def _solve_samples(model, line, scaling, ik, q_start, period, step, jacobian, max_cond, p_tol, r_tol, limits):
    times = sample_times(scaling.duration, period)
    s, sdot, _ = (x[:, 0] for x in scaling.evaluate(times))
    s[-1] = 1.0                                  # land exactly on the goal pose
    n = q_start.size
    Q = np.empty((times.size, n))
    Qdot = np.empty_like(Q)
    Q[0] = q_start
    redundant = n > 6
    for i in range(times.size):
        T_goal = line.pose(s[i])
        where = dict(sample_index=i, time=float(times[i]), s=float(s[i]), pose=T_goal)
        place = f"sample {i} (t = {times[i]:.6g} s, s = {s[i]:.6g}; {_describe_pose(T_goal)})"
        if i > 0:
            try:
                q = ik(T_goal, Q[i - 1].copy())
            except Exception as error:        # the IK is someone else's code: any failure is "no solution"
                raise TrajectoryError("NO_IK_SOLUTION", f"cartesian_line: the path is unreachable at "
                                      f"{place}: {error}", **where) from error
            q = None if q is None else np.asarray(q, dtype=float).reshape(-1)
            if q is None or q.shape != (n,) or not np.all(np.isfinite(q)):
                raise TrajectoryError("NO_IK_SOLUTION", f"cartesian_line: the path is unreachable at {place}",
                                      **where)
            jump = np.abs(q - Q[i - 1])
            if np.any(jump > step):
                j = int(np.argmax(jump / step))
                raise TrajectoryError(
                    "NO_IK_SOLUTION", f"cartesian_line: {limits.names[j]} jumps {jump[j]:.6g} "
                    f"(> {step[j]:.6g}) between samples {i - 1} and {i}: the IK left the solution branch "
                    f"at {place}", **where)
            Q[i] = q
        T = model.fk(Q[i])
        position_error = np.linalg.norm(T[:3, 3] - T_goal[:3, 3])
        orientation_error = axis_angle_between(T[:3, :3], T_goal[:3, :3])[1]
        if position_error > p_tol or orientation_error > r_tol:
            raise TrajectoryError("NO_IK_SOLUTION", f"cartesian_line: FK of the IK solution misses the "
                                  f"path by {position_error:.3g} m, {orientation_error:.3g} rad at {place}",
                                  **where)
        J = jacobian(Q[i])
        condition = np.linalg.cond(J)
        if not condition <= max_cond:
            raise TrajectoryError("SINGULAR_CONFIGURATION", f"cartesian_line: the Jacobian is singular "
                                  f"(condition number {condition:.3g} > {max_cond:.3g}) at {place}",
                                  condition_number=float(condition), **where)
        if not redundant:
            Qdot[i] = np.linalg.lstsq(J, line.twist(sdot[i]), rcond=None)[0]
    if redundant or times.size < 3:
        Qdot = np.gradient(Q, times, axis=0) if times.size > 1 else np.zeros_like(Q)
    Qddot = np.gradient(Qdot, times, axis=0, edge_order=2) if times.size > 2 else np.zeros_like(Q)
    return JointTrajectorySamples(times, Q, Qdot, Qddot, "cartesian_line", float(times[-1]),
                                  tuple(limits.names), np.array([0.0, float(times[-1])]))


def cartesian_path(model, q_start, poses, ik, limits, cartesian_limits=None, duration=0.0, sample_period=0.01,
                   time_scaling="quintic", scaling=(1.0, 1.0), max_samples=None, **options):
    """Straight lines through tool poses (4×4 in {B}), at rest at each; see :func:`cartesian_line`.

    ``ik`` None uses ``arm_kinematics.ik.solve_ik``; ``scaling`` (velocity, acceleration)
    scales the Cartesian limits as the joint ones; a total ``duration`` is shared equally.
    Errors carry ``waypoint_index`` and name the waypoint. ``max_samples`` bounds the whole
    path: each line gets what the lines before it left.
    """
    if ik is None:
        try:
            from arm_kinematics.ik import solve_ik
        except ImportError as error:
            raise TrajectoryError("INVALID_REQUEST", "cartesian_line needs an ik(T_goal, seed) callable "
                                  "(arm_kinematics.ik is not available)", field="ik") from error
        ik = ik_from_solver(solve_ik, model)
    c = cartesian_limits or CartesianLimits()
    c = CartesianLimits(c.linear_velocity * scaling[0], c.angular_velocity * scaling[0],
                        c.linear_acceleration * scaling[1], c.angular_acceleration * scaling[1])
    parts, q, T_from = [], np.asarray(q_start, dtype=float), None
    share = duration / len(poses) if duration > 0.0 else 0.0
    for k, T_goal in enumerate(poses):
        try:
            part = cartesian_line(model, q, T_goal, ik, limits, c, share, sample_period, time_scaling,
                                  T_start=T_from, max_samples=max_samples, **options)
        except TrajectoryError as error:
            error.details["waypoint_index"] = k
            error.message = f"waypoint {k}: {error.message}"
            error.args = (error.message,)
            raise
        parts.append(part)
        q, T_from = part.positions[-1], T_goal
        if max_samples is not None:
            max_samples -= len(part.times) - 1      # the shared instant is kept once
    return concatenate_samples(parts, "cartesian_line", limits.names)
