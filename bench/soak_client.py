"""The soak's ROS client: the stream of goals, and the suite's latched statuses.

Light on purpose: it subscribes only the latched ~/status topics (the suite's 2,000 messages/s
are the recorder's to take, not a Python client's), calls /compute_fk, /compute_ik and
/plan_trajectory, and sends each plan to ~/follow_joint_trajectory, waiting for the result.
"""
import time

import rclpy
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK, ComputeIK, PlanTrajectory
from control_msgs.action import FollowJointTrajectory
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from arm_control.demo.client import DemoClient, DemoError
from arm_ros.common import LATCHED

SoakError = DemoError       # what spin_until and call raise (a node died, a call timed out)
STATUSES = ("/sim_driver/status", "/arm_controller/status", "/bag_recorder/status")


class SoakClient:
    def __init__(self, domain_id, alive):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("arm_soak", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.alive = alive
        self.status = {}
        for topic in STATUSES:
            self.node.create_subscription(DiagnosticStatus, topic,
                                          lambda m, t=topic: self.status.__setitem__(t, m), LATCHED)
        self.action = ActionClient(self.node, FollowJointTrajectory,
                                   "/arm_controller/follow_joint_trajectory")
        self.clients = {}

    def values(self, topic):
        msg = self.status.get(topic)
        return {kv.key: kv.value for kv in msg.values} if msg else {}

    # The demo client's waiting and service calls (a call resent after silence: a response lost
    # right after discovery, ros2/rmw_fastrtps#467), on this lighter node: they need only
    # node, executor, clients, action, context and alive.
    close = DemoClient.close
    spin_until = DemoClient.spin_until
    call = DemoClient.call
    pause = DemoClient.pause

    def follow(self, trajectory, timeout):
        self.spin_until(self.action.server_is_ready, 60.0, "the follow_joint_trajectory action server")
        sent = self.action.send_goal_async(FollowJointTrajectory.Goal(trajectory=trajectory))
        self.spin_until(sent.done, 60.0, "the goal to be accepted")
        handle = sent.result()
        if not handle.accepted:
            return None
        result = handle.get_result_async()
        self.spin_until(result.done, timeout, "the result of a goal")
        return result.result().result


class GoalStream:
    """Goals round `poses` (joint positions): FK → IK (seeded at the pose) → plan → follow."""

    def __init__(self, client, model, poses, sample_period):
        self.client, self.model, self.poses, self.sample_period = client, model, poses, sample_period
        self.at = poses[0]           # the driver starts at the first pose
        self.sent, self.outcomes, self.seconds = 0, {}, []

    def state(self, q):
        return JointState(name=list(self.model.joint_names), position=[float(v) for v in q])

    def one(self):
        """The next goal, to its result; records the outcome ('SUCCESSFUL', a refusal, a code)."""
        target = self.poses[(self.sent + 1) % len(self.poses)]
        method = ("ruckig", "lspb")[self.sent % 2]
        started = time.monotonic()
        c = self.client
        fk = c.call(ComputeFK, "/compute_fk", ComputeFK.Request(robot_state=self.state(target),
                                                                fk_link_names=["tool"]))
        outcome = self._check("compute_fk", fk)
        if not outcome:
            ik = c.call(ComputeIK, "/compute_ik", ComputeIK.Request(
                target=PoseStamped(pose=fk.pose_stamped[0].pose), seed=self.state(target)))
            outcome = self._check("compute_ik", ik)
        if not outcome:
            request = PlanTrajectory.Request(
                start_state=self.state(self.at), method=method, velocity_scaling=0.6,
                acceleration_scaling=0.6, sample_period=self.sample_period,
                joint_waypoints=[JointTrajectoryPoint(positions=list(ik.solution.position))])
            planned = c.call(PlanTrajectory, "/plan_trajectory", request)
            outcome = self._check("plan_trajectory", planned)
        if not outcome:
            result = c.follow(planned.trajectory, timeout=120.0 + 100.0 * planned.duration)
            outcome = ("goal rejected" if result is None else
                       "SUCCESSFUL" if result.error_code == 0 else f"action error {result.error_code}")
            if result is not None and result.error_code == 0:
                self.at = list(ik.solution.position)
        self.sent += 1
        self.outcomes[outcome] = self.outcomes.get(outcome, 0) + 1
        self.seconds.append(time.monotonic() - started)
        return outcome

    @staticmethod
    def _check(service, response):
        code = response.error_code.val
        return "" if code == ErrorCode.SUCCESS else f"{service} error {code}: {response.message}"
