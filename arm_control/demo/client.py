"""The demo's ROS client: one rclpy node that watches the suite's topics and calls its interfaces.

It keeps what it receives of /joint_states, /ft_sensor/wrench, /tool_pose and ~/controller_state
(a Recording: the live progress lines, and the stamps checked against the bag) and waits in
*simulated* time (the stamps of /joint_states: the driver's clock in lockstep), so the script is
the same on a slow machine. Own context and executor, shut down in close(): nothing is left for
rclpy's global executor to complain about at exit.
"""
import time

import numpy as np
import rclpy
from arm_interfaces.msg import ControllerState
from arm_interfaces.srv import SetControlMode
from control_msgs.action import FollowJointTrajectory
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from arm_control.demo.data import CONTROLLER, TOPICS, Recording, nanoseconds, seconds
from arm_ros.common import RELIABLE

# The topics whose every message the demo counts, to compare with what the bag holds.
COUNTED = tuple(TOPICS)


class DemoError(RuntimeError):
    """A step could not run (a node died, an interface did not answer): the demo stops."""


class DemoClient(Recording):
    def __init__(self, domain_id, alive, progress):
        super().__init__()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("arm_demo", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.alive, self.progress = alive, progress   # alive() -> "" or why the suite is down
        self.last_state_msg = None
        self.view = None             # a DemoView (--view): fed the joint states and wrenches
        n = self.node
        n.create_subscription(JointState, "/joint_states", self.on_state, RELIABLE)
        n.create_subscription(WrenchStamped, "/ft_sensor/wrench", self.on_wrench, RELIABLE)
        n.create_subscription(PoseStamped, "/tool_pose", self.add_tool_pose, RELIABLE)
        n.create_subscription(ControllerState, f"{CONTROLLER}/controller_state", self.add_controller_state,
                              1000)
        self.cartesian_target = n.create_publisher(PoseStamped, f"{CONTROLLER}/cartesian_target", 10)
        self.wrench_target = n.create_publisher(WrenchStamped, f"{CONTROLLER}/wrench_target", 10)
        self.action = ActionClient(n, FollowJointTrajectory, f"{CONTROLLER}/follow_joint_trajectory")
        self.clients = {}

    def close(self):
        self.action.destroy()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def on_state(self, msg):
        self.last_state_msg = msg
        self.add_state(msg)
        if self.view is not None:
            self.view.on_state(*self.states[-1][:2])

    def on_wrench(self, msg):
        self.add_wrench(msg)
        if self.view is not None:
            self.view.on_wrench(seconds(msg.header.stamp), self.wrenches[nanoseconds(msg.header.stamp)])

    # ---- waiting --------------------------------------------------------------------------
    def spin_until(self, predicate, timeout, what):
        deadline = time.monotonic() + timeout
        while not predicate():
            problem = self.alive()
            if problem:
                raise DemoError(f"{problem} while waiting for {what}")
            if time.monotonic() > deadline:
                raise DemoError(f"timed out after {timeout:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.02)

    def catch_up(self, timeout=10.0):
        """Until the wrenches and controller states (one per state, as /joint_states) have
        reached the newest state, for `timeout` s at most (the live verdict is a preview; the
        summary's comes from the bag): under load this client's view of each stream lags its
        /joint_states view by seconds (seen: a move's states not yet received at its result)."""
        t, deadline = self.last_stamp("/joint_states"), time.monotonic() + timeout
        topics = ("/ft_sensor/wrench", f"{CONTROLLER}/controller_state")
        while time.monotonic() < deadline and not all(self.last_stamp(topic) >= t for topic in topics):
            self.executor.spin_once(timeout_sec=0.02)

    def last_controller_stamp_after_stop(self, quiet=0.5, timeout=30.0):
        """The stamp (ns) of the last ~/controller_state of a controller just stopped: this
        client's view lags, so first take what it had sent, until none came for `quiet` s."""
        deadline, count, since = time.monotonic() + timeout, -1, time.monotonic()
        while time.monotonic() < deadline and time.monotonic() - since < quiet:
            if len(self.controller_states) != count:
                count, since = len(self.controller_states), time.monotonic()
            self.executor.spin_once(timeout_sec=0.02)
        return self.last_stamp(f"{CONTROLLER}/controller_state")

    def pause(self, seconds):
        """Spin for `seconds` of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def wait_sim(self, duration, what, timeout=120.0):
        """Let `duration` s of simulated time pass, with a progress bar."""
        t0 = self.now
        self.progress.start(what, duration)

        def done():
            self.progress.update(self.now - t0)
            return self.now >= t0 + duration - 1e-9
        self.spin_until(done, timeout, what)
        self.progress.finish()

    def wait_for_subscriber(self, publisher, timeout=30.0):
        self.spin_until(lambda: publisher.get_subscription_count() > 0, timeout,
                        f"a subscriber of {publisher.topic_name}")

    # ---- services and the action ----------------------------------------------------------
    def call(self, srv_type, name, request, timeout=30.0, resend_after=4.0):
        """Call a service; the request is sent again after `resend_after` s of silence (a
        response can be lost right after discovery: ros2/rmw_fastrtps#467)."""
        if name not in self.clients:
            self.clients[name] = self.node.create_client(srv_type, name)
        client = self.clients[name]
        deadline = time.monotonic() + timeout
        self.spin_until(client.service_is_ready, timeout, f"service {name}")
        while True:
            future = client.call_async(request)
            try:
                self.spin_until(future.done, max(0.1, min(resend_after, deadline - time.monotonic())),
                                f"the response of {name}")
                return future.result()
            except DemoError:
                client.remove_pending_request(future)
                if time.monotonic() >= deadline or self.alive():
                    raise

    def set_mode(self, mode, force_selection=(), constraint_frame=""):
        r = self.call(SetControlMode, f"{CONTROLLER}/set_mode", SetControlMode.Request(
            mode=mode, force_selection=list(force_selection), constraint_frame=constraint_frame))
        if not r.success:
            raise DemoError(f"~/set_mode {mode} refused: {r.message}")
        # The loop takes the switch at its next cycle.
        self.spin_until(lambda: self.controller_states and self.controller_states[-1].mode == mode, 30.0,
                        f"mode {mode} in ~/controller_state")

    def trigger(self, name):
        return self.call(Trigger, name, Trigger.Request())

    def follow(self, trajectory, what, timeout=180.0):
        """Send a FollowJointTrajectory goal and wait for its result, with a progress bar over
        the trajectory's duration. Returns (result, t_start, t_end) in simulated time."""
        self.spin_until(self.action.server_is_ready, 30.0, "the follow_joint_trajectory action server")
        t_start = self.now     # header stamp 0: the goal starts at the controller's next cycle
        future = self.action.send_goal_async(FollowJointTrajectory.Goal(trajectory=trajectory))
        self.spin_until(future.done, 30.0, "the goal to be accepted")
        handle = future.result()
        if not handle.accepted:
            raise DemoError(f"{what}: goal rejected")
        last = trajectory.points[-1].time_from_start
        self.progress.start(what, last.sec + last.nanosec * 1e-9)
        result = handle.get_result_async()

        def done():
            self.progress.update(self.now - t_start)
            return result.done()
        self.spin_until(done, timeout, f"the result of {what}")
        self.progress.finish()
        return result.result().result, t_start, self.now

    def publish_pose_target(self, T_B_T):
        from arm_ros.conversions import pose_from_transform
        self.wait_for_subscriber(self.cartesian_target)
        msg = PoseStamped(pose=pose_from_transform(T_B_T))
        self.cartesian_target.publish(msg)

    def publish_wrench_target(self, wrench_C):
        self.wait_for_subscriber(self.wrench_target)
        msg = WrenchStamped()
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(v) for v in wrench_C[:3])
        msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = (float(v) for v in wrench_C[3:])
        self.wrench_target.publish(msg)
        self.spin_until(lambda: self.controller_states and np.isclose(
            self.controller_states[-1].wrench_reference.force.z, wrench_C[2]), 30.0,
            "the loop to take the force set-point")
