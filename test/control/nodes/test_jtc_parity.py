"""ros2_controllers' JointTrajectoryController behaviour table, reproduced on real processes
(issue 20): sim_driver (effort, lockstep) and arm_controller, goals from an action client.

One row per case: the goal (and the parameters set at run time before it) → REJECT at the goal
response, or accepted → the result's error_code. Each row names the lines of JTC jazzy it comes
from: JTC.cpp = joint_trajectory_controller/src/joint_trajectory_controller.cpp, tol.hpp =
joint_trajectory_controller/include/joint_trajectory_controller/tolerances.hpp, at
ros-controls/ros2_controllers jazzy ed360c97. Rows marked `suite` are where the suite departs
from JTC on purpose (docs/control.md says why); their `jtc` column says what JTC does. The
controller runs with JTC's default constraints (goal 0 = not checked, stopped velocity 0.01,
goal_time 0 = wait for ever). In lockstep, so simulated time and the outcomes do not depend on
the machine's load.
"""
from dataclasses import dataclass, field

import numpy as np
from closed_loop_rig import PUMA, Q0, Rig, duration, set_mode, set_parameters
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.trajectory_action import FollowJointTrajectory, JointTolerance
from arm_control.trajectory_execution import (
    GOAL_TOLERANCE_VIOLATED,
    INVALID_GOAL,
    PATH_TOLERANCE_VIOLATED,
    SUCCESSFUL,
)
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(PUMA)
NAMES = list(MODEL.joint_names)
NEAR = (np.array(Q0) + [0.1, -0.1, 0.1, 0.1, -0.1, 0.1]).tolist()
CODES = {code: name for name, code in (("SUCCESSFUL", SUCCESSFUL), ("INVALID_GOAL", INVALID_GOAL),
                                       ("PATH_TOLERANCE_VIOLATED", PATH_TOLERANCE_VIOLATED),
                                       ("GOAL_TOLERANCE_VIOLATED", GOAL_TOLERANCE_VIOLATED))}
JTC_DEFAULTS = {"constraints.goal_time": 0.0, "constraints.stopped_velocity_tolerance": 0.01,
                **{f"constraints.{j}.goal": 0.0 for j in NAMES}}
TINY = 1e-6       # rad: a tolerance no real arm keeps while it moves


def point(q, t=0.5, smooth=True, **fields):
    """A point at t s; smooth: with zero velocity and acceleration (a quintic from rest to rest)."""
    zero = [0.0] * len(q) if smooth else []
    return JointTrajectoryPoint(positions=list(q), velocities=fields.pop("velocities", zero),
                                accelerations=zero, time_from_start=duration(t), **fields)


def trajectory(names=NAMES, points=None, stamp_ns=0):
    msg = JointTrajectory(joint_names=list(names), points=[point(NEAR)] if points is None else points)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return msg


def tolerances(*entries):
    return [JointTolerance(name=name, position=position) for name, position in entries]


@dataclass
class Row:
    label: str
    source: str                       # where JTC jazzy does it
    goal: object                      # (ctx) -> FollowJointTrajectory.Goal
    ours: str                         # "REJECT" or the result code's name
    jtc: str = ""                     # JTC's outcome where it differs (a `suite` row), else = ours
    logged: str = ""                  # a REJECT's log line must name this
    params: dict = field(default_factory=dict)    # set at run time before the goal, then undone
    run: object = None                # (ctx, handle) -> outcome text, for rows that need more than the result


def goal(traj=None, path=(), final=(), goal_time=0.0, settle=0.0):
    """A goal factory; settle: s of simulated time to wait first (the arm at rest)."""
    def make(ctx):
        if settle:
            ctx.rig.wait_until(ctx.rig.now + settle, "the arm to settle")
        return message()

    def message():
        return FollowJointTrajectory.Goal(trajectory=traj or trajectory(), path_tolerance=list(path),
                                              goal_tolerance=list(final),
                                          goal_time_tolerance=duration(goal_time))
    return make


class Context:
    def __init__(self, ros):
        self.ros = ros
        self.rig = Rig(ros, controller=dict(JTC_DEFAULTS))
        self.feedback = []

    def offer(self, goal_message):
        self.feedback = []
        future = self.rig.action.send_goal_async(goal_message, feedback_callback=self.feedback.append)
        self.ros.spin_until(future.done, 30.0, "the goal response")
        return future.result()

    def first_feedback_time(self):
        self.ros.spin_until(lambda: self.feedback, 60.0, "the goal's first feedback")
        stamp = self.feedback[0].feedback.header.stamp
        return stamp.sec + stamp.nanosec * 1e-9

    def code(self, handle):
        code = self.rig.result(handle).error_code
        return CODES.get(code, str(code))


