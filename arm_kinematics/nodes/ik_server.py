"""ik_server (node ``inverse_kinematics``): serves /compute_ik (arm_interfaces/srv/ComputeIK).

The goal's header.frame_id may be the base frame (empty), the station {S} (F14), or any model
frame (then the latest /joint_states places it). The seed defaults to the latest /joint_states,
else mid-limits. Every failure is an ErrorCode with a message naming the field.
"""
import time

from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeIK
from rclpy.node import Node

from arm_kinematics.ik import solve_ik
from arm_kinematics.nodes.conversions import PoseError, joint_state_message, transform_from_pose
from arm_kinematics.nodes.ros_common import (
    ROBOT_PARAMETERS,
    JointStateError,
    Parameter,
    declare_parameters,
    declare_robot,
    positions_from_joint_state,
    run_node,
    subscribe_joint_states,
)

SOLVERS = ("auto", "analytic", "numeric")
STATUS_CODES = {"SUCCESS": ErrorCode.SUCCESS, "NO_IK_SOLUTION": ErrorCode.NO_IK_SOLUTION,
                "TIMED_OUT": ErrorCode.TIMED_OUT}
PARAMETERS = ROBOT_PARAMETERS + (
    Parameter("default_timeout", 0.005, "Solve budget when a request's timeout is 0", "s", 1e-6, 60.0),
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
        self.default_timeout = p.default_timeout
        self.position_tolerance, self.orientation_tolerance = p.position_tolerance, p.orientation_tolerance
        self.latest_q = None
        mid = 0.5 * (self.model.lower + self.model.upper)
        solve_ik(self.model, self.model.fk(mid), seed=mid)   # first call builds caches: not in a request
        subscribe_joint_states(self, self.model, self.on_joint_state)
        self.create_service(ComputeIK, "/compute_ik", self.on_compute_ik)
        self.get_logger().info(f"{self.model.name}: serving /compute_ik")

    def on_joint_state(self, msg, q, qd):
        self.latest_q = q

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
                seed = positions_from_joint_state(self.model, request.seed, "position")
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
            response.solution = joint_state_message(self.model.joint_names, result.q, stamp=stamp)
            if request.all_solutions:
                response.solutions = [joint_state_message(self.model.joint_names, q, stamp=stamp)
                                      for q in result.solutions]
            response.error_code.val = ErrorCode.SUCCESS
            response.solve_time = time.perf_counter() - start
            return response
        code = STATUS_CODES.get(result.status, ErrorCode.FAILURE)
        return fail(code, result.message or result.status)


def main(args=None):
    run_node(InverseKinematics, args, PARAMETERS)


if __name__ == "__main__":
    main()
