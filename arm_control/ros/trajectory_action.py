"""arm_controller's ``~/follow_joint_trajectory`` action and ``~/joint_trajectory`` topic.

All of this runs outside the control loop: a goal is validated here
(arm_control.trajectory_execution.validate_goal) and handed to the loop through its buffer; a
50 Hz pump publishes feedback from the loop's latest snapshot, forwards cancel requests, and
finishes goals whose outcome the loop reported. A goal is started by the execute callback and
finished by the pump (DeferredResultActionServer): nothing waits, so the one executor thread
serves the loop's /joint_states and any number of goals.

Result codes follow control_msgs (and ROS 1's joint_trajectory_controller): an invalid goal is
accepted and then aborted with INVALID_GOAL / INVALID_JOINTS / OLD_HEADER_TIMESTAMP and a message
naming the field, so a client learns why; a goal replaced by a newer one is aborted with
INVALID_GOAL and "replaced by a new goal", as ros2_controllers does.
"""
# The one place that names the action type: control_msgs' own (Jazzy), so MoveIt can drive us.
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance  # noqa: F401  (re-exported for clients)
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.trajectory_execution import (
    INVALID_GOAL,
    SUCCESSFUL,
    GoalRejected,
    TrajectoryGoal,
    validate_goal,
)

PUMP_PERIOD = 0.02   # s


def seconds(duration_or_time):
    return duration_or_time.sec + duration_or_time.nanosec * 1e-9


def goal_from_message(trajectory, path_tolerance=(), goal_tolerance=(), goal_time_tolerance=None,
                      multi_dof_points=0):
    """A TrajectoryGoal (plain arrays) from a trajectory_msgs/JointTrajectory and tolerances."""
    points = trajectory.points
    return TrajectoryGoal(
        joint_names=list(trajectory.joint_names), times=[seconds(p.time_from_start) for p in points],
        positions=[list(p.positions) for p in points], velocities=[list(p.velocities) for p in points],
        accelerations=[list(p.accelerations) for p in points], start_time=seconds(trajectory.header.stamp),
        path_tolerance=tuple((t.name, t.position, t.velocity, t.acceleration) for t in path_tolerance),
        goal_tolerance=tuple((t.name, t.position, t.velocity, t.acceleration) for t in goal_tolerance),
        goal_time_tolerance=0.0 if goal_time_tolerance is None else seconds(goal_time_tolerance),
        multi_dof_points=multi_dof_points)


def point(q, qd, qdd=None):
    p = JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist())
    if qdd is not None:
        p.accelerations = qdd.tolist()
    return p


class DeferredResultActionServer(ActionServer):
    """An ActionServer whose execute callback only starts a goal; ``finish`` ends it later.

    rclpy runs an execute callback as a task and takes what it returns as the result. Our goals
    last seconds and their outcome comes from the loop, so that callback would have to block the
    executor thread that runs the loop (a deadlock) or be a coroutine awaiting a Future, which
    rclpy 7.1.6's EventsExecutor resumes by re-queueing the task at once, again and again: one
    core busy while any goal runs (measured: 0.93 s of CPU in 1.5 s, against 0.01 s with the
    SingleThreadedExecutor). ``finish`` does what rclpy's ``_execute_goal`` does once the callback
    returned (rclpy 7.1.6, the only rclpy of these wheels; test_closed_loop_action.py covers it).
    """

    def notify_execute(self, goal_handle, execute_callback):
        execute_callback = execute_callback or self._execute_callback
        if execute_callback is None:
            return
        try:
            execute_callback(goal_handle)
        except Exception:
            self.finish(goal_handle, self._action_type.Result())     # aborted, not left hanging
            raise

    def finish(self, goal_handle, result):
        """Send `result`; a goal the caller left active is aborted (as rclpy does)."""
        if goal_handle.is_active:
            goal_handle.abort()
        response = self._action_type.Impl.GetResultService.Response()
        response.status, response.result = goal_handle.status, result
        self._result_futures[bytes(goal_handle.goal_id.uuid)].set_result(response)


class TrajectoryInterface:
    """The action server and the topic; ``node`` gives the model, loop, clock and defaults."""

    def __init__(self, node):
        self.node = node
        self.goals = {}           # token -> goal_handle, while the goal runs
        self.server = DeferredResultActionServer(
            node, FollowJointTrajectory, "~/follow_joint_trajectory", execute_callback=self.start,
            goal_callback=lambda _: GoalResponse.ACCEPT, cancel_callback=lambda _: CancelResponse.ACCEPT)
        node.create_subscription(JointTrajectory, "~/joint_trajectory", self.on_topic, 10)
        node.create_timer(PUMP_PERIOD, self.pump)

    def resolve(self, goal):
        """validate_goal with the node's defaults and its time base (the latest state stamp)."""
        node = self.node
        problem = node.trajectory_refusal()
        if problem:
            raise GoalRejected(INVALID_GOAL, problem)
        return validate_goal(node.model, goal, node.loop.last_time or 0.0, *node.default_tolerances())

    def on_topic(self, msg):
        try:
            self.node.loop.submit_trajectory("topic", self.resolve(goal_from_message(msg)))
        except GoalRejected as e:
            self.node.get_logger().warn(f"refused ~/joint_trajectory (code {e.code}): {e}")

    def start(self, goal_handle):
        request = goal_handle.request
        try:
            goal = goal_from_message(request.trajectory, request.path_tolerance, request.goal_tolerance,
                                     request.goal_time_tolerance, len(request.multi_dof_trajectory.points))
            resolved = self.resolve(goal)
        except GoalRejected as e:
            self.node.get_logger().warn(f"goal refused (code {e.code}): {e}")
            goal_handle.abort()
            self.server.finish(goal_handle, FollowJointTrajectory.Result(error_code=e.code,
                                                                         error_string=str(e)))
            return
        token = bytes(goal_handle.goal_id.uuid)
        self.goals[token] = goal_handle
        self.node.loop.submit_trajectory(token, resolved)

    def finish(self, token, code, message):
        goal_handle = self.goals.pop(token)
        if code == SUCCESSFUL:
            goal_handle.succeed()
        elif code is None and goal_handle.is_cancel_requested:
            goal_handle.canceled()
            code = SUCCESSFUL
        else:
            goal_handle.abort()
            code = INVALID_GOAL if code is None else code
        self.server.finish(goal_handle, FollowJointTrajectory.Result(error_code=code, error_string=message))

    def pump(self):
        loop = self.node.loop
        for outcome in loop.take_outcomes():
            if outcome.token in self.goals:
                self.finish(outcome.token, outcome.code, outcome.message)
        active = loop.trajectory[0] if loop.trajectory is not None else None
        for token, handle in list(self.goals.items()):
            if handle.is_cancel_requested:
                loop.submit_cancel(token)
                if token != active and loop.inbox.trajectory is None:   # never reached the loop
                    self.finish(token, None, "canceled before it started")
            elif token == active and loop.feedback is not None:
                self.publish_feedback(handle, loop.feedback)

    def publish_feedback(self, handle, snapshot):
        names = list(self.node.model.joint_names)
        q_d, qd_d, qdd_d = snapshot.desired
        feedback = FollowJointTrajectory.Feedback(joint_names=names)
        feedback.header.stamp = self.node.stamp_from_seconds(snapshot.time)
        feedback.desired = point(q_d, qd_d, qdd_d)
        feedback.actual = point(snapshot.actual_q, snapshot.actual_qd)
        feedback.error = point(q_d - snapshot.actual_q, qd_d - snapshot.actual_qd)
        handle.publish_feedback(feedback)
