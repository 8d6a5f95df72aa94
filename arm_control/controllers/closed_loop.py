"""Closed loops without ROS: a controller driving :class:`arm_control.simulation.DynamicJointSimulator`.

Each cycle reads the simulator's state (and its measured contact wrench, in {T}), asks the
controller for efforts at the reference of that instant, adds an optional disturbance torque the
controller does not know about, and advances the physics by one period (zero-order hold, as a
drive does). Used by the tests and benchmarks to find gains that work before the node runs them.
"""
from dataclasses import dataclass

import numpy as np

from arm_control.controllers.records import MeasuredState


@dataclass
class LoopRecord:
    """Per cycle: times (N,), q, qd, tau (N, n), the controller's error (N, ·), the measured
    contact wrench in {T} (N, 6) and whether the output was valid (N,)."""

    times: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    error: np.ndarray
    wrench_T: np.ndarray
    valid: np.ndarray


def run_loop(simulator, controller, reference_at, duration, dt, disturbance=None, substeps=1):
    """Run `controller` on `simulator` for `duration` s at period `dt` s.

    reference_at(t) → the controller's reference at time t; disturbance: constant (n,) torque
    (N·m) added to every command, or a callable t → (n,); substeps: physics steps per control
    period (the plant integrated finer than the controller samples).
    """
    steps = int(round(duration / dt))
    n = simulator.model.n
    record = {k: [] for k in ("times", "q", "qd", "tau", "error", "wrench_T", "valid")}
    all_joints = np.ones(n, dtype=bool)
    for k in range(steps):
        t = k * dt
        s = simulator.state
        wrench = simulator.measure_contact().copy() if hasattr(simulator, "measure_contact") else np.zeros(6)
        state = MeasuredState(s.position.copy(), s.velocity.copy(), wrench)
        out = controller.compute(state, reference_at(t), dt)
        tau = out.tau if out.valid else np.zeros(n)
        if disturbance is not None:
            tau = tau + (disturbance(t) if callable(disturbance) else disturbance)
        for key, value in (("times", t), ("q", s.position.copy()), ("qd", s.velocity.copy()), ("tau", tau),
                           ("error", out.error if out.error is not None else np.zeros(n)),
                           ("wrench_T", wrench), ("valid", out.valid)):
            record[key].append(value)
        simulator.command(tau, all_joints)
        for _ in range(substeps):
            simulator.step(dt / substeps)
    return LoopRecord(**{k: np.array(v) for k, v in record.items()})


def joint_reference_of(trajectory):
    """reference_at(t) of a trajectory with ``evaluate(times) -> (q, qd, qdd)`` (Ruckig, quintic),
    held at its end point after ``duration``."""
    from arm_control.controllers.records import JointReference

    def reference_at(t):
        q, qd, qdd = trajectory.evaluate([min(t, trajectory.duration)])
        if t > trajectory.duration:
            return JointReference(q[0], np.zeros_like(q[0]), np.zeros_like(q[0]))
        return JointReference(q[0], qd[0], qdd[0])
    return reference_at
