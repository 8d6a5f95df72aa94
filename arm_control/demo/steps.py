"""The free-space steps of `./arm demo`: FK, IK, a Ruckig move and an LSPB via path executed by
computed torque. A step runs its motion live and returns `finish(data)`: the StepResult judged
against its thresholds (arm_control.demo.script.THRESHOLDS) from a Recording (the live one for
the progress line, the bag's for the summary); what the plots need goes into `run.record`."""
import time

import numpy as np
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK, ComputeIK, PlanTrajectory
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from arm_control.demo.client import DemoError
from arm_control.demo.data import seconds
from arm_control.demo.report import Series, StepResult
from arm_control.demo.script import LOCKSTEP_PERIOD, THRESHOLDS, tracking_figures
from arm_kinematics.ik.goals import pose_errors
from arm_ros.conversions import pose_from_transform, transform_from_pose


def judge(title, kind, figures, detail=""):
    """StepResult whose pass/fail is the step's thresholds applied to its figures."""
    failed = [f"{t.text()} (was {figures[t.name][0]:.4g})" for t in THRESHOLDS[kind]
              if not t.holds(figures[t.name][0])]
    if failed:
        detail = "; ".join(filter(None, [detail, "failed: " + ", ".join(failed)]))
    return StepResult(title, not failed, figures, detail, ", ".join(t.text() for t in THRESHOLDS[kind]))


def step_fk(run):
    """/tool_pose (fk_publisher, on every /joint_states) against /compute_fk of the same state."""
    demo = run.demo
    demo.spin_until(lambda: demo.last_state_msg is not None and demo.tool_pose_at(
        seconds(demo.last_state_msg.header.stamp)) is not None, 30.0, "/tool_pose of a live state")
    msg = demo.last_state_msg
    T_topic = demo.tool_pose_at(seconds(msg.header.stamp))
    started = time.monotonic()
    r = demo.call(ComputeFK, "/compute_fk", ComputeFK.Request(robot_state=msg, fk_link_names=["tool"]))
    wall = time.monotonic() - started
    if r.error_code.val != ErrorCode.SUCCESS:
        raise DemoError(f"/compute_fk: {r.message}")
    T_service = transform_from_pose(r.pose_stamped[0].pose)
    position, orientation = pose_errors(T_topic, T_service)
    figures = {"position difference": (position, "m"), "orientation difference": (orientation, "rad"),
               "call": (wall * 1e3, "ms")}
    return judge("FK: /tool_pose vs /compute_fk", "fk", figures)


def step_ik(run):
    """Every IK solution of the Ruckig move's goal pose; the one nearest the nominal goal is used."""
    model, script = run.model, run.script
    request = ComputeIK.Request(all_solutions=True)
    request.target = PoseStamped(pose=pose_from_transform(model.fk(script.goal)))
    started = time.monotonic()
    r = run.demo.call(ComputeIK, "/compute_ik", request)
    wall = time.monotonic() - started
    solutions = [np.array(s.position) for s in r.solutions]
    errors = [ik_error(model, q, model.fk(script.goal)) for q in solutions]
    figures = {"solutions": (len(solutions), ""), "solve time": (r.solve_time * 1e3, "ms"),
               "call": (wall * 1e3, "ms"),
               "worst solution error": (max(errors, default=float("nan")), "m|rad")}
    if solutions:
        run.record["goal"] = min(solutions, key=lambda q: np.abs(q - script.goal).max())
    problem = r.message if r.error_code.val != ErrorCode.SUCCESS else ""
    return judge(f"IK: all solutions ({r.solver_used})", "ik", figures, problem)


def ik_error(model, q, T_goal):
    """max(position error m, orientation error rad) of FK(q) against T_goal, checked here."""
    if np.any(q < model.lower - 1e-9) or np.any(q > model.upper + 1e-9):
        return float("inf")
    return max(pose_errors(model.fk(q), T_goal))


def ik_nearest(run, T_goal, seed):
    """The IK solution nearest `seed` for a tool pose (one /compute_ik call)."""
    seed = JointState(name=run.model.joint_names, position=[float(v) for v in seed])
    request = ComputeIK.Request(target=PoseStamped(pose=pose_from_transform(T_goal)), seed=seed)
    r = run.demo.call(ComputeIK, "/compute_ik", request)
    if r.error_code.val != ErrorCode.SUCCESS:
        raise DemoError(f"/compute_ik: {r.message}")
    return np.array(r.solution.position)


def plan(run, waypoints, method, velocity_scaling=0.6):
    """/plan_trajectory from the current state (at rest) through `waypoints`."""
    demo = run.demo
    start = JointState(name=run.model.joint_names, position=[float(v) for v in demo.q])
    request = PlanTrajectory.Request(
        start_state=start, method=method, velocity_scaling=velocity_scaling, acceleration_scaling=0.6,
        sample_period=LOCKSTEP_PERIOD,
        joint_waypoints=[JointTrajectoryPoint(positions=[float(v) for v in w]) for w in waypoints])
    r = demo.call(PlanTrajectory, "/plan_trajectory", request)
    if r.error_code.val != ErrorCode.SUCCESS:
        raise DemoError(f"/plan_trajectory ({method}): {r.message}")
    return r


def execute(run, title, response, record_key=None):
    """Run a planned trajectory through ~/follow_joint_trajectory; figures from ~/controller_state."""
    result, t_sent, t_done = run.demo.follow(response.trajectory, title)

    def finish(data):
        states = data.controller_states_between(t_sent, t_done)
        # From the first cycle that follows the goal (its reference starts moving from rest, the
        # last time in the window: t_sent is this client's view of time, which under load lags
        # enough to take in the previous move's end): the hold before is no part of the move,
        # and the runs with and without model error line up in the plot.
        moving = [bool(np.any(np.abs(s.reference.velocities) > 1e-12)) for s in states]
        starts = [k for k, m in enumerate(moving) if m and (k == 0 or not moving[k - 1])]
        states = states[starts[-1]:] if starts else states
        t0 = seconds(states[0].header.stamp) if states else t_sent
        errors = np.array([s.error.positions for s in states])
        rms, worst = tracking_figures(errors)
        if record_key and states:
            t = np.array([seconds(s.header.stamp) for s in states])
            run.record[record_key] = {
                "reference": Series(t, np.array([s.reference.positions for s in states])),
                "measured": Series(t, np.array([s.feedback.positions for s in states])),
                "error": Series(t - t0, errors)}
        figures = {"duration": (response.duration, "s"), "planning": (response.planning_time * 1e3, "ms"),
                   "tracking RMS": (rms, "rad"), "tracking max": (worst, "rad"), "cycles": (len(states), "")}
        detail = "" if result.error_code == 0 else f"action error {result.error_code}: {result.error_string}"
        step = judge(title, "joint", figures, detail)
        step.passed = step.passed and result.error_code == 0
        return step
    return finish


def step_ruckig(run, title="Ruckig move, computed torque", key="exact"):
    goal = run.record.get("goal", run.script.goal)
    return execute(run, title, plan(run, [goal], "ruckig"), key)


def step_lspb_via(run):
    """Through the via point to the start of the Cartesian line (above the plane)."""
    run.record["line_start_q"] = q_line = ik_nearest(run, run.line_start(), run.script.contact)
    path = plan(run, [run.script.via, q_line], "lspb_via")
    return execute(run, "LSPB via-point path, computed torque", path, "via")


FREE_SPACE_STEPS = (step_fk, step_ik, step_ruckig, step_lspb_via)
