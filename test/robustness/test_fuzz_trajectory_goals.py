"""Hostile FollowJointTrajectory goals against the real running arm_controller (issues 22, 20):
each goal is answered within a bound, a malformed one rejected in the goal response with one
log line naming its field, an accepted one ends with a result code (or is canceled when it
would run for years); nothing hangs, the node lives, and a valid goal right after succeeds.
The counts and outcomes go to docs/robustness.md.

sim_driver runs in real time at 100 Hz on the position interface (a lockstep pair would keep
both cores busy, and the fuzz is about the goal callback, not about tracking); the controller's
constraints.goal_time is 0.3 s so that an unreachable goal tolerance ends in a code quickly (and
a loaded machine's late state, at most 0.3 s late, does not end a valid goal).
"""
import math
import time
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Duration
from closed_loop_rig import PUMA, Q0
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from service_probes import Tally
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectoryPoint

from arm_control.ros.trajectory_action import CODE_NAMES, FollowJointTrajectory, JointTolerance
from arm_control.trajectory_execution import GOAL_TOLERANCE_VIOLATED, PATH_TOLERANCE_VIOLATED, SUCCESSFUL
from arm_kinematics import RobotModel

# goals per class: 80 of each rejected class, 50 of each accepted one (they run: 4x the time)
REJECTED_EXAMPLES, ACCEPTED_EXAMPLES, VALID_EXAMPLES = 80, 50, 30
BOUND = 10.0                     # s: every goal response and every result, at load 4 on 2 cores
PATIENCE = 1.0                   # s of wall time an accepted goal may run before it is canceled
STEP = 0.05                      # s between points; 0.02 rad at most from Q0: 0.4 rad/s, within the limits
MODEL = RobotModel.from_yaml(PUMA)
NAMES = list(MODEL.joint_names)
N = len(NAMES)
RESULTS = {SUCCESSFUL: "SUCCESSFUL", PATH_TOLERANCE_VIOLATED: "PATH_TOLERANCE_VIOLATED",
           GOAL_TOLERANCE_VIOLATED: "GOAL_TOLERANCE_VIOLATED", **CODE_NAMES}
CANCELED = 5                     # action_msgs/GoalStatus.STATUS_CANCELED
HOSTILE = (math.nan, math.inf, -math.inf, 1e300, -1e300)
# names a client may send: any UTF-8 text without NUL (ROS strings are C strings on the wire)
ODD_NAMES = (st.sampled_from(("", "joint_0", "joint_1 ", "JOINT_1", "ǰoint_1", "x" * 300, "joint_7"))
             | st.text(st.characters(codec="utf-8", exclude_characters="\x00"), min_size=1,
                       max_size=30).filter(lambda s: s not in NAMES))


@dataclass
class GoalCase:
    input_class: str
    goal: object                     # FollowJointTrajectory.Goal
    expected: str                    # what the page says
    field: str = ""                  # a rejection's log line must name it; "" = must be accepted
    cancel_at_once: bool = False     # it would run for years


def duration(t):
    sec = math.floor(t)
    return Duration(sec=int(sec), nanosec=min(999_999_999, int(round((t - sec) * 1e9))))


def near(data):
    """A configuration 0.02 rad at most from Q0 (the driver starts there)."""
    offsets = data.draw(st.lists(st.floats(-0.02, 0.02), min_size=N, max_size=N))
    return (np.array(Q0) + offsets).tolist()


def points(data, count=None, times=None, rates=False):
    count = count or data.draw(st.integers(1, 4))
    times = times or [STEP * (k + 1) for k in range(count)]
    zero = [0.0] * N if rates else []
    return [JointTrajectoryPoint(positions=near(data), velocities=list(zero), accelerations=list(zero),
                                 time_from_start=duration(t)) for t in times]


def goal_of(names=NAMES, pts=(), stamp=None, **fields):
    trajectory = JointTrajectory(joint_names=list(names), points=list(pts))
    if stamp is not None:
        trajectory.header.stamp.sec, trajectory.header.stamp.nanosec = stamp
    return FollowJointTrajectory.Goal(trajectory=trajectory, **fields)


