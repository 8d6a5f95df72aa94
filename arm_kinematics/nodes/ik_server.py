"""ik_server (node ``inverse_kinematics``): serves /compute_ik (arm_interfaces/srv/ComputeIK).

The goal's header.frame_id may be the base frame (empty), the station {S} (F14), or any model
frame (then the latest /joint_states places it). The seed defaults to the latest /joint_states,
else mid-limits. Every failure is an ErrorCode with a message naming the field.

The server bounds its own work per call: a request's timeout above the `max_timeout` parameter
is cut to it (the response message says so), and `all_solutions` is refused (INVALID_REQUEST)
for a frame that more than six joints move: a redundant arm's solutions of one pose form a
continuous self-motion set, so "all of them" is no finite list, and a numeric search that
collects distinct ones only stops at its deadline (92 "solutions" in 337 ms on a 7-joint arm,
issue 20). The closed forms (up to 8 solutions of a 6R arm) and the numeric search of an arm
of six joints or fewer still return every solution they find.
"""
import time

from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeIK
from rclpy.node import Node
from sensor_msgs.msg import JointState

from arm_kinematics.ik import solve_ik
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

SOLVERS = ("auto", "analytic", "numeric")
STATUS_CODES = {"SUCCESS": ErrorCode.SUCCESS, "NO_IK_SOLUTION": ErrorCode.NO_IK_SOLUTION,
                "TIMED_OUT": ErrorCode.TIMED_OUT}
PARAMETERS = ROBOT_PARAMETERS + (
    Parameter("default_timeout", 0.005, "Solve budget when a request's timeout is 0 (at most "
              "max_timeout)", "s", 1e-6, 60.0),
    Parameter("max_timeout", 0.25, "Cap on a request's timeout: the longest one call may keep the "
              "server (callers queue behind it); a capped request says so in its message", "s",
              1e-6, 60.0),
    Parameter("position_tolerance", 1e-5, "Accepted position error when a request gives 0", "m",
              1e-12, 1.0),
    Parameter("orientation_tolerance", 1e-5, "Accepted orientation error when a request gives 0",
              "rad", 1e-12, 3.2),
)


