"""fk_publisher (node ``forward_kinematics``): the arm's poses and twist from /joint_states.

On every /joint_states carrying the chain: /tool_pose (PoseStamped), /tool_twist (TwistStamped,
J(q) q̇ of the tool origin in the base frame; only when the message carries velocities),
/link_poses (PoseArray of link_0 … link_n), and /tf (one tf2_msgs/TFMessage: every movable joint's
parent link → child link, stamped with the joint state's stamp), as robot_state_publisher does.
/tf covers the whole URDF: the chain's joints, and the movable joints off the chain (a gripper's
fingers: their newest positions received, by name, in this message or an earlier one; mimic
joints from their master); a message of off-chain joints alone (a separate gripper driver)
publishes their transforms only. Once at start-up: /tf_static (every fixed joint of the URDF) and
/robot_description (std_msgs/String), both transient local: the URDF the robot came from, or
``RobotModel.to_urdf()`` of a robot YAML file.
Serves /compute_fk. Every name but /tf and /tf_static is relative (the node's namespace moves it);
``frame_prefix`` prefixes the frame ids of /tf, /tf_static and the topics' headers, as
robot_state_publisher's does (the services speak the model's own frame names). A joint state
with joints the URDF does not have, a chain carried in part, NaN or wrong lengths gets a
throttled warning and no output.
"""
import math
import time

import numpy as np
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK
from geometry_msgs.msg import PoseArray, PoseStamped, TransformStamped, TwistStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from arm_kinematics.pinocchio_model import KinematicsBackend
from arm_kinematics.tf_tree import TransformTree
from arm_kinematics.transforms import inverse_transform
from arm_kinematics.whole_joint_states import JointStatesError, WholeJointStates, joint_states_callback
from arm_ros.common import (
    FRAME_PREFIX,
    LATCHED,
    RELIABLE,
    RELIABLE_PUBLISHER,
    ROBOT_PARAMETERS,
    Parameter,
    declare_parameters,
    declare_robot,
    run_node,
)
from arm_ros.conversions import (
    pose_from_transform,
    pose_from_xyz_quat_xyzw,
    twist_from_vector,
    xyz_quat_xyzw_from_transform,
)
from arm_ros.live_parameters import follow_parameters

# tf2_ros' broadcaster QoS: /tf keep-last 100 reliable; /tf_static one latched message.
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

# The rows a user may set at run time; the robot and frame_prefix are fixed.
RUN_TIME_PARAMETERS = (
    Parameter("publish_link_poses", True, "Publish link_poses (every link frame) on each joint state"),
    Parameter("max_rate", 0.0, "Most tool_pose, tool_twist, link_poses and /tf updates per second "
              "(robot_state_publisher's publish_frequency); 0 = one per joint_states message. A "
              "state skipped costs only its reading: at a 1 kHz driver, 100 frees most of this "
              "node's CPU", "Hz", 0.0, 10000.0),
)
PARAMETERS = ROBOT_PARAMETERS + (FRAME_PREFIX,) + RUN_TIME_PARAMETERS


