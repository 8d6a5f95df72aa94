"""The Cartesian and contact steps of `./arm demo`: a straight line in {B}, compliance against the
plane, force regulation to a set-point and a hybrid slide along the plane.

Forces are read from /ft_sensor/wrench (what the tool exerts on the plane, in {T}) at the stamps
of /joint_states, turned into {B} with the measured pose, and projected on the plane's normal:
the push of the tool into the material (N)."""
import numpy as np

from arm_control.demo.report import Series
from arm_control.demo.script import (
    COMPLIANCE_PRESS,
    COMPLIANCE_STIFFNESS_Z,
    FORCE_SETPOINT,
    PLANE_STIFFNESS,
    compliance_force,
    line_deviation,
)
from arm_control.demo.steps import execute, ik_nearest, judge, plan

FORCE_AXES = (0, 0, 1, 0, 0, 0)     # z_C = z_B (the plane's normal) is force-controlled; {C} = {B}
PUSH = [0.0, 0.0, -FORCE_SETPOINT, 0.0, 0.0, 0.0]   # tool on plane, in {C}: down
SETTLE = 0.3                        # s of simulated time after a motion ends, before measuring


def pushes(run, data, t0, t1):
    """(t, push along −normal) for every state in [t0, t1] that has its wrench."""
    n = run.script.plane_normal
    out = []
    for t, q, _ in data.between(data.states, t0, t1):
        w = data.wrench_at(t)
        if w is not None:
            out.append((t, -float(n @ (run.model.fk(q)[:3, :3] @ w[:3]))))
    return np.array(out).reshape(-1, 2)


def record_force(run, data, key, t0, t1, setpoint):
    f = pushes(run, data, t0, t1)
    run.record.setdefault("force", {})[key] = (Series(f[:, 0], f[:, 1]),
                                               Series(f[:, 0], np.full(len(f), setpoint)))
    return f


def mean_or_nan(values):
    return float(np.mean(values)) if len(values) else float("nan")


def wait_for_reference(run, T_goal, what, timeout=120.0):
    """Until ~/controller_state's tool pose reference is at T_goal (the line has ended), then SETTLE."""
    demo = run.demo

    def arrived():
        demo.progress.update(demo.now - t0)
        p = demo.controller_states[-1].tool_pose_reference.position if demo.controller_states else None
        return p is not None and np.linalg.norm(np.array([p.x, p.y, p.z]) - T_goal[:3, 3]) < 1e-6
    t0 = demo.now
    demo.progress.start(what, None)
    demo.spin_until(arrived, timeout, what)
    demo.progress.finish()
    demo.wait_sim(SETTLE, f"{what}: settling")
    return t0, demo.now


def tool_positions(run, data, t0, t1):
    return np.array([run.model.fk(q)[:3, 3] for _, q, _ in data.between(data.states, t0, t1)]).reshape(-1, 3)


def step_line(run):
    demo = run.demo
    demo.set_mode("cartesian")
    a, T_end = run.model.fk(demo.q)[:3, 3], run.script.lifted(0.01)
    demo.publish_pose_target(T_end)
    t0, t1 = wait_for_reference(run, T_end, "Cartesian line")
    b = T_end[:3, 3]

    def finish(data):
        points = tool_positions(run, data, t0, t1)
        # The line starts where the tool was when the target arrived: the first recorded pose from
        # t0 on (the demo's own latest state, `a`, can lag the lockstep loop on a loaded machine).
        start = points[0] if len(points) else a
        run.record.setdefault("lines", {})["line"] = (start, b)
        deviation, final = ((line_deviation(points, start, b), float(np.linalg.norm(points[-1] - b)))
                            if len(points) else (float("nan"), float("nan")))
        figures = {"length": (float(np.linalg.norm(b - start)), "m"), "max deviation": (deviation, "m"),
                   "final error": (final, "m"),
                   "duration": (t1 - t0 - SETTLE, "s")}
        return judge("Cartesian straight line (~/cartesian_target)", "line", figures)
    return finish


