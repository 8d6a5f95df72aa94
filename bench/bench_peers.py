"""This project next to its peers, on the same goals in one run (`./arm bench peers`).

* EAIK (Ostermeier et al., subproblem decomposition in C++ called from Python): every closed-form
  solution of the PUMA 560 and the UR5, against ``solve_ik(..., all_solutions=True)`` (the compiled
  kernel ``arm_kinematics._native.analytic_ik``). Printed with it: the Python formulation the kernel
  ports (``use_textbook_formulation``), the kernel's closed form alone, and EAIK as a backend (its
  solutions through the kernel's limits, FK check and ranking, as solve_ik would use it).
* The Robotics Toolbox's ``ik_LM`` (C++, Levenberg–Marquardt with restarts) on the UR5 URDF and the
  Panda (this project's URDF export of panda.yaml), TRAC-IK protocol (uniform goals within the
  limits, mid-limit seed, 5 ms, 1e-5 m / rad), against ``solve_ik(solver="numeric")``.

The peers live in a separate venv (.venv-bench, bench/requirements-peers.txt; the runtime .venv
does not grow): bench/__main__.py creates it and runs this file there. Both peers are built from
this project's own models (EAIK from the product-of-exponentials axes, RTB from the
pre · motion · post factors), and their FK is checked against ours on the goals before timing.
A peer's success is judged by our FK with the same tolerances, and within the joint limits.
"""
import os
import time

import numpy as np

from arm_kinematics import RobotModel
from arm_kinematics.ik import solve_ik
from arm_kinematics.ik.goals import pose_errors
from arm_kinematics.ik.parallel import _poe
from arm_kinematics.ik.solve import _context, _native_result, use_textbook_formulation
from bench.bench_ik import ROBOTS, TIMEOUT, TOLERANCE
from bench.marks import mark

SAMPLES = int(os.environ.get("ARM_BENCH_PEER_SAMPLES", 1000))


def eaik_robot(model):
    """EAIK's HPRobot of `model` (axes and offsets at q = 0) and the rotation R_M of {N} at q = 0."""
    from eaik.IK_HP import HPRobot
    h, p, M = _poe(model)
    P = [p[0]] + [p[i] - p[i - 1] for i in range(1, 6)] + [M[:3, 3] - p[5]]
    return HPRobot(np.array(h), np.array(P)), M[:3, :3]


def rtb_ets(model):
    """The Robotics Toolbox ETS of `model`: SE3(pre_i) · Rz(q_i) (or tz) · SE3(post_i) · SE3(tool)."""
    import roboticstoolbox as rtb
    from spatialmath import SE3
    ets = rtb.ETS()
    for i in range(model.n):
        ets *= rtb.ET.SE3(SE3(model.pre[i], check=False))
        ets *= rtb.ET.Rz() if model.is_revolute[i] else rtb.ET.tz()
        ets *= rtb.ET.SE3(SE3(model.post[i], check=False))
    ets *= rtb.ET.SE3(SE3(model.N_T_T, check=False))
    ets.qlim = np.vstack((model.lower, model.upper))
    return ets


def _same_modulo_turns(model, S, q, tolerance=1e-6):
    if len(S) == 0:
        return False
    D = np.asarray(S) - q
    D = np.where(model.is_revolute, np.angle(np.exp(1j * D)), D)
    return bool(np.min(np.max(np.abs(D), axis=1)) <= tolerance)