class ForwardKinematics(Node):
    def __init__(self):
        super().__init__("forward_kinematics")
        self.model = declare_robot(self)     # also sets self.robot_urdf
        self.backend = KinematicsBackend(self.model)    # Pinocchio: the fast single-call path
        p = declare_parameters(self, PARAMETERS)
        prefix, self.last_update = p.frame_prefix, -math.inf
        self.on_parameters(vars(p))
        self.base_frame_id = prefix + self.model.base_frame
        self.frame_names = frozenset(self.model.frame_names)
        self.pose_pub = self.create_publisher(PoseStamped, "tool_pose", RELIABLE_PUBLISHER)
        self.twist_pub = self.create_publisher(TwistStamped, "tool_twist", RELIABLE_PUBLISHER)
        self.links_pub = self.create_publisher(PoseArray, "link_poses", RELIABLE_PUBLISHER)
        self.tf_pub = self.create_publisher(TFMessage, "/tf", TF_QOS)
        self.tf_static_pub = self.create_publisher(TFMessage, "/tf_static", LATCHED)
        self.description_pub = self.create_publisher(String, "robot_description", LATCHED)
        self.description_pub.publish(String(data=self.robot_urdf))
        self.tree = TransformTree(self.robot_urdf, self.model.joint_names, prefix)
        now = self.get_clock().now().to_msg()
        self.tf_static_pub.publish(TFMessage(transforms=[
            transform_stamped(now, parent, child, T) for parent, child, T in self.tree.static_transforms()]))
        self.latest_q = None
        self.states = WholeJointStates(self.model.joint_names, self.tree.off_chain_names)
        self.create_subscription(JointState, "joint_states", joint_states_callback(
            self.states, self.on_joint_states, self.warn_throttled), RELIABLE)
        self.create_service(ComputeFK, "compute_fk", self.on_compute_fk)
        follow_parameters(self, RUN_TIME_PARAMETERS, self.on_parameters)
        self.get_logger().info(f"{self.model.name}: publishing /tf, /tf_static, tool_pose, tool_twist, "
                               f"link_poses in {self.get_namespace()}"
                               + (f", frames prefixed {prefix!r}" if prefix else ""))

    def on_parameters(self, values):
        self.publish_link_poses = values["publish_link_poses"]
        self.min_period = 1.0 / values["max_rate"] if values["max_rate"] > 0 else 0.0

    # ---- topics -------------------------------------------------------------------------
    def warn_throttled(self, text):
        self.get_logger().warn(text, throttle_duration_sec=2.0)

    def on_joint_states(self, msg, q, qd):
        if q is not None:
            self.on_joint_state(msg, q, qd)
        elif self.tree.off_chain:        # off-chain joints alone: their transforms only
            self.tf_pub.publish(TFMessage(transforms=self.transforms(msg.header.stamp, [])))

    def transforms(self, stamp, chain):
        """TransformStamped of `chain` (parent, child, T) and of the off-chain joints known."""
        off = (self.tree.off_chain_transforms(self.states.positions, self.latest_q)
               if self.tree.off_chain else [])
        return [transform_stamped(stamp, parent, child, T) for parent, child, T in chain + off]

    def on_joint_state(self, msg, q, qd):
        self.latest_q = q
        if self.min_period:
            now = time.monotonic()
            if now - self.last_update < self.min_period:
                return
            self.last_update = now
        tool = PoseStamped()
        tool.header.stamp, tool.header.frame_id = msg.header.stamp, self.base_frame_id
        tool.pose = pose_from_xyz_quat_xyzw(self.backend.tool_pose_xyz_quat_xyzw(q))
        self.pose_pub.publish(tool)
        if qd is not None:
            twist = TwistStamped()
            twist.header = tool.header
            twist.twist = twist_from_vector(self.backend.tool_twist(q, qd))
            self.twist_pub.publish(twist)
        if self.publish_link_poses:
            links = PoseArray()
            links.header = tool.header
            links.poses = [pose_from_transform(T) for T in self.backend.link_poses(q)]
            self.links_pub.publish(links)
        self.tf_pub.publish(TFMessage(transforms=self.transforms(msg.header.stamp,
                                                                 self.tree.moving_transforms(q))))

    # ---- service ------------------------------------------------------------------------
    def on_compute_fk(self, request, response):
        response.error_code.source = "forward_kinematics"
        response.joint_names = list(self.model.joint_names)

        def fail(code, message):
            response.error_code.val, response.error_code.message = code, message
            response.message = message
            return response

        if request.robot_state.name:
            state = request.robot_state      # MoveIt's carries the whole robot: the chain is read
            try:
                q, _ = WholeJointStates(self.model.joint_names, self.tree.off_chain_names).read(
                    state.name, state.position)
            except JointStatesError as e:
                return fail(ErrorCode.INVALID_ROBOT_STATE, f"robot_state: {e}")
            if q is None:
                return fail(ErrorCode.INVALID_ROBOT_STATE, "robot_state: missing joint(s) "
                            f"{', '.join(self.model.joint_names)} in position")
        elif self.latest_q is not None:
            q = self.latest_q
        else:
            return fail(ErrorCode.INVALID_ROBOT_STATE,
                        "robot_state is empty and no /joint_states has been received yet")
        names = list(request.fk_link_names) or ["tool"]
        frame_id = request.frame_id or "base"
        for k, name in enumerate(names):      # every name checked before any work is done
            if name not in self.frame_names:
                return fail(ErrorCode.INVALID_LINK_NAME, f"fk_link_names[{k}]: unknown frame {name!r} "
                            f"(known: {', '.join(self.model.frame_names)})")
            if request.compute_jacobian and name == "station":
                # {S} is fixed to the base, not to a link: no joint moves it, so it has no
                # Jacobian of its own (its twist is zero whatever q̇ is)
                return fail(ErrorCode.INVALID_LINK_NAME,
                            f"fk_link_names[{k}]: 'station' is not attached to a link and has no "
                            "Jacobian; ask for it with compute_jacobian false, or for a link frame")
        if frame_id not in self.frame_names:
            return fail(ErrorCode.FRAME_TRANSFORM_FAILURE, f"frame_id: unknown frame {frame_id!r} "
                        f"(known: {', '.join(self.model.frame_names)})")
        frames = self.model.link_frames(q)
        F_B_T = (None if self.model.is_base_frame(frame_id)
                 else inverse_transform(self.model.frame_transform(frames, frame_id)))
        stamp = self.get_clock().now().to_msg()
        header_frame = request.frame_id or self.model.base_frame
        poses, jacobians = [], []
        for name in names:
            pose = PoseStamped()
            pose.header.stamp, pose.header.frame_id = stamp, header_frame
            B_X_T = self.model.frame_transform(frames, name)
            pose.pose = pose_from_transform(B_X_T if F_B_T is None else F_B_T @ B_X_T)
            poses.append(pose)
            if request.compute_jacobian:
                try:
                    jacobians.append(self.model.jacobian(q, frame=frame_id, tip=name))
                except ValueError as e:     # names were checked above: a model that refuses still
                    return fail(ErrorCode.INVALID_LINK_NAME, f"fk_link_names: {name!r}: {e}")
        response.pose_stamped = poses
        response.fk_link_names = names
        if jacobians:
            response.jacobians = np.concatenate([J.ravel() for J in jacobians]).tolist()
        response.error_code.val = ErrorCode.SUCCESS
        return response


def transform_stamped(stamp, parent, child, T):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    p, o = t.transform.translation, t.transform.rotation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = xyz_quat_xyzw_from_transform(T)
    return t


def main(args=None):
    run_node(ForwardKinematics, args, PARAMETERS)


if __name__ == "__main__":
    main()