def step_compliance(run):
    """Compliance (F57/F58): a joint reference COMPLIANCE_PRESS inside the plane; the steady push
    is the stiffness in series with the plane's."""
    demo, script = run.demo, run.script
    demo.set_mode("compliance")
    q_press = ik_nearest(run, script.lifted(-COMPLIANCE_PRESS), demo.q)
    t0 = demo.now
    motion = execute(run, "compliance", plan(run, [q_press], "ruckig", velocity_scaling=0.1))
    demo.wait_sim(0.5, "compliance: settling in contact")
    t1 = demo.now
    expected = compliance_force(COMPLIANCE_STIFFNESS_Z, PLANE_STIFFNESS, COMPLIANCE_PRESS)

    def finish(data):
        f = record_force(run, data, "compliance", t0, t1, expected)
        steady = mean_or_nan(f[f[:, 0] >= t1 - 0.2, 1])
        figures = {"stiffness": (COMPLIANCE_STIFFNESS_Z, "N/m"), "expected force": (expected, "N"),
                   "steady force": (steady, "N"), "force error": (abs(steady - expected), "N")}
        action = motion(data).detail
        return judge("compliance against the plane", "compliance", figures,
                     action if "action error" in action else "")
    return finish


def step_force(run):
    demo = run.demo
    demo.set_mode("force", FORCE_AXES, "base")
    t0 = demo.now
    demo.publish_wrench_target(PUSH)
    demo.wait_sim(1.5, f"force regulation to {FORCE_SETPOINT:g} N")
    t1 = demo.now

    def finish(data):
        f = record_force(run, data, "force", t0, t1, FORCE_SETPOINT)
        steady = f[f[:, 0] >= t1 - 0.3, 1]
        figures = {"set-point": (FORCE_SETPOINT, "N"), "steady force": (mean_or_nan(steady), "N"),
                   "force error": (abs(mean_or_nan(steady) - FORCE_SETPOINT), "N"),
                   "ripple": (float(steady.std()) if len(steady) else float("nan"), "N")}
        return judge("force regulation (~/wrench_target)", "force", figures)
    return finish


def step_hybrid(run, distance=0.04):
    """Hybrid (F51): slide `distance` m along x_B (in the plane) while pushing FORCE_SETPOINT."""
    demo = run.demo
    demo.set_mode("hybrid", FORCE_AXES, "base")
    t0 = demo.now
    demo.publish_wrench_target(PUSH)
    demo.wait_sim(0.5, "hybrid: pushing")
    T_start = run.model.fk(demo.q)
    T_end = T_start.copy()
    T_end[:3, 3] += [distance, 0.0, 0.0]
    demo.publish_pose_target(T_end)
    t_slide, t1 = wait_for_reference(run, T_end, "hybrid slide")
    n = run.script.plane_normal

    def finish(data):
        f = record_force(run, data, "hybrid", t0, t1, FORCE_SETPOINT)
        sliding = f[f[:, 0] >= t_slide, 1]
        end = tool_positions(run, data, t1, t1)
        offset = (end[-1] if len(end) else np.full(3, np.nan)) - T_end[:3, 3]
        run.record.setdefault("lines", {})["slide"] = (T_start[:3, 3], T_end[:3, 3])
        rms = float(np.sqrt(np.mean((sliding - FORCE_SETPOINT) ** 2))) if len(sliding) else float("nan")
        span = f"{sliding.min():.2f}…{sliding.max():.2f}" if len(sliding) else "none"
        figures = {"slide": (distance, "m"), "force RMS error": (rms, "N"), "force range": (span, "N"),
                   "final error": (float(np.linalg.norm(offset - (offset @ n) * n)), "m")}
        return judge("hybrid slide along the plane", "hybrid", figures)
    return finish


CONTACT_STEPS = (step_line, step_compliance, step_force, step_hybrid)
