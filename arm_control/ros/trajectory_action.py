"""arm_controller's ``~/follow_joint_trajectory`` action and ``~/joint_trajectory`` topic.

A goal is checked in the goal callback, as ros2_controllers' joint_trajectory_controller does
(arm_control/goal_validation.py: cheap, no planning): a malformed one is rejected in the goal
response, with one WARN line naming the field. An accepted goal is handed to the loop through
its buffer; a 50 Hz pump publishes feedback from the loop's latest snapshot, forwards cancel
requests, and finishes goals whose outcome the loop reported. A goal is started by the execute
callback and finished by the pump (DeferredResultActionServer): nothing waits, so the one
executor thread serves the loop's /joint_states and any number of goals.

Result codes follow control_msgs and ros2_controllers: PATH_TOLERANCE_VIOLATED and
GOAL_TOLERANCE_VIOLATED for what only the run shows; a goal replaced by a newer one is aborted
with INVALID_GOAL and "replaced by a new goal". A well-formed goal that the controller cannot run
now (a mode that follows no trajectory, the driver lost, an interface mismatch) is accepted and
aborted with INVALID_GOAL and the reason, so the client learns it (JTC, inactive, rejects it).
"""
# The one place that names the action type: control_msgs' own (Jazzy), so MoveIt can drive us.
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance  # noqa: F401  (re-exported for clients)
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.goal_parameters import GoalParameters
from arm_control.trajectory_execution import (
    INVALID_GOAL,
    SUCCESSFUL,
    GoalRejected,
    TrajectoryGoal,
    validate_goal,
)

CODE_NAMES = {-1: "INVALID_GOAL", -2: "INVALID_JOINTS", -3: "OLD_HEADER_TIMESTAMP"}

PUMP_PERIOD = 0.02   # s


def seconds(duration_or_time):
    return duration_or_time.sec + duration_or_time.nanosec * 1e-9


def goal_from_request(request):
    """A TrajectoryGoal of a FollowJointTrajectory goal message."""
    return goal_from_message(request.trajectory, request.path_tolerance, request.goal_tolerance,
                             request.goal_time_tolerance, len(request.multi_dof_trajectory.points))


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
        multi_dof_points=multi_dof_points, efforts=[p.effort for p in points])


def point(q, qd, qdd=None):
    p = JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist())
    if qdd is not None:
        p.accelerations = qdd.tolist()
    return p


# How long a finished goal (its trajectory and result) stays with the server (rclpy's default: 900 s,
# every goal of the last 15 minutes in memory: the 30-minute soak saw arm_controller grow ~190 KB
# a goal). A client asks for the result when its goal is accepted, so a minute is ample.
RESULT_KEPT = 60     # s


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
    """The action server and the topic; ``node`` gives the model, loop, clock and refusals."""

    def __init__(self, node):
        self.node = node
        self.goals = {}           # token -> goal_handle, while the goal runs
        self.parameters = GoalParameters(node, node.model)
        self.accepted = None      # (goal message, ResolvedGoal) from the goal callback to start()
        self.server = DeferredResultActionServer(
            node, FollowJointTrajectory, "~/follow_joint_trajectory", execute_callback=self.start,
            goal_callback=self.on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
            result_timeout=RESULT_KEPT)
        node.create_subscription(JointTrajectory, "~/joint_trajectory", self.on_topic, 10)
        node.create_timer(PUMP_PERIOD, self.pump)

    def validate(self, goal, what):
        """validate_goal with the parameters' defaults and the loop's time base (the latest state
        stamp); a refusal or a tolerance fallback is logged in one line."""
        try:
            resolved = validate_goal(self.node.model, goal, self.node.loop.last_time or 0.0,
                                     self.parameters.defaults())
        except GoalRejected as e:
            self.node.get_logger().warn(f"rejected {what} ({CODE_NAMES.get(e.code, e.code)}): {e}")
            raise
        if resolved.warning:
            self.node.get_logger().warn(f"{what}: {resolved.warning}")
        return resolved

    def on_goal(self, request):
        """rclpy's goal callback: runs right before start() for the same goal, with no other
        callback between (rclpy 7.1.6 awaits nothing in between for synchronous callbacks)."""
        try:
            self.accepted = (request, self.validate(goal_from_request(request), "a goal"))
        except GoalRejected:
            self.accepted = None
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def on_topic(self, msg):
        try:
            resolved = self.validate(goal_from_message(msg), "~/joint_trajectory")
        except GoalRejected:
            return
        problem = self.node.trajectory_refusal()
        if problem:
            return self.node.get_logger().warn(f"refused ~/joint_trajectory: {problem}")
        self.submit("topic", resolved)

    def start(self, goal_handle):
        request, (checked, resolved) = goal_handle.request, self.accepted or (None, None)
        self.accepted = None
        problem = self.node.trajectory_refusal()
        try:
            if problem:
                raise GoalRejected(INVALID_GOAL, problem)
            if checked is not request:      # not from on_goal just now: check it again
                resolved = self.validate(goal_from_request(request), "a goal")
        except GoalRejected as e:
            self.node.get_logger().warn(f"goal refused (code {e.code}): {e}")
            goal_handle.abort()
            self.server.finish(goal_handle, FollowJointTrajectory.Result(error_code=e.code,
                                                                         error_string=str(e)))
            return
        token = bytes(goal_handle.goal_id.uuid)
        self.goals[token] = goal_handle
        self.submit(token, resolved)

    def submit(self, token, resolved):
        """Hand a goal to the loop. A goal still waiting in its one-slot buffer (two goals between
        two cycles) is replaced there and never reaches the loop: it is finished here."""
        waiting = self.node.loop.inbox.trajectory
        if waiting is not None and waiting[0] in self.goals:
            self.finish(waiting[0], None, "replaced by a new goal")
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
