"""A control law holding an arm at rest in DynamicJointSimulator (the driver's physics, no ROS),
at sampled state intervals and with delayed efforts: shared by test_stability_sampling.py
(computed torque) and test_stability_pd.py (joint_pd)."""
import math
import warnings

import numpy as np

from arm_control.controllers import MeasuredState
from arm_control.nodes.sim_driver_parameters import default_initial_positions
from arm_control.simulation import DynamicJointSimulator


def held_at_rest(model, law, scheduled, interval, delay, latency, first_dt, seconds, seed, check=False):
    """`law` (a controller of `model`) holds its hold pose, the arm started 1 mrad off it; each
    state interval drawn from `interval` (s, low and high), each effort applied `delay` intervals
    late, the state's latency `latency` s; scheduled=False turns the servo schedule off; check:
    every output must be valid → (max |q̇|, max |q − q_hold| at the end)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)       # mid-range of ±inf limits
        q0 = default_initial_positions(model)
    sim = DynamicJointSimulator(model, q0)
    if not scheduled:
        law.schedule.safe_period[:] = math.inf
    hold = law.reset(MeasuredState(q0, np.zeros(model.n)))
    sim.state.position = q0 + 1e-3
    rng = np.random.default_rng(seed)
    queue, t, dt, max_qd = [], 0.0, first_dt, 0.0
    while t < seconds and max_qd < 100.0:
        s = sim.state
        out = law.compute(MeasuredState(s.position.copy(), s.velocity.copy(), latency=latency), hold, dt)
        if check:
            assert out.valid, out.reason
        queue.append(out.tau)
        sim.command(queue[max(0, len(queue) - 1 - delay)], np.ones(model.n, dtype=bool))
        dt = float(rng.uniform(*interval))
        for _ in range(int(round(dt / 1e-3))):
            sim.step(1e-3)
        t += dt
        max_qd = max(max_qd, float(np.abs(sim.state.velocity).max()))
    return max_qd, float(np.abs(sim.state.position - q0).max())