def partial_holds_the_others(ctx, handle):
    """fill_partial_goal: the joints left out hold; measured on /joint_states."""
    rig = ctx.rig
    before = len(rig.states)
    outcome = ctx.code(handle)
    rig.wait_until(rig.now + 0.2, "0.2 s after the partial goal")
    left_out = [NAMES.index("joint_2"), NAMES.index("joint_5")]
    q = np.array([s[1] for s in rig.states[before - 1:]])
    moved = np.abs(q[:, left_out] - q[0, left_out]).max()
    goal_joints = np.abs(q[-1] - q[0]).max()
    print(f"  partial goal: its joints moved {goal_joints:.3f} rad, those left out {moved:.2e} rad at most")
    assert goal_joints > 0.05, "the partial goal's own joints did not move"
    return outcome if moved < 1e-4 else f"{outcome}, but the joints left out moved {moved:.2e} rad"


def waits_for_ever_then_cancel(ctx, handle):
    """goal_time_tolerance -1 s (tol.hpp resolve: erased = 0 = wait for ever): no result 0.3 s past
    the end though the goal tolerance is not met; a cancel then ends it CANCELED with code 0."""
    end = ctx.first_feedback_time() + 0.1
    ctx.rig.wait_until(end + 0.3, "0.3 s past the end")
    result = handle.get_result_async()
    if result.done():
        return f"ended {CODES.get(result.result().result.error_code)} (did not wait)"
    assert len(ctx.rig.cancel(handle).goals_canceling) == 1
    ctx.ros.spin_until(result.done, 60.0, "the canceled result")
    status, code = result.result().status, result.result().result.error_code
    return f"no result, cancel: {'CANCELED' if status == 5 else status} {CODES.get(code, code)}"


def preempted(ctx, handle):
    """preempt_active_goal: the running goal ends INVALID_GOAL, the new one runs."""
    ctx.first_feedback_time()
    second = ctx.offer(FollowJointTrajectory.Goal(trajectory=trajectory(points=[point(Q0)])))
    return f"first {ctx.code(handle)}, second {ctx.code(second)}"


def not_running(ctx, handle):
    outcome = ctx.code(handle)
    assert set_mode(ctx.rig, "computed_torque").success
    return outcome


def in_hold_mode(ctx):
    assert set_mode(ctx.rig, "hold").success
    return FollowJointTrajectory.Goal(trajectory=trajectory(points=[point(Q0)]))


