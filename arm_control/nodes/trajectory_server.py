"""trajectory_server (node ``trajectory_planner``): serves /plan_trajectory.

Start state defaults to the latest /joint_states; joint or pose waypoints; method (default
ruckig); duration 0 = fastest within the scaled limits. The answer is a
trajectory_msgs/JointTrajectory with positions, velocities and accelerations at every sample and
header.stamp = 0 ("start now"), or an ErrorCode whose message names the field, joint or waypoint.
A request whose answer would hold more than `max_samples` samples (a long duration, a tiny
sample_period, or scalings that stretch the motion) is refused before any sample is computed.
"""
import array
import time

import numpy as np
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import PlanTrajectory
from builtin_interfaces.msg import Duration
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import TrajectoryRequest, plan_request
from arm_control.trajectory.records import JointState
from arm_ros.common import (
    ROBOT_PARAMETERS,
    JointStateError,
    LatestJointState,
    Parameter,
    declare_parameters,
    declare_robot,
    positions_from_joint_state,
    run_node,
)
from arm_ros.conversions import PoseError, transform_from_pose
from arm_ros.live_parameters import follow_parameters

PARAMETERS = ROBOT_PARAMETERS + (
    Parameter("default_sample_period", 0.01, "Sampling period when a request gives 0", "s", 1e-4, 10.0),
    Parameter("max_samples", 20_000, "Most samples one answer may hold (duration / sample_period + 1); "
              "a request that needs more is refused (INVALID_REQUEST, naming sample_period) before any "
              "is computed, so one call cannot hold the server or its memory", "", 2, 10_000_000),
)


class RequestError(ValueError):
    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


class TrajectoryPlanner(Node):
    def __init__(self):
        super().__init__("trajectory_planner")
        self.model = declare_robot(self)
        self.limits = JointLimits.from_model(self.model)
        self.on_parameters(vars(declare_parameters(self, PARAMETERS)))
        self.latest = LatestJointState(self, self.model)     # converted only when a request needs it
        self.create_service(PlanTrajectory, "plan_trajectory", self.on_plan)
        follow_parameters(self, PARAMETERS[len(ROBOT_PARAMETERS):], self.on_parameters)
        self.get_logger().info(f"{self.model.name}: serving /plan_trajectory")

    def on_parameters(self, values):
        self.default_period, self.max_samples = values["default_sample_period"], values["max_samples"]

    # ---- request → pure planner input ---------------------------------------------------
    def start_state(self, msg):
        if not msg.name:
            latest = self.latest.positions()
            if latest is None:
                raise RequestError(ErrorCode.START_STATE_INVALID,
                                   "start_state is empty and no /joint_states has been received yet")
            return JointState(*latest[1:])
        try:
            q = positions_from_joint_state(self.model, msg, "position", ignore_unknown=True)
            qd = (positions_from_joint_state(self.model, msg, "velocity", ignore_unknown=True)
                  if msg.velocity else None)
        except JointStateError as e:
            raise RequestError(ErrorCode.START_STATE_INVALID, f"start_state: {e}") from None
        return JointState(q, qd)

    def joint_waypoints(self, request):
        names = list(request.joint_names) or list(self.model.joint_names)
        if sorted(names) != sorted(self.model.joint_names):
            raise RequestError(ErrorCode.INVALID_REQUEST,
                               f"joint_names: must name each of {', '.join(self.model.joint_names)} once, "
                               f"got {', '.join(names)}")
        order = [names.index(n) for n in self.model.joint_names]
        waypoints = []
        for k, point in enumerate(request.joint_waypoints):
            if len(point.positions) != len(names):
                raise RequestError(ErrorCode.INVALID_REQUEST,
                                   f"joint_waypoints[{k}].positions: needs {len(names)} values, "
                                   f"got {len(point.positions)}")
            if point.time_from_start.sec or point.time_from_start.nanosec:
                raise RequestError(ErrorCode.INVALID_REQUEST,
                                   f"joint_waypoints[{k}].time_from_start: fixed waypoint timing is not "
                                   "supported yet; leave it 0 and use duration")
            waypoints.append(np.asarray(point.positions, dtype=float)[order])
        return np.array(waypoints).reshape(-1, self.model.n)

    def pose_waypoints(self, request):
        poses = []
        for k, pose in enumerate(request.pose_waypoints):
            frame = pose.header.frame_id
            try:
                B_G_T = transform_from_pose(pose.pose, f"pose_waypoints[{k}].pose")
            except PoseError as e:
                raise RequestError(ErrorCode.GOAL_STATE_INVALID, str(e)) from None
            if frame == "station":
                B_G_T = self.model.B_S_T @ B_G_T
            elif frame not in ("", "base", "link_0", self.model.base_frame):
                raise RequestError(ErrorCode.FRAME_TRANSFORM_FAILURE,
                                   f"pose_waypoints[{k}].header.frame_id: {frame!r} is not the base "
                                   f"({self.model.base_frame}) or the station frame")
            poses.append(B_G_T)
        return poses

    def on_plan(self, request, response):
        start_time = time.perf_counter()
        response.error_code.source = "trajectory_planner"
        method = request.method or "ruckig"
        try:
            start = self.start_state(request.start_state)
            if method == "cartesian_line":
                if request.joint_waypoints:
                    raise RequestError(ErrorCode.INVALID_REQUEST,
                                       "joint_waypoints: cartesian_line takes pose_waypoints only")
                waypoints = self.pose_waypoints(request)
            else:
                if request.pose_waypoints:
                    raise RequestError(ErrorCode.INVALID_REQUEST,
                                       f"pose_waypoints: method {method!r} takes joint_waypoints "
                                       "(use cartesian_line for poses)")
                waypoints = self.joint_waypoints(request)
            for field in ("velocity_scaling", "acceleration_scaling"):
                value = getattr(request, field)
                if not 0.0 <= value <= 1.0:
                    raise RequestError(ErrorCode.INVALID_REQUEST,
                                       f"{field}: must be in (0, 1] (0 = 1), got {value}")
        except RequestError as e:
            response.error_code.val = e.code
            response.error_code.message = response.message = str(e)
            return response
        result = plan_request(TrajectoryRequest(
            method, start, waypoints, self.limits, duration=request.duration,
            velocity_scaling=request.velocity_scaling or 1.0,
            acceleration_scaling=request.acceleration_scaling or 1.0,
            sample_period=request.sample_period or self.default_period, model=self.model,
            max_samples=self.max_samples))
        response.planning_time = time.perf_counter() - start_time
        response.error_code.val = getattr(ErrorCode, result.code, ErrorCode.FAILURE)
        response.error_code.message = response.message = result.message
        if result.success:
            response.trajectory = self.trajectory_message(result.samples, request.flat_samples)
            if request.flat_samples:
                response.samples = flat_samples(result.samples)
            response.duration = float(result.samples.duration)
        return response

    def trajectory_message(self, samples, names_only=False):
        trajectory = JointTrajectory()
        trajectory.joint_names = list(self.model.joint_names)   # header.stamp 0 = start now
        if not names_only:
            trajectory.points = joint_trajectory_points(samples.times, samples.positions,
                                                        samples.velocities, samples.accelerations)
        return trajectory


