"""Compute time per cycle of every controller mode on the PUMA 560, next to Pinocchio's own
CRBA + nonLinearEffects and RNEA called directly from Python on the same states in the same run
(the floor any model-based law in Python stands on), and a 6-element numpy add (the machine's
load: it takes ~0.3 µs on an idle core).

Target: computed torque ≤ 50 µs per cycle. Figures only; nothing here passes or fails on time.
Run: `./arm bench controllers`.
"""
import pathlib
import time

import numpy as np
import pinocchio as pin

from arm_control.controllers import (
    CartesianController,
    CartesianGains,
    CartesianReference,
    ComplianceController,
    ComplianceGains,
    ComputedTorqueController,
    ComputedTorqueGains,
    ForceController,
    HybridController,
    HybridGains,
    JointPDController,
    JointPDGains,
    JointReference,
    MeasuredState,
)
from arm_kinematics import RobotModel

ROOT = pathlib.Path(__file__).resolve().parent.parent
STATES = 200
SWEEP = 20          # calls per timed sweep
ROUNDS = 70
TARGET_US = {"computed_torque": 50.0}


def _sweep_us(function, items, clock):
    start = clock()
    for args in items:
        function(*args)
    return 1e6 * (clock() - start) / len(items)


def _interleaved_us(functions, clock, rounds=ROUNDS):
    """Median over `rounds` of the mean time of one call of each (function, items), on sweeps of
    SWEEP calls (short enough to fit in one scheduler time slice of a loaded machine), the
    functions taking turns within each round so that a load spike hits them alike."""
    table = []
    for k in range(rounds):
        chunk = slice((k * SWEEP) % STATES, (k * SWEEP) % STATES + SWEEP)
        table.append([_sweep_us(f, items[chunk], clock) for f, items in functions])
    return [float(np.median(column)) for column in zip(*table, strict=True)]


def _mark(name, value):
    target = TARGET_US.get(name)
    if target is None:
        return ""
    return f"  (target <= {target:.0f} us, CPU and wall: {'met' if value <= target else 'MISSED'})"


def run():
    model = RobotModel.from_yaml(ROOT / "config" / "robots" / "puma560.yaml")
    rng = np.random.default_rng(0)
    q0 = np.array([0.2, -0.7, -0.6, 0.3, -0.9, 0.4])
    Q = q0 + rng.uniform(-0.3, 0.3, (STATES, 6))
    QD = rng.uniform(-1.0, 1.0, (STATES, 6))
    wrench = np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0])
    states = [MeasuredState(q, qd, wrench) for q, qd in zip(Q, QD, strict=True)]
    joint_refs = [JointReference(q + 0.001, qd, np.ones(6)) for q, qd in zip(Q, QD, strict=True)]
    cart_refs = [CartesianReference(model.fk(q + 0.001), np.full(6, 0.1), np.ones(6),
                                    np.array([0, 0, 10.0, 0, 0, 0])) for q in Q]
    hybrid = HybridGains(kp=900.0, kv=60.0, k_pf=400.0, k_vf=76.0, environment_stiffness=5000.0)
    controllers = {
        "joint_pd": (JointPDController(model, JointPDGains(kp=4000.0, kv=150.0, ki=100.0)), joint_refs),
        "computed_torque": (ComputedTorqueController(
            model, ComputedTorqueGains.from_bandwidth(30.0, integral=True)), joint_refs),
        "cartesian": (CartesianController(model, CartesianGains.from_bandwidth(30.0)), cart_refs),
        "compliance": (ComplianceController(model, ComplianceGains(2000.0, 20.0)), joint_refs),
        "force": (ForceController(model, hybrid), cart_refs),
        "hybrid": (HybridController(model, hybrid), cart_refs),
    }
    pin_model = controllers["computed_torque"][0].model.pin_model
    data = pin_model.createData()
    a, b = np.ones(6), np.ones(6)
    print(f"robot: {model.name} ({model.n} joints), {STATES} states, median of {ROUNDS} interleaved sweeps "
          f"of {SWEEP} calls, time per call")
    pairs = list(zip(Q, QD, strict=True))
    def crba_nle(q, v):
        return pin.crba(pin_model, data, q), pin.nonLinearEffects(pin_model, data, q, v)
    reference = [(lambda: a + b, [()] * STATES), (crba_nle, pairs),
                 (lambda q, v: pin.rnea(pin_model, data, q, v, v), pairs)]
    modes = []
    for controller, references in controllers.values():
        out = controller.compute(states[0], references[0], 0.001)
        assert out.valid, out.reason                     # a broken bench must not print figures
        modes.append((lambda s, r, c=controller: c.compute(s, r, 0.001),
                      list(zip(states, references, strict=True))))
    # CPU time of this thread (time.thread_time) leaves out the time the scheduler gives to the
    # other processes on a shared machine; wall-clock figures (medians of short sweeps, so mostly
    # not preempted) are printed beside it.
    cpu = _interleaved_us(reference + modes, time.thread_time)
    wall = _interleaved_us(reference + modes, time.perf_counter)
    names = ["numpy_add_6 (machine load reference, ~0.3 us on an idle core)",
             "pinocchio_crba_plus_nonlinear_effects_direct", "pinocchio_rnea_direct"]
    names += [f"controller_{mode}_compute" for mode in controllers]
    crba_nle_cpu = cpu[1]
    for k, name in enumerate(names):
        ratio = f", {cpu[k] / crba_nle_cpu:.1f} x crba+nle" if k >= 3 else ""
        mode = name[len("controller_"):-len("_compute")] if k >= 3 else ""
        mark = _mark(mode, max(cpu[k], wall[k]))
        print(f"{name}: {cpu[k]:.2f} us CPU (wall {wall[k]:.2f} us{ratio}){mark}")