PATH = {"constraints.joint_1.trajectory": TINY}
ROWS = [
    # -- rejected in the goal response: validate_trajectory_msg, called by goal_received_callback
    #    (JTC.cpp 1414-1417: REJECT)
    Row("5 of the 6 joints, allow_partial_joints_goal false", "JTC.cpp 1674-1685", goal(trajectory(NAMES[:5],
        [point(NEAR[:5])])), "REJECT", logged="allow_partial_joints_goal is false"),
    Row("joint_names empty (partial goals allowed)", "JTC.cpp 1687-1692", goal(trajectory([], [point([])])),
        "REJECT", logged="joint_names is empty", params={"allow_partial_joints_goal": True}),
    Row("no points", "JTC.cpp 1694-1699", goal(trajectory(points=[])), "REJECT", logged="no points"),
    Row("an unknown joint", "JTC.cpp 1701-1714", goal(trajectory(NAMES[:5] + ["elbow"])), "REJECT",
        logged="unknown joint 'elbow'"),
    Row("last point's velocity not zero", "JTC.cpp 1716-1730", goal(trajectory(points=[point(
        NEAR, velocities=[0.1] + [0.0] * 5)])), "REJECT", logged="points[-1].velocities: joint_1"),
    Row("stamped, ends in the past", "JTC.cpp 1732-1751", goal(trajectory(points=[point(NEAR, 0.01)],
        stamp_ns=1_000_000)), "REJECT",
        logged="header.stamp"),
    Row("time_from_start not increasing", "JTC.cpp 1754-1763", goal(trajectory(points=[point(NEAR, 0.5),
        point(Q0, 0.5)])), "REJECT", logged="points[1].time_from_start"),
    Row("positions of 4 values for 6 joints", "JTC.cpp 1785-1801, 1650-1668", goal(trajectory(points=[
        point(NEAR[:4], smooth=False)])), "REJECT", logged="points[0].positions: 4 values for 6"),
    Row("no positions (integration not allowed)", "JTC.cpp 1795-1801", goal(trajectory(points=[
        JointTrajectoryPoint(velocities=[0.0] * 6, time_from_start=duration(0.5))])), "REJECT",
        logged="positions: 0 values"),
    Row("velocities of 4 values", "JTC.cpp 1797-1798", goal(trajectory(points=[point(
        NEAR, velocities=[0.0] * 4)])), "REJECT", logged="points[0].velocities: 4 values"),
    # -- accepted; the result from update()
    Row("valid, all joints", "JTC.cpp 495-509 (Goal successfully reached)", goal(), "SUCCESSFUL"),
    Row("joint order permuted", "JTC.cpp 281, 1603 (sort_to_local_joint_order)", goal(trajectory(
        NAMES[::-1], [point(Q0[::-1])])), "SUCCESSFUL"),
    Row("partial goal allowed: 4 of 6 joints", "JTC.cpp 280, 1522 (fill_partial_goal)", goal(trajectory(
        ["joint_4", "joint_1", "joint_6", "joint_3"], [point([NEAR[3], NEAR[0], NEAR[5], NEAR[2]])]),
        settle=0.3),
        "SUCCESSFUL", params={"allow_partial_joints_goal": True}, run=partial_holds_the_others),
    Row("goal path_tolerance tiny", "JTC.cpp 378-382, 467-477", goal(trajectory(points=[point(Q0)]),
        path=tolerances(*((j, TINY) for j in NAMES))), "PATH_TOLERANCE_VIOLATED"),
    Row("constraints.joint_1.trajectory tiny", "JTC.cpp 378-382, 467-477; tol.hpp 111", goal(trajectory(
        points=[point(NEAR)])), "PATH_TOLERANCE_VIOLATED", params=PATH),
    Row("... erased by the goal's path_tolerance -1", "tol.hpp 141-148", goal(trajectory(points=[point(Q0)]),
        path=tolerances(("joint_1", -1.0))), "SUCCESSFUL", params=PATH),
    Row("... with a tolerance for 'elbow' too: all the goal's dropped", "tol.hpp 192-202", goal(trajectory(
        points=[point(NEAR)]), path=tolerances(("joint_1", -1.0), ("elbow", 0.1))), "PATH_TOLERANCE_VIOLATED",
        params=PATH),
    Row("single point at t = 0, tiny path tolerance: the first sample", "JTC.cpp 376-382 (first_sample)",
        goal(trajectory(points=[point(Q0, 0.0)]), path=tolerances(("joint_1", TINY))),
        "PATH_TOLERANCE_VIOLATED"),
    Row("goal_tolerance tiny, goal_time_tolerance 4 ms", "JTC.cpp 385-400, 511-527", goal(trajectory(points=[
        point(NEAR, 0.3, smooth=False)]), final=tolerances(("joint_1", 1e-7)), goal_time=0.004),
        "GOAL_TOLERANCE_VIOLATED"),
    Row("goal_time_tolerance -1: waits for ever; cancel", "tol.hpp 175-176, 145-148; JTC.cpp 394; 1423-1452",
        goal(trajectory(points=[point(NEAR, 0.1, smooth=False)]), final=tolerances(("joint_1", 1e-12)),
             goal_time=-1.0),
        "no result, cancel: CANCELED SUCCESSFUL", run=waits_for_ever_then_cancel),
    Row("a new goal while one runs", "JTC.cpp 1454-1462, 1824-1837 (preempt_active_goal)", goal(trajectory(
        points=[point(NEAR, 3.0)])), "first INVALID_GOAL, second SUCCESSFUL", run=preempted),
    # -- where the suite departs from JTC on purpose
    Row("suite: NaN in a position", "JTC.cpp 1671-1815 has no finite check", goal(trajectory(points=[point(
        [float("nan")] + NEAR[1:])])), "REJECT", jtc="accepted", logged="positions of joint_1 is not finite"),
    Row("suite: a joint named twice", "JTC.cpp 1701-1714 finds each name", goal(trajectory(
        NAMES[:5] + ["joint_1"], [point(NEAR)])), "REJECT", jtc="accepted (mis-sorted)",
        logged="'joint_1' appears twice"),
    Row("suite: effort fields, effort interface", "JTC.cpp 1805-1812 (effort as feed-forward)",
        goal(trajectory(points=[point(NEAR, effort=[0.0] * 6)])), "REJECT", jtc="accepted",
        logged="points[0].effort"),
    Row("suite: a mode that follows no trajectory (hold)", "JTC.cpp 1407-1412 (inactive: REJECT)",
        in_hold_mode, "INVALID_GOAL", jtc="REJECT", run=not_running),
]


def test_jtc_behaviour_table(ros):
    ctx = Context(ros)
    rig, table, wrong = ctx.rig, [], []
    for row in ROWS:
        if row.params:
            assert all(ok for ok, _ in set_parameters(rig, "arm_controller", row.params)), row.params
        handle = ctx.offer(row.goal(ctx))
        if not handle.accepted:
            outcome = "REJECT"
            if row.logged:
                ros.spin_until(lambda row=row: row.logged in rig.controller.log(), 10.0, row.logged)
        else:
            outcome = row.run(ctx, handle) if row.run else ctx.code(handle)
        if row.params:
            undo = {name: JTC_DEFAULTS.get(name, 0.0 if isinstance(value, float) else False)
                    for name, value in row.params.items()}
            assert all(ok for ok, _ in set_parameters(rig, "arm_controller", undo))
        table.append(f"| {row.label} | {row.source} | {row.jtc or row.ours} | {outcome} |")
        if outcome != row.ours:
            wrong.append(f"{row.label}: expected {row.ours}, got {outcome}")
    print("\n| row | JTC jazzy | JTC | ours |\n|---|---|---|---|\n" + "\n".join(table))
    assert not wrong, wrong
    assert 15 <= len(ROWS) <= 25
    assert rig.controller.alive()