def analytic_peer(name):
    model = RobotModel.from_yaml(ROBOTS / f"{name}.yaml")
    bot, R_M = eaik_robot(model)
    rng = np.random.default_rng(2015)
    Q = rng.uniform(model.lower, model.upper, (SAMPLES, model.n))
    wrist = model.fk_batch(Q, "wrist")
    goals = model.fk_batch(Q)
    eaik_goals = wrist.copy()
    eaik_goals[:, :3, :3] = wrist[:, :3, :3] @ R_M.T          # EAIK's end frame is {N} turned by R_Mᵀ
    fk_error = max(np.abs(bot.fwdKin(q) - T).max() for q, T in zip(Q[:100], eaik_goals[:100], strict=True))
    print(f"peers.{name}.eaik_fk_vs_ours: {fk_error:.1e} (same model if ~1e-15)")
    solve_ik(model, goals[0], all_solutions=True)
    tip = _context(model).native_tips["tool"]           # the kernel's entry that solve_ik calls
    kind = _context(model).closed_form_name
    ours_found, theirs_found, ours_t, theirs_t, backend_t, counts = 0, 0, [], [], [], []
    for q, T, Te in zip(Q, goals, eaik_goals, strict=True):
        start = time.perf_counter()
        r = solve_ik(model, T, all_solutions=True)
        ours_t.append(time.perf_counter() - start)
        start = time.perf_counter()
        s = bot.IK(Te)
        theirs_t.append(time.perf_counter() - start)
        start = time.perf_counter()
        eaik_backend(bot, tip, T, Te, kind)
        backend_t.append(time.perf_counter() - start)
        ours_found += _same_modulo_turns(model, r.solutions, q)
        theirs_found += _same_modulo_turns(model, s.Q[~np.asarray(s.is_LS, bool)], q)
        counts.append((len(r.solutions), int(np.sum(~np.asarray(s.is_LS, bool)))))
    kernel, raw = _context(model).native, []
    for T in wrist[:200]:
        start = time.perf_counter()
        kernel.candidates(T, [0.0] * 6)
        raw.append(time.perf_counter() - start)
    textbook = RobotModel.from_yaml(ROBOTS / f"{name}.yaml")
    use_textbook_formulation(textbook)
    solve_ik(textbook, goals[0], all_solutions=True)
    python_t = []
    for T in goals[:200]:
        start = time.perf_counter()
        solve_ik(textbook, T, all_solutions=True)
        python_t.append(time.perf_counter() - start)
    ours, theirs = 1e6 * np.mean(ours_t), 1e6 * np.mean(theirs_t)
    c = np.array(counts).mean(axis=0)
    print(f"peers.{name}.all_solutions.median_ours_eaik: {1e6 * np.median(ours_t):.1f} us, "
          f"{1e6 * np.median(theirs_t):.1f} us (medians: less sensitive to a loaded machine)")
    print(f"peers.{name}.all_solutions.ours ({kind}): {ours:.1f} us mean, original found "
          f"{100.0 * ours_found / SAMPLES:.2f} %, {c[0]:.2f} solutions (within limits, FK-checked)")
    print(f"peers.{name}.all_solutions.eaik: {theirs:.1f} us mean, original found "
          f"{100.0 * theirs_found / SAMPLES:.2f} %, {c[1]:.2f} solutions (no limits)")
    print(f"peers.{name}.all_solutions.ratio_ours_over_eaik: {ours / theirs:.2f} x  "
          f"{mark(ours / theirs, 2.0, 'x')}")
    ours_cpu, theirs_cpu = cpu_time_per_call(lambda T: solve_ik(model, T, all_solutions=True), goals,
                                             bot.IK, eaik_goals)
    print(f"peers.{name}.all_solutions.cpu_time_ours_eaik: {ours_cpu:.1f} us, {theirs_cpu:.1f} us per call, "
          f"{ours_cpu / theirs_cpu:.2f} x (thread CPU time of whole sweeps, best of {CPU_SWEEPS}: a "
          f"preempted call does not count its wait)")
    print(f"peers.{name}.closed_form_only.ours: {1e6 * np.mean(raw):.1f} us mean "
          f"(the compiled {kind} solver alone: no limits, no FK check, answers as Python lists)")
    zero = [0.0] * 6
    raw_cpu, theirs_cpu = cpu_time_per_call(lambda T: kernel.candidates(T, zero), wrist,
                                            bot.IK, eaik_goals)
    print(f"peers.{name}.closed_form_only.cpu_time_ours_eaik: {raw_cpu:.1f} us, {theirs_cpu:.1f} us "
          f"per call, {raw_cpu / theirs_cpu:.2f} x (the same work on both sides: every closed-form "
          f"candidate, no limits, no FK check; thread CPU time, best of {CPU_SWEEPS})")
    print(f"peers.{name}.all_solutions.python_formulation: {1e6 * np.mean(python_t):.1f} us mean "
          f"(the Python formulation the kernel ports, 200 goals)")
    backend = 1e6 * np.mean(backend_t)
    print(f"peers.{name}.all_solutions.eaik_as_backend: {backend:.1f} us mean "
          f"({1e6 * np.median(backend_t):.1f} us median), {backend / ours:.2f} x ours (EAIK's solutions "
          f"through the kernel's limits, FK check and ranking)")


CPU_SWEEPS = 5


def cpu_time_per_call(ours, our_goals, theirs, their_goals):
    """Mean thread CPU time per call (us) of each side, sweeping all goals, the sweeps alternating.

    On a shared machine the wall-clock mean counts every preemption of a few ms in full; the
    thread's CPU time does not, so this is close to the mean a quiet machine would give.
    """
    best = [np.inf, np.inf]
    for _ in range(CPU_SWEEPS):
        for side, (call, goals) in enumerate(((ours, our_goals), (theirs, their_goals))):
            start = time.thread_time()
            for T in goals:
                call(T)
            best[side] = min(best[side], time.thread_time() - start)
    return 1e6 * best[0] / len(our_goals), 1e6 * best[1] / len(their_goals)


