"""Inverse kinematics benchmark with the TRAC-IK protocol (Beeson & Ames, Humanoids 2015).

For each arm: N configurations uniform within the joint limits (seeded) → FK → solve_ik from
the mid-limit seed with a 5 ms timeout and 1e-5 tolerance (m and rad); success rate and mean /
median / p99 of the wall-clock solve time. Arms: the PUMA 560 (closed form and numeric), the
Panda (7 joints) and the UR5. The published anchors (TRAC-IK's C++ solver and KDL, their
machine) are printed on the same lines for comparison. The analytic cases time the public
solve_ik, which runs the compiled closed form (arm_kinematics._native.analytic_ik); the numeric
ones the Levenberg–Marquardt solver.

    ./arm bench ik                       # N = 10,000
    ARM_BENCH_IK_SAMPLES=1000 ./arm bench ik
    python -m bench.bench_ik 1000
"""
import os
import pathlib
import sys
import time

import numpy as np

from arm_kinematics import RobotModel
from arm_kinematics.ik import solve_ik
from bench.marks import mark

ROBOTS = pathlib.Path(__file__).resolve().parent.parent / "config" / "robots"
TIMEOUT = 0.005           # s
TOLERANCE = 1e-5          # m and rad
# Beeson & Ames 2015, Table I (TRAC-IK vs KDL-RR: success rate, mean solve time)
ANCHORS = {
    "ur5": {"success": "TRAC-IK 99.17 %, KDL 16.5 %", "mean": "TRAC-IK 0.37 ms"},
    "panda": {"success": "TRAC-IK 99.88 %, KDL 62 %", "mean": "TRAC-IK 0.37 ms"},
}
TARGETS = {"analytic": {"success": "target 100 %", "mean": "target <= 2x EAIK: see ./arm bench peers"},
           "numeric": {"success": "target >= 99.9 %", "mean": "target <= 1 ms"}}
CASES = [("puma560", "analytic"), ("ur5", "analytic"), ("puma560", "numeric"), ("panda", "numeric"),
         ("ur5", "numeric")]
SLOWER = 3.0   # numeric cases also run with TIMEOUT / SLOWER: as on a 3× slower machine


def sample_count(samples=None):
    if samples is not None:
        return int(samples)
    return int(os.environ.get("ARM_BENCH_IK_SAMPLES", os.environ.get("ARM_BENCH_SAMPLES", 10_000)))


def measure(model, solver, samples, rng_seed=2015, timeout=TIMEOUT, cpu_times=None):
    """(success flags, solve times in s) for `samples` random goals of `model`.

    cpu_times: a list that receives each solve's CPU time (s, this thread), if given.
    """
    rng = np.random.default_rng(rng_seed)
    Q = rng.uniform(model.lower, model.upper, (samples, model.n))
    goals = model.fk_batch(Q)
    seed = 0.5 * (model.lower + model.upper)
    solve_ik(model, goals[0], seed=seed, solver=solver)          # build the caches outside the clock
    success = np.zeros(samples, dtype=bool)
    times = np.zeros(samples)
    for k in range(samples):
        start, cpu_start = time.perf_counter(), time.thread_time()
        r = solve_ik(model, goals[k], seed=seed, solver=solver, timeout=timeout,
                     position_tolerance=TOLERANCE, orientation_tolerance=TOLERANCE)
        times[k] = time.perf_counter() - start
        if cpu_times is not None:
            cpu_times.append(time.thread_time() - cpu_start)
        success[k] = r.success
    return success, times


def note(robot, solver, key):
    parts = [ANCHORS.get(robot, {}).get(key), TARGETS[solver].get(key)]
    parts = [p for p in parts if p]
    return f"  ({'; '.join(parts)})" if parts else ""


def run(samples=None):
    samples = sample_count(samples)
    print(f"ik.protocol: {samples} goals per arm, mid-limit seed, {TIMEOUT * 1e3:g} ms timeout, "
          f"{TOLERANCE:g} m / rad tolerance")
    for robot, solver in CASES:
        model = RobotModel.from_yaml(ROBOTS / f"{robot}.yaml")
        success, times = measure(model, solver, samples)
        ms = times * 1e3
        name = f"ik.{robot}.{solver}"
        print(f"{name}.success: {100.0 * success.mean():.2f} %{note(robot, solver, 'success')}")
        print(f"{name}.mean: {ms.mean():.4f} ms{note(robot, solver, 'mean')}")
        print(f"{name}.median: {np.median(ms):.4f} ms")
        print(f"{name}.p99: {np.percentile(ms, 99):.4f} ms")
        if solver == "numeric":
            cpu = []
            slow, _ = measure(model, solver, samples, timeout=TIMEOUT / SLOWER, cpu_times=cpu)
            rate = 100.0 * slow.mean()
            print(f"{name}.success_at_timeout_over_{SLOWER:g}: {rate:.2f} % (as on a {SLOWER:g}x slower "
                  f"machine)  {mark(rate, 99.9, '%', higher=True)}")
            # a failure that used less CPU than its budget was not run for most of it: the
            # process was descheduled (a loaded machine), the solver did not run out of work
            failed = int(np.sum(~slow))
            starved = int(np.sum(~slow & (np.array(cpu) < 0.5 * TIMEOUT / SLOWER)))
            print(f"{name}.failures_descheduled_at_timeout_over_{SLOWER:g}: {starved} of {failed} "
                  f"(CPU time < half the budget; success without them "
                  f"{100.0 * (slow.sum() + starved) / samples:.2f} %)")
        sys.stdout.flush()


if __name__ == "__main__":
    run(int(sys.argv[1]) if len(sys.argv) > 1 else None)