class InverseKinematics(Node):
    def __init__(self):
        super().__init__("inverse_kinematics")
        self.model = declare_robot(self)
        p = declare_parameters(self, PARAMETERS)
        reason = timeouts_problem(vars(p))
        if reason:
            raise ValueError(reason)
        self.on_parameters(vars(p))
        # joints that move each placeable frame: more than a pose's six make the set of
        # solutions a continuum (self-motion), which all_solutions cannot list
        self.moving_joints = {name: self.model.frame_link(name)[0] for name in self.model.frame_names
                              if name != "station"}
        self.latest = LatestJointState(self, self.model)     # converted only when a request needs it
        mid = 0.5 * (self.model.lower + self.model.upper)
        solve_ik(self.model, self.model.fk(mid), seed=mid)   # first call builds caches: not in a request
        self.create_service(ComputeIK, "compute_ik", self.on_compute_ik)
        follow_parameters(self, PARAMETERS[len(ROBOT_PARAMETERS):], self.on_parameters, timeouts_problem)
        self.get_logger().info(f"{self.model.name}: serving /compute_ik")

    def on_parameters(self, values):
        self.default_timeout, self.max_timeout = values["default_timeout"], values["max_timeout"]
        self.position_tolerance = values["position_tolerance"]
        self.orientation_tolerance = values["orientation_tolerance"]

    @property
    def latest_q(self):
        """q of the newest usable /joint_states (None before the first)."""
        latest = self.latest.positions()
        return None if latest is None else latest[1]

    def goal_in_base(self, target):
        """^B_G T of the request's goal, or raise LookupError naming header.frame_id."""
        B_G_T = transform_from_pose(target.pose, "target.pose")
        frame = target.header.frame_id
        if frame in ("", "base", self.model.base_frame, "link_0"):
            return B_G_T
        if frame == "station":
            return self.model.B_S_T @ B_G_T
        if frame not in self.model.frame_names:
            raise LookupError(f"target.header.frame_id: unknown frame {frame!r} "
                              f"(known: {', '.join(self.model.frame_names)})")
        if self.latest_q is None:
            raise LookupError(f"target.header.frame_id {frame!r} moves with the arm and no "
                              "/joint_states has been received to place it")
        return self.model.fk(self.latest_q, frame) @ B_G_T

    def on_compute_ik(self, request, response):
        start = time.perf_counter()
        response.error_code.source = "inverse_kinematics"

        def fail(code, message):
            response.error_code.val = code
            response.error_code.message = response.message = message
            response.solve_time = time.perf_counter() - start
            return response

        try:
            B_G_T = self.goal_in_base(request.target)
        except PoseError as e:
            return fail(ErrorCode.GOAL_STATE_INVALID, str(e))
        except LookupError as e:
            return fail(ErrorCode.FRAME_TRANSFORM_FAILURE, str(e))
        tip = request.tip_frame or "tool"
        if tip not in self.model.frame_names or tip in ("station", "link_0", "base", self.model.base_frame):
            return fail(ErrorCode.INVALID_LINK_NAME,
                        f"tip_frame: {tip!r} is not a frame the arm can place "
                        f"(use tool, wrist or link_1 … link_{self.model.n})")
        if request.seed.name:
            try:
                seed = positions_from_joint_state(self.model, request.seed, "position",
                                                  ignore_unknown=True)   # a whole robot state
            except JointStateError as e:
                return fail(ErrorCode.INVALID_ROBOT_STATE, f"seed: {e}")
        else:
            seed = self.latest_q
        solver = request.solver or "auto"
        if solver not in SOLVERS:
            return fail(ErrorCode.INVALID_REQUEST,
                        f"solver: must be one of {', '.join(SOLVERS)}, got {solver!r}")
        timeout = request.timeout.sec + request.timeout.nanosec * 1e-9
        if timeout < 0:
            return fail(ErrorCode.INVALID_REQUEST, f"timeout: must be >= 0, got {timeout} s")
        moving = self.moving_joints[tip]
        if request.all_solutions and moving > 6:
            return fail(ErrorCode.INVALID_REQUEST,
                        redundant_all_solutions_message(self.model.name, tip, moving))
        note = ""
        if timeout > self.max_timeout:
            note = f"timeout: {timeout:g} s capped to max_timeout {self.max_timeout:g} s"
            timeout = self.max_timeout
        try:
            result = solve_ik(
                self.model, B_G_T, seed=seed, all_solutions=request.all_solutions, solver=solver,
                timeout=timeout or self.default_timeout, tip=tip,
                position_tolerance=request.position_tolerance or self.position_tolerance,
                orientation_tolerance=request.orientation_tolerance or self.orientation_tolerance)
        except ValueError as e:
            return fail(ErrorCode.INVALID_REQUEST, str(e))
        response.solver_used = result.solver_used
        response.position_error = float(result.position_error)
        response.orientation_error = float(result.orientation_error)
        if result.success:
            stamp = self.get_clock().now().to_msg()
            names = self.model.joint_names
            fill_joint_state(response.solution, names, result.q, stamp)
            if request.all_solutions:
                response.solutions = [fill_joint_state(JointState(), names, q, stamp)
                                      for q in result.solutions]
            response.error_code.val = ErrorCode.SUCCESS
            response.error_code.message = response.message = note
            response.solve_time = time.perf_counter() - start
            return response
        code = STATUS_CODES.get(result.status, ErrorCode.FAILURE)
        message = result.message or result.status
        return fail(code, f"{message}; {note}" if note else message)


def timeouts_problem(values):
    """The reason to refuse a default_timeout above max_timeout (it could never act), or None."""
    if values["default_timeout"] > values["max_timeout"]:
        return (f"default_timeout: {values['default_timeout']:g} s is above max_timeout "
                f"{values['max_timeout']:g} s")
    return None


def redundant_all_solutions_message(robot, tip, moving):
    return (f"all_solutions: {moving} joints of {robot} move {tip!r}, more than a pose's 6 degrees of "
            "freedom: its solutions form a continuous self-motion set, not a finite list; ask for one "
            "solution (all_solutions false) with a seed near the one you want")


def fill_joint_state(msg, names, q, stamp):
    """`msg` (a JointState) filled with positions `q` by `names`: the message's own fields set
    directly (its constructor's keyword checks cost more than the solve)."""
    msg.header.stamp = stamp
    msg.name = names
    msg.position = q.tolist()
    return msg


def main(args=None):
    run_node(InverseKinematics, args, PARAMETERS)


if __name__ == "__main__":
    main()