def rejected(input_class, goal, field):
    return GoalCase(input_class, goal, "REJECT; one WARN line naming the field", field)


# ---- the classes ---------------------------------------------------------------------------
def times_not_increasing(data):
    count = data.draw(st.integers(2, 5))
    times = sorted(data.draw(st.lists(st.floats(0.0, 5.0), min_size=count, max_size=count)))
    k = data.draw(st.integers(1, count - 1))
    times[k] = times[k - 1] - data.draw(st.sampled_from((0.0, 1e-9, 0.3, 5.0)))
    times = [max(0.0, t) for t in times]
    return rejected("time_from_start not strictly increasing", goal_of(pts=points(data, count, times)),
                    "time_from_start")


def not_finite(data):
    count = data.draw(st.integers(1, 3))
    pts = points(data, count, rates=True)
    what = data.draw(st.sampled_from(("positions", "velocities", "accelerations")))
    k, j = data.draw(st.integers(0, count - 1)), data.draw(st.integers(0, N - 1))
    getattr(pts[k], what)[j] = data.draw(st.sampled_from(HOSTILE))
    return rejected("NaN / inf / 1e300 in a point", goal_of(pts=pts), f".{what}")


def wrong_names(data):
    names = list(NAMES)
    kind = data.draw(st.sampled_from(("unknown", "missing", "extra", "twice", "none")))
    if kind == "unknown":
        names[data.draw(st.integers(0, N - 1))] = data.draw(ODD_NAMES)
    elif kind == "missing":
        del names[data.draw(st.integers(0, N - 1))]
    elif kind == "extra":
        names.append(data.draw(st.sampled_from(NAMES) | ODD_NAMES))
    elif kind == "twice":
        names[data.draw(st.integers(1, N - 1))] = names[0]
    else:
        names = []
    pts = [JointTrajectoryPoint(positions=[0.0] * len(names), time_from_start=duration(0.1))]
    return rejected("joint_names unknown, missing, extra, twice or empty", goal_of(names, pts), "joint_names")


def mismatched_fields(data):
    count = data.draw(st.integers(1, 3))
    pts = points(data, count)
    what = data.draw(st.sampled_from(("positions", "velocities", "accelerations")))
    k = data.draw(st.integers(0, count - 1))
    size = data.draw(st.integers(0 if what == "positions" else 1, 12).filter(lambda m: m != N))
    setattr(pts[k], what, [0.0] * size)
    return rejected("a point field of the wrong size", goal_of(pts=pts), f"points[{k}].{what}")


def absurd_tolerances(data):
    values = st.sampled_from((1e300, math.inf, -1.0, 0.0, 1e-300, 1e-9, 0.0, -math.inf, -0.5, -1e300,
                              math.nan))

    def name():     # one in five not a joint (which drops all the goal's tolerances, as JTC)
        return data.draw(ODD_NAMES if data.draw(st.integers(0, 4)) == 0 else st.sampled_from(NAMES))
    entries = [JointTolerance(name=name(), position=data.draw(values), velocity=data.draw(values),
                              acceleration=data.draw(values)) for _ in range(data.draw(st.integers(0, 3)))]
    split = data.draw(st.integers(0, len(entries)))
    goal_time = data.draw(st.sampled_from((0.0, -1.0, -2.5, 1e-9, 0.1, 1e6)))
    goal = goal_of(pts=points(data), path_tolerance=entries[:split], goal_tolerance=entries[split:],
                   goal_time_tolerance=duration(goal_time))
    if any(math.isnan(v) for t in entries for v in (t.position, t.velocity, t.acceleration)):
        return rejected("absurd tolerances (with a NaN)", goal, "NaN")
    return GoalCase("absurd tolerances (huge, inf, negative, tiny, unknown joint, goal time)", goal,
                    "accepted; a result code, or canceled after 1 s")