def eaik_backend(bot, tip, T, Te, name):
    """solve_ik's all-solutions answer with EAIK as the closed form: its solutions (not least squares)
    through the kernel's wrap into the limits, FK check, duplicates, ranking, and the IKResult."""
    s = bot.IK(Te)
    Q = np.ascontiguousarray(s.Q[~np.asarray(s.is_LS, bool)])
    return _native_result(name, tip.rank(T, None, True, TOLERANCE, TOLERANCE, Q), time.perf_counter())


def numeric_peer(name):
    if name == "ur5":
        model = RobotModel.from_urdf(str(ROBOTS / "ur5.urdf"), None, "tool0")
        tip = "tool0"
    else:
        model = RobotModel.from_urdf(RobotModel.from_yaml(ROBOTS / f"{name}.yaml").to_urdf())
        tip = "tool"
    ets = rtb_ets(model)
    rng = np.random.default_rng(2015)
    Q = rng.uniform(model.lower, model.upper, (SAMPLES, model.n))
    goals = model.fk_batch(Q, tip)
    seed = 0.5 * (model.lower + model.upper)
    fk_error = max(np.abs(ets.fkine(q).A - T).max() for q, T in zip(Q[:100], goals[:100], strict=True))
    print(f"peers.{name}.rtb_fk_vs_ours: {fk_error:.1e} (same model if ~1e-15)")
    solve_ik(model, goals[0], seed=seed, solver="numeric", tip=tip)
    ets.ik_LM(goals[0], q0=seed)
    ours_ok, theirs_ok, ours_t, theirs_t, iterations = 0, 0, [], [], []
    ours_cpu, theirs_cpu, descheduled = [], [], 0      # thread CPU time: a preempted call's wait is not in it
    for T in goals:
        start, cpu = time.perf_counter(), time.thread_time()
        r = solve_ik(model, T, seed=seed, solver="numeric", tip=tip, timeout=TIMEOUT,
                     position_tolerance=TOLERANCE, orientation_tolerance=TOLERANCE)
        ours_t.append(time.perf_counter() - start)
        ours_cpu.append(time.thread_time() - cpu)
        ours_ok += r.success
        descheduled += not r.success and ours_cpu[-1] < 0.5 * TIMEOUT
        iterations.append(r.iterations)
        start, cpu = time.perf_counter(), time.thread_time()
        s = ets.ik_LM(T, q0=seed, tol=1e-12)      # E = ½eᵀe ≤ 1e-12: |e| ≤ 1.4e-6, inside our 1e-5
        elapsed = time.perf_counter() - start
        theirs_cpu.append(time.thread_time() - cpu)
        theirs_t.append(elapsed)
        if s.success and elapsed <= TIMEOUT and model.within_limits(s.q, 1e-12):
            e = pose_errors(model.fk(np.asarray(s.q, float), tip), T)
            theirs_ok += e[0] <= TOLERANCE and e[1] <= TOLERANCE
    ours, theirs = 1e3 * np.mean(ours_t), 1e3 * np.mean(theirs_t)
    print(f"peers.{name}.numeric.median_ours_rtb: {1e3 * np.median(ours_t):.3f} ms, "
          f"{1e3 * np.median(theirs_t):.3f} ms")
    ours_rate, theirs_rate = 100.0 * ours_ok / SAMPLES, 100.0 * theirs_ok / SAMPLES
    print(f"peers.{name}.numeric.ours: {ours_rate:.2f} % {mark(ours_rate, 99.9, '%', higher=True)}, "
          f"{ours:.3f} ms mean, {np.mean(iterations):.1f} iterations mean")
    print(f"peers.{name}.numeric.rtb_ik_LM: {theirs_rate:.2f} %, {theirs:.3f} ms mean")
    print(f"peers.{name}.numeric.ratio_ours_over_rtb: {ours / theirs:.2f} x  {mark(ours / theirs, 1.0, 'x')}")
    cpu_ours, cpu_theirs = 1e3 * np.mean(ours_cpu), 1e3 * np.mean(theirs_cpu)
    print(f"peers.{name}.numeric.cpu_time_ours_rtb: {cpu_ours:.3f} ms, {cpu_theirs:.3f} ms mean, "
          f"{cpu_ours / cpu_theirs:.2f} x; our failures descheduled (CPU time < half the budget): "
          f"{descheduled} of {SAMPLES - ours_ok}")


def run():
    import eaik
    import roboticstoolbox
    print(f"peers: eaik {getattr(eaik, '__version__', '1.2.2 (pinned)')}, roboticstoolbox "
          f"{roboticstoolbox.__version__}; {SAMPLES} goals per arm (ARM_BENCH_PEER_SAMPLES)")
    for name in ("puma560", "ur5"):
        analytic_peer(name)
    for name in ("ur5", "panda"):
        numeric_peer(name)
