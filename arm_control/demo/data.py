"""What the demo's figures are computed from: the suite's streams by stamp. Filled live by the
demo client (which, on a loaded machine, may miss messages: rclpy cannot take 2,000 messages/s
here and the publishers keep only 10) and, for the final verdicts, from the bag after the run
(bag_recorder takes every message; the bag step checks that nothing the client saw is missing)."""
import numpy as np
from arm_interfaces.msg import ControllerState
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from arm_control.bag.reader import BagReader
from arm_ros.conversions import transform_from_pose, vector_from_wrench

CONTROLLER = "/arm_controller"
TOPICS = {"/joint_states": JointState, "/ft_sensor/wrench": WrenchStamped, "/tool_pose": PoseStamped,
          f"{CONTROLLER}/controller_state": ControllerState}


def seconds(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def nanoseconds(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Recording:
    def __init__(self):
        self.states = []            # (t, q, qd), in arrival order
        self.wrenches = {}          # stamp (ns) -> wrench_T [f; n] (tool on environment, in {T})
        self.tool_poses = {}        # stamp (ns) -> /tool_pose message
        self.controller_states = []
        self.stamps = {topic: set() for topic in TOPICS}   # stamps (ns) received per topic
        self.add = dict(zip(TOPICS, (self.add_state, self.add_wrench, self.add_tool_pose,
                                     self.add_controller_state), strict=True))

    @classmethod
    def from_bag(cls, path):
        """The counted topics of a bag (BagError if it cannot be read)."""
        recording = cls()
        with BagReader(path) as reader:
            for topic, data, _, _ in reader.messages(topics=list(TOPICS)):
                recording.add[topic](deserialize_message(data, TOPICS[topic]))
        recording.states.sort(key=lambda s: s[0])
        recording.controller_states.sort(key=lambda s: nanoseconds(s.header.stamp))
        return recording

    def add_state(self, msg):
        self.stamps["/joint_states"].add(nanoseconds(msg.header.stamp))
        self.states.append((seconds(msg.header.stamp), np.array(msg.position), np.array(msg.velocity)))

    def add_wrench(self, msg):
        self.stamps["/ft_sensor/wrench"].add(nanoseconds(msg.header.stamp))
        self.wrenches[nanoseconds(msg.header.stamp)] = vector_from_wrench(msg.wrench)

    def add_tool_pose(self, msg):
        self.stamps["/tool_pose"].add(nanoseconds(msg.header.stamp))
        self.tool_poses[nanoseconds(msg.header.stamp)] = msg

    def last_stamp(self, topic):
        """The newest stamp (ns) received on `topic`, 0 if none."""
        return max(self.stamps[topic], default=0)

    def add_controller_state(self, msg):
        self.stamps[f"{CONTROLLER}/controller_state"].add(nanoseconds(msg.header.stamp))
        self.controller_states.append(msg)

    @property
    def now(self):
        """Simulated time of the latest /joint_states (s)."""
        return self.states[-1][0] if self.states else 0.0

    @property
    def q(self):
        return self.states[-1][1]

    def between(self, records, t0, t1, key=lambda r: r[0]):
        return [r for r in records if t0 - 1e-9 <= key(r) <= t1 + 1e-9]

    def controller_states_between(self, t0, t1):
        return self.between(self.controller_states, t0, t1, key=lambda s: seconds(s.header.stamp))

    def wrench_at(self, t):
        return self.wrenches.get(int(round(t * 1e9)))

    def tool_pose_at(self, t):
        msg = self.tool_poses.get(int(round(t * 1e9)))
        return None if msg is None else transform_from_pose(msg.pose)

    def tool_path(self):
        """(t, xyz) of every /tool_pose, in stamp order."""
        stamps = sorted(self.tool_poses)
        xyz = [[p.x, p.y, p.z] for p in (self.tool_poses[s].pose.position for s in stamps)]
        return np.array(stamps) * 1e-9, np.array(xyz).reshape(-1, 3)