def huge_times(data):
    start = data.draw(st.floats(1e4, 2.0**31 - 10))
    times = [start] + [start + data.draw(st.floats(1.0, 9.0))] * data.draw(st.integers(0, 1))
    far_stamp = data.draw(st.booleans())
    goal = goal_of(pts=points(data, len(times), times), stamp=(2**31 - 1, 0) if far_stamp else None)
    return GoalCase("huge time_from_start (years), or a far-future stamp", goal, "accepted; canceled",
                    cancel_at_once=True)


def ended_in_the_past(data):
    stamp = (data.draw(st.integers(1, 1_700_000_000)), data.draw(st.integers(0, 999_999_999)))
    return rejected("stamped, ends in the past", goal_of(pts=points(data), stamp=stamp), "header.stamp")


def empty(data):
    kind = data.draw(st.sampled_from(("no points", "no names", "no positions")))
    if kind == "no points":
        return rejected("empty: no points, no names, no positions", goal_of(), "points")
    if kind == "no names":
        return rejected("empty: no points, no names, no positions", goal_of([], points(data)), "joint_names")
    pts = [JointTrajectoryPoint(time_from_start=duration(0.1))]
    return rejected("empty: no points, no names, no positions", goal_of(pts=pts), "positions")


UNRUNNABLE = "outside the limits, efforts, moving at the end, multi-DOF"


def unrunnable(data):
    pts = points(data, rates=True)
    kind = data.draw(st.sampled_from(("limits", "effort", "end velocity", "multi-DOF")))
    if kind == "limits":
        j = data.draw(st.integers(0, N - 1))
        pts[-1].positions[j] = float(MODEL.upper[j]) + data.draw(st.floats(1e-3, 100.0))
        return rejected(UNRUNNABLE, goal_of(pts=pts),
                        "outside its limits")
    if kind == "effort":
        pts[0].effort = [0.0] * data.draw(st.integers(1, 8))
        return rejected(UNRUNNABLE, goal_of(pts=pts), "effort")
    if kind == "end velocity":
        pts[-1].velocities[data.draw(st.integers(0, N - 1))] = data.draw(st.sampled_from((1e-3, -0.5, 10.0)))
        return rejected(UNRUNNABLE, goal_of(pts=pts),
                        "points[-1].velocities")
    goal = goal_of(pts=pts)
    goal.multi_dof_trajectory.points = [MultiDOFJointTrajectoryPoint()]
    return rejected(UNRUNNABLE, goal, "multi_dof_trajectory")


def valid(data):
    pts = points(data, data.draw(st.integers(1, 2)), rates=data.draw(st.booleans()))
    return GoalCase("valid goal near the arm", goal_of(pts=pts), "SUCCESSFUL")


MAKERS = [times_not_increasing, not_finite, wrong_names, mismatched_fields, absurd_tolerances, huge_times,
          ended_in_the_past, empty, unrunnable]
ACCEPTED = {"valid goal near the arm": {"SUCCESSFUL"}, "valid goal after each class (probe)": {"SUCCESSFUL"}}