def flat_samples(samples):
    """The response's ``samples``: rows [t, q, qd, qdd] (N × (1 + 3n), row-major) as one array('d')."""
    return float64_block(np.column_stack((samples.times, samples.positions, samples.velocities,
                                          samples.accelerations)))


def float64_block(values):
    """`values` row-major as one array('d'): the type rclpy serialises a float64[] from in one block."""
    block = array.array("d")
    block.frombytes(np.ascontiguousarray(values, dtype=float).tobytes())
    return block


_POINT_SLOTS = {"_positions", "_velocities", "_accelerations", "_effort", "_time_from_start", "_check_fields"}
_FAST_POINTS = (set(JointTrajectoryPoint.__slots__) == _POINT_SLOTS
                and set(Duration.__slots__) == {"_sec", "_nanosec", "_check_fields"})


def joint_trajectory_points(times, positions, velocities, accelerations):
    """[JointTrajectoryPoint] of sampled (N,) times and (N, n) arrays, built fast.

    Measured (300 points): the message constructors' keyword checks and per-element list
    conversions cost more than planning. Each array is copied once into an ``array('d')`` (the
    type the messages hold, which rclpy serialises as one block) and sliced per point; when the
    generated classes have the slots this was written for, points are filled without their
    constructors (the values are the ones the setters would store; test_trajectory_server checks
    the result equals the constructor-built message), otherwise through the public setters.
    """
    times = np.asarray(times, dtype=float)
    sec = np.floor(times)
    nanosec = np.minimum(np.round((times - sec) * 1e9), 999_999_999).astype(np.int64).tolist()
    sec = sec.astype(np.int64).tolist()
    n = positions.shape[1] if positions.ndim == 2 else 0
    P, V, A = (float64_block(values) for values in (positions, velocities, accelerations))
    points = []
    if _FAST_POINTS:
        new_point, new_duration = JointTrajectoryPoint.__new__, Duration.__new__
        check = JointTrajectoryPoint()._check_fields          # the same flag the constructor sets
        for k in range(len(sec)):
            point = new_point(JointTrajectoryPoint)
            lo, hi = k * n, k * n + n
            point._positions, point._velocities, point._accelerations = P[lo:hi], V[lo:hi], A[lo:hi]
            point._effort = array.array("d")
            duration = new_duration(Duration)
            duration._sec, duration._nanosec, duration._check_fields = sec[k], nanosec[k], check
            point._time_from_start, point._check_fields = duration, check
            points.append(point)
        return points
    for k in range(len(sec)):
        lo, hi = k * n, k * n + n
        points.append(JointTrajectoryPoint(positions=P[lo:hi], velocities=V[lo:hi], accelerations=A[lo:hi],
                                           time_from_start=Duration(sec=sec[k], nanosec=nanosec[k])))
    return points


def main(args=None):
    run_node(TrajectoryPlanner, args, PARAMETERS)


if __name__ == "__main__":
    main()
