"""What clients ask of arm_controller besides trajectories (those are nodes/trajectory_action.py):
``~/set_mode`` (arm_interfaces/srv/SetControlMode, bumpless), ``~/cartesian_target``
(geometry_msgs/PoseStamped in {B}: a straight line there) and ``~/wrench_target``
(geometry_msgs/WrenchStamped: the force set-point in the constraint frame). Each is checked here,
outside the loop, and handed to it through its single-slot buffer; a refusal names the field."""
import numpy as np
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import SetControlMode
from geometry_msgs.msg import PoseStamped, WrenchStamped

from arm_control.control_loop import CartesianLine
from arm_control.nodes.arm_controller_parameters import CARTESIAN_MODES, FORCE_MODES, MODES
from arm_control.ros.driver_link import effort_mode_refusal
from arm_ros.conversions import PoseError, transform_from_pose, vector_from_wrench


class ControllerRequests:
    def __init__(self, node):
        self.node = node
        node.create_subscription(PoseStamped, "~/cartesian_target", self.on_cartesian_target, 10)
        node.create_subscription(WrenchStamped, "~/wrench_target", self.on_wrench_target, 10)
        node.create_service(SetControlMode, "~/set_mode", self.on_set_mode)

    def warn(self, message):
        self.node.get_logger().warn(message)

    def on_wrench_target(self, msg):
        wrench = vector_from_wrench(msg.wrench)
        if not np.isfinite(wrench).all():
            return self.warn(f"refused ~/wrench_target: not finite {wrench.tolist()}")
        self.node.loop.submit_wrench(wrench)

    def on_cartesian_target(self, msg):
        node = self.node
        if node.loop.mode not in CARTESIAN_MODES:
            return self.warn(f"refused ~/cartesian_target: mode {node.loop.mode}; "
                             f"~/set_mode one of {', '.join(CARTESIAN_MODES)}")
        if node.driver_refusal():
            return self.warn(f"refused ~/cartesian_target: {node.driver_refusal()}")
        try:
            T_goal = transform_from_pose(msg.pose)
        except PoseError as e:
            return self.warn(f"refused ~/cartesian_target: {e}")
        t = node.tolerance
        node.loop.submit_cartesian(CartesianLine(node.model, T_goal, t["cartesian_speed"],
                                                 t["cartesian_angular_speed"]))

    def on_set_mode(self, request, response):
        node, loop = self.node, self.node.loop
        response.previous_mode = loop.mode
        problem = self.mode_refusal(request)
        if not problem:
            axes = list(request.force_selection) or None
            R_B_C = None
            if request.mode in FORCE_MODES and loop.last_state is not None:
                frame = request.constraint_frame or "tool"
                R_B_C = (np.eye(3) if node.model.is_base_frame(frame)
                         else node.model.fk(loop.last_state.q, frame=frame)[:3, :3])
            node.need_wrench(request.mode)
            loop.submit_mode(request.mode, node.make_controller(request.mode, axes), R_B_C)
            node.get_logger().info(f"mode {response.previous_mode} -> {request.mode}")
        response.success = not problem
        response.error_code = ErrorCode(val=ErrorCode.SUCCESS if not problem else ErrorCode.INVALID_REQUEST,
                                        message=problem, source="arm_controller")
        response.message = problem or f"mode {request.mode} (bumpless: holding the measured state)"
        return response

    def mode_refusal(self, request):
        node = self.node
        if request.mode not in MODES:
            return f"mode: {request.mode!r} is not one of {', '.join(MODES)}"
        interface = node.link.interface
        if interface is not None and effort_mode_refusal(request.mode, interface):
            return f"mode: {effort_mode_refusal(request.mode, interface)}"
        if len(request.force_selection) not in (0, 6) or any(v > 1 for v in request.force_selection):
            return f"force_selection: 6 values of 0 or 1 (or none), got {list(request.force_selection)}"
        frame = request.constraint_frame
        if frame and frame not in ("tool",) and not node.model.is_base_frame(frame) \
                and frame not in node.model.frame_names:
            return f"constraint_frame: unknown frame {frame!r}"
        if request.mode in FORCE_MODES and request.force_selection:
            return node.gain_parameters.check(request.mode, {}, request.force_selection)
        return ""
