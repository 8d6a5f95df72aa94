"""robot_markers (node ``robot_markers``): the arm as a visualization_msgs/MarkerArray.

On /joint_states (at most max_rate times a second) publishes robot_markers in the base frame
{B}: spheres at the link frame origins, cylinders between them and an x-y-z triad (red, green,
blue) at the tool frame {T}, so RViz and Foxglove show the arm of any robot file without meshes.
Geometry: arm_kinematics.markers (pure). The chain is drawn; a whole robot's /joint_states (the
chain and the joints off it, e.g. a gripper's fingers) are read as fk_publisher reads them.
"""
import time
from types import SimpleNamespace

from rclpy.node import Node
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from arm_kinematics.markers import arm_primitives
from arm_kinematics.robot_tree import tree_from_urdf
from arm_kinematics.whole_joint_states import WholeJointStates, joint_states_callback
from arm_ros.common import (
    FRAME_PREFIX,
    RELIABLE,
    ROBOT_PARAMETERS,
    Parameter,
    declare_parameters,
    declare_robot,
    run_node,
)
from arm_ros.conversions import pose_from_transform
from arm_ros.live_parameters import follow_parameters

# The rows a user may set at run time (sizes and rate); the robot and frame_prefix are fixed.
RUN_TIME_PARAMETERS = (
    Parameter("link_radius", 0.02, "Radius of the link cylinders", "m", 1e-4, 1.0),
    Parameter("joint_radius", 0.035, "Radius of the spheres at the link frame origins", "m", 1e-4, 1.0),
    Parameter("triad_length", 0.1, "Length of the tool triad's arrows", "m", 1e-4, 10.0),
    Parameter("max_rate", 30.0, "Most MarkerArrays per second; 0 = one per /joint_states", "Hz",
              0.0, 1000.0),
)
PARAMETERS = ROBOT_PARAMETERS + (FRAME_PREFIX,) + RUN_TIME_PARAMETERS
KINDS = {"sphere": Marker.SPHERE, "cylinder": Marker.CYLINDER, "arrow": Marker.ARROW}


class RobotMarkers(Node):
    def __init__(self):
        super().__init__("robot_markers")
        self.model = declare_robot(self)
        p = vars(declare_parameters(self, PARAMETERS))
        self.frame_id = p.pop("frame_prefix") + self.model.base_frame
        self.on_parameters(p)
        self.last = -float("inf")
        # Keep-last 10: a viewer wants the newest arm, and a MarkerArray is large (no 1,000-deep history).
        self.pub = self.create_publisher(MarkerArray, "robot_markers", RELIABLE)
        off_chain = [j.name for j in tree_from_urdf(self.robot_urdf).off_chain(self.model.joint_names)]
        states = WholeJointStates(self.model.joint_names, off_chain)
        def warn(text):
            self.get_logger().warn(text, throttle_duration_sec=2.0)
        self.create_subscription(JointState, "joint_states",
                                 joint_states_callback(states, self.on_joint_state, warn), RELIABLE)
        follow_parameters(self, RUN_TIME_PARAMETERS, self.on_parameters)
        self.get_logger().info(f"{self.model.name}: publishing robot_markers in {self.get_namespace()}")

    def on_parameters(self, values):
        """Sizes and rate, at start-up and whenever they are set at run time."""
        self.p = SimpleNamespace(**values)
        self.min_period = 1.0 / self.p.max_rate if self.p.max_rate > 0 else 0.0

    def on_joint_state(self, msg, q, qd):
        now = time.monotonic()
        if q is None or now - self.last < self.min_period:
            return
        self.last = now
        counts = {}
        # DELETEALL first: a segment that vanishes (a prismatic joint at 0) leaves no stale cylinder.
        clear = Marker(action=Marker.DELETEALL)
        clear.header.stamp, clear.header.frame_id = msg.header.stamp, self.frame_id
        markers = MarkerArray(markers=[clear])
        for prim in arm_primitives(self.model, q, self.p.link_radius, self.p.joint_radius,
                                   self.p.triad_length):
            m = Marker(ns=prim.namespace, id=counts.setdefault(prim.namespace, 0),
                       type=KINDS[prim.kind], action=Marker.ADD)
            counts[prim.namespace] += 1
            m.header.stamp, m.header.frame_id = msg.header.stamp, self.frame_id
            m.pose = pose_from_transform(prim.B_P_T)
            m.scale.x, m.scale.y, m.scale.z = (float(v) for v in prim.scale_xyz)
            m.color.r, m.color.g, m.color.b, m.color.a = prim.rgba
            markers.markers.append(m)
        self.pub.publish(markers)


def main(args=None):
    run_node(RobotMarkers, args, PARAMETERS)


if __name__ == "__main__":
    main()