# ---- the driver ----------------------------------------------------------------------------
class Fuzz:
    def __init__(self, ros):
        self.ros = ros
        self.driver = ros.start("sim_driver", {"robot": PUMA, "command_interface": "position",
                                               "initial_positions": Q0})
        self.controller = ros.start("arm_controller", {"robot": PUMA, "constraints.goal_time": 0.3})
        self.states = []
        ros.node.create_subscription(JointState, "/joint_states", self.states.append, 10)
        self.action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
        ros.spin_until(self.action.server_is_ready, 60.0, "the follow_joint_trajectory action server")
        ros.spin_until(lambda: "sending position commands" in self.controller.log(), 60.0, "the controller")
        self.tally = Tally("fuzz-follow-joint-trajectory", "~/follow_joint_trajectory (arm_controller), "
                           "test_fuzz_trajectory_goals.py")
        self.rejections = []             # the field each rejected goal's log line must name, in order

    def spin_for(self, predicate, seconds):
        deadline = time.monotonic() + seconds
        while not predicate() and time.monotonic() < deadline:
            self.ros.executor.spin_once(timeout_sec=0.005)
        return predicate()

    def send(self, goal):
        """(observed outcome, wall seconds to the goal response)."""
        start = time.monotonic()
        future = self.action.send_goal_async(goal)
        self.ros.spin_until(future.done, BOUND, "the goal response")
        return future.result(), time.monotonic() - start

    def outcome(self, case):
        handle, elapsed = self.send(case.goal)
        if not handle.accepted:
            self.rejections.append((case.field, case.input_class))
            return "REJECT", elapsed
        start = time.monotonic()
        result = handle.get_result_async()
        if case.cancel_at_once or not self.spin_for(result.done, PATIENCE):
            handle.cancel_goal_async()
        self.ros.spin_until(result.done, BOUND, f"the result of {case.input_class}")
        response = result.result()
        observed = ("CANCELED" if response.status == CANCELED
                    else RESULTS.get(response.result.error_code, str(response.result.error_code)))
        return observed, max(elapsed, time.monotonic() - start)

    def judge(self, case):
        observed, elapsed = self.outcome(case)
        self.tally.record("~/follow_joint_trajectory", case.input_class, case.expected, observed, elapsed)
        if case.field:
            assert observed == "REJECT", f"{case.input_class}: {observed}, expected {case.expected}"
        else:
            allowed = ACCEPTED.get(case.input_class, {"SUCCESSFUL", "PATH_TOLERANCE_VIOLATED",
                                                      "GOAL_TOLERANCE_VIOLATED", "CANCELED"})
            assert observed in allowed, f"{case.input_class}: {observed}, expected {case.expected}"
        assert elapsed < BOUND, f"{case.input_class}: answered after {elapsed:.2f} s"

    def run(self, maker, examples):
        @settings(derandomize=True, database=None, max_examples=examples, deadline=None,
                  phases=(Phase.explicit, Phase.generate), suppress_health_check=list(HealthCheck))
        @given(st.data())
        def one(data):
            self.judge(maker(data))

        one()

    def check_log(self):
        """One WARN line per rejected goal, in order, naming the field."""
        lines = [line for line in self.controller.log().splitlines() if "rejected a goal (" in line]
        assert len(lines) == len(self.rejections), (len(lines), len(self.rejections))
        for line, (field, input_class) in zip(lines, self.rejections, strict=True):
            assert "WARN" in line and field in line, f"{input_class}: {line!r} does not name {field!r}"


def probe(offset):
    """A valid one-point goal to Q0 + offset (rad, every joint), expected to succeed."""
    target = (np.array(Q0) + offset).tolist()
    point = JointTrajectoryPoint(positions=target, time_from_start=duration(0.2))
    return GoalCase("valid goal after each class (probe)", goal_of(pts=[point]), "SUCCESSFUL"), target


def test_follow_joint_trajectory_under_hostile_goals(ros):
    fuzz = Fuzz(ros)
    started = time.monotonic()
    for k, maker in enumerate(MAKERS + [valid]):
        begun = time.monotonic()
        fuzz.run(maker, VALID_EXAMPLES if maker is valid else ACCEPTED_EXAMPLES
                 if maker in (absurd_tolerances, huge_times) else REJECTED_EXAMPLES)
        case, _ = probe(0.01 * (k % 2))
        fuzz.judge(case)           # the node works after each class
        print(f"\n{maker.__name__}: {time.monotonic() - begun:.1f} s wall", end="")
    wall = time.monotonic() - started
    fuzz.check_log()
    # A valid goal right after: it succeeds and the arm is where it was sent (from /joint_states).
    case, target = probe(0.03)
    fuzz.judge(case)
    stamp = fuzz.states[-1].header.stamp
    after = stamp.sec + stamp.nanosec * 1e-9 + 0.05
    fuzz.ros.spin_until(lambda: fuzz.states[-1].header.stamp.sec + fuzz.states[-1].header.stamp.nanosec * 1e-9
                        >= after, 30.0, "a state after the probe")
    assert np.abs(np.array(fuzz.states[-1].position) - target).max() < 0.01
    assert fuzz.driver.alive() and fuzz.controller.alive()
    print(f"\n{fuzz.tally.total} goals in {wall:.1f} s wall (this machine, loaded)")
    fuzz.tally.write()
    assert fuzz.tally.total >= 700
