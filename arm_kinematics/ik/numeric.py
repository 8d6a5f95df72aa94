"""Numeric inverse kinematics for any serial chain (F14 by iteration): Levenberg–Marquardt.

Each iteration takes the pose error of the tip as the twist e = log₆(^tip_G T), ^tip_G T =
(^B_tip T)⁻¹ ^B_G T, in the tip frame (its rotation part is the rotation vector of Rᵀ R_goal;
‖^tip_G p‖ = ‖p_goal − p‖ is the position error), the geometric Jacobian J of the tip in the
same frame (Pinocchio, LOCAL), and the damped step

    Δq = (JᵀJ + λ I)⁻¹ Jᵀ e,       λ = c‖e‖² + λ₀

(the error-dependent damping of Sugihara 2011, "Solvability-unconcerned inverse kinematics by
the Levenberg–Marquardt method"): the damping vanishes at the solution, so convergence is
quadratic there, and grows far from it and at singularities. Joint limits: q is projected onto
the limit box after each step, and a joint held at a limit that the gradient Jᵀe pushes
further out is left out of the next step (its column zeroed), so the others still move; a
revolute joint whose limits span a full turn (the UR5's ±2π) goes round by 2π instead of
stopping at the limit.

A descent that stalls (‖e_p‖ + ‖e_o‖ not halved in 5 iterations) or runs out of iterations
restarts from the best (nearest the goal by FK) of 8 configurations drawn uniformly inside the
limits by ``np.random.default_rng(random_seed)``; the first start is the seed. For a fixed
random_seed the sequence of starts — and so the answer — is the same on every call, unless the
steady-clock (``time.perf_counter``) deadline cuts the search short.

Redundant arms (n > 6): the first descent starts at the seed and every step is a damped
least-norm step, so a solution reachable from the seed is the one found; with all_solutions
the distinct solutions found are ranked nearest the seed first (by the caller).
A null-space pull towards the seed was tried and dropped: on the Panda benchmark it cut the
success rate from 99.8 % to 93 % and moved solutions only 3 % nearer the seed.
The constants below were tuned on the TRAC-IK protocol (bench/bench_ik.py) by the success
rate within a fixed number of iterations, which does not depend on the machine's load.

FK and Jacobians come from one Pinocchio model per RobotModel, built once and cached
(model/data split; one Data per thread).
"""
import math
import threading
import time
import weakref

import numpy as np
import pinocchio as pin

from arm_kinematics.pinocchio_model import build_pinocchio_model

try:    # LAPACK gesv without np.linalg.solve's Python-side checks: 1 µs instead of 4 µs per step
    from numpy.linalg._umath_linalg import solve1 as _solve
except ImportError:    # pragma: no cover - other numpy layouts
    _solve = np.linalg.solve

DAMPING_GAIN = 0.05           # c in λ = c‖e‖² + λ₀ (tuned on the Panda and UR5 benchmarks)
DAMPING_FLOOR = 1e-9          # λ₀: keeps JᵀJ + λI invertible at exact singularities
MAX_ITERATIONS = 60           # per descent before a restart
STALL_ITERATIONS = 5          # restart when ‖e‖ has not halved over this many iterations
WRAP_FULL_TURNS = True        # a joint whose limits span ≥ 2π goes round instead of stopping
RESTART_CANDIDATES = 8        # random configurations drawn per restart; the descent starts ...
RESTART_WEIGHT = 0.1          # ... from the one with the least ‖e_p‖ + w ‖e_o‖ (m, w in m/rad)

TWO_PI = 2.0 * math.pi
_LOCAL = pin.ReferenceFrame.LOCAL
_backends = weakref.WeakKeyDictionary()
_backends_lock = threading.Lock()


class PinocchioBackend:
    """Pinocchio model of one RobotModel (a frame for every named model frame), one Data per thread."""

    def __init__(self, robot):
        self.model = build_pinocchio_model(robot)
        self._local = threading.local()
        self._limit_constants = {}

    @property
    def data(self):
        """This thread's pinocchio.Data (Data is scratch space and must not be shared)."""
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def frame_id(self, name):
        return self.model.getFrameId(name)

    def limit_constants(self, lower, upper, revolute):
        """(turnable joints or None, restart sampling box) for these limits, computed once.

        Restarts are drawn inside the limits; an infinite limit (continuous joint) gives one turn.
        """
        key = (lower.tobytes(), upper.tobytes(), revolute.tobytes())
        constants = self._limit_constants.get(key)
        if constants is None:
            turnable = np.isfinite(lower) & np.isfinite(upper) & (upper - lower >= TWO_PI) & revolute
            turnable = turnable if turnable.any() and WRAP_FULL_TURNS else None
            sample_lower = np.where(np.isfinite(lower), lower,
                                    np.where(np.isfinite(upper), upper - TWO_PI, -math.pi))
            sample_upper = np.where(np.isfinite(upper), upper, sample_lower + TWO_PI)
            constants = self._limit_constants[key] = (turnable, sample_lower, sample_upper)
        return constants

    def fk(self, q, frame_id):
        """^B_frame T(q) as a 4×4 array."""
        data = self.data
        pin.forwardKinematics(self.model, data, q)
        return pin.updateFramePlacement(self.model, data, frame_id).homogeneous


def backend_for(robot):
    """The cached :class:`PinocchioBackend` of `robot` (built on first use)."""
    with _backends_lock:
        backend = _backends.get(robot)
        if backend is None:
            backend = _backends[robot] = PinocchioBackend(robot)
        return backend


def solve_numeric(backend, frame_id, B_G_T, seed, lower, upper, revolute, position_tolerance,
                  orientation_tolerance, deadline, random_seed, all_solutions=False, active=None,
                  max_attempts=None):
    """LM with restarts (see the module docstring). Returns a dict.

    Keys: solutions (list of q reaching the goal within both tolerances, in the order found),
    errors ((position, orientation) error of each solution),
    best_q / best_position_error / best_orientation_error (the closest configuration reached),
    attempts, iterations, timed_out. `active` (n,) bool: joints that may move (others keep
    the seed). `deadline` is a ``time.perf_counter()`` value. Stops at the first solution
    unless all_solutions, in which case it uses the whole time (or max_attempts).
    """
    model, data = backend.model, backend.data
    n = model.nq
    goal = pin.SE3(B_G_T)
    frozen = None if active is None or active.all() else ~active
    rng = None                      # built at the first restart: most goals need none (~25 µs)
    diagonal = slice(None, None, n + 1)
    start = np.minimum(np.maximum(seed, lower), upper)
    turnable, sample_lower, sample_upper = backend.limit_constants(lower, upper, revolute)
    q = start.copy()
    solutions, errors, best = [], [], (np.inf, np.inf, np.inf, q.copy())
    attempts = iterations = 0
    timed_out = False
    while True:
        attempts += 1
        history = []
        clamped = False
        for _ in range(MAX_ITERATIONS):
            iterations += 1
            pin.computeJointJacobians(model, data, q)           # FK and all joint Jacobians
            tip_goal = pin.updateFramePlacement(model, data, frame_id).actInv(goal)   # ^tip_G T
            J = pin.getFrameJacobian(model, data, frame_id, _LOCAL)
            e = pin.log6(tip_goal).vector                        # [V⁻¹ p; log₃ R] of ^tip_G T
            ex, ey, ez = tip_goal.translation.tolist()           # Rᵀ (p_goal − p): same norm
            _, _, _, wx, wy, wz = e.tolist()
            ep, eo = math.sqrt(ex * ex + ey * ey + ez * ez), math.sqrt(wx * wx + wy * wy + wz * wz)
            score = ep + eo
            if score < best[0]:
                best = (score, ep, eo, q)                # q is never changed in place
            if ep <= position_tolerance and eo <= orientation_tolerance:
                solutions.append(q)
                errors.append((ep, eo))
                break
            history.append(score)
            if len(history) > STALL_ITERATIONS and score > 0.5 * history[-1 - STALL_ITERATIONS]:
                break                                     # stalled: restart
            if time.perf_counter() > deadline:
                timed_out = True
                break
            if frozen is not None:
                J[:, frozen] = 0.0
            if clamped:
                # joints held at a limit that the gradient pushes further out take no part
                g = J.T @ e
                blocked = ((q <= lower) & (g < 0.0)) | ((q >= upper) & (g > 0.0))
                if blocked.any():
                    J[:, blocked] = 0.0
            JT = J.T
            A = JT @ J
            A.flat[diagonal] += DAMPING_GAIN * (ep * ep + eo * eo) + DAMPING_FLOOR
            q_next = q + _solve(A, JT @ e)
            next_values = q_next.tolist()
            if not math.isfinite(sum(next_values)):
                break                                     # numerically singular step: restart
            q = np.minimum(np.maximum(q_next, lower), upper)
            clamped = q.tolist() != next_values
            if clamped and turnable is not None:
                # a joint whose limits span a full turn goes round (by the fewest turns) instead
                # of stopping at the limit
                over = turnable & (q != q_next)
                if over.any():
                    x, lo, hi = q_next[over], lower[over], upper[over]
                    q[over] = np.where(x > hi, x - TWO_PI * np.ceil((x - hi) / TWO_PI),
                                       x + TWO_PI * np.ceil((lo - x) / TWO_PI))
                    clamped = bool((q != q_next)[~turnable].any())
        if timed_out or (solutions and not all_solutions):
            break
        if max_attempts is not None and attempts >= max_attempts:
            break
        if time.perf_counter() > deadline:
            timed_out = True
            break
        if rng is None:
            rng = np.random.default_rng(random_seed)
        candidates = rng.uniform(sample_lower, sample_upper, (RESTART_CANDIDATES, n))
        if frozen is not None:
            candidates[:, frozen] = start[frozen]
        q = candidates[0]
        if RESTART_CANDIDATES > 1:
            # start from the candidate whose tip is nearest the goal (FK only, ~2 µs each)
            best_score = math.inf
            for c in candidates:
                pin.forwardKinematics(model, data, c)
                d = pin.updateFramePlacement(model, data, frame_id).actInv(goal)
                x, y, z = d.translation.tolist()
                u, v, w = pin.log3(d.rotation).tolist()
                score = (math.sqrt(x * x + y * y + z * z)
                         + RESTART_WEIGHT * math.sqrt(u * u + v * v + w * w))
                if score < best_score:
                    best_score, q = score, c
    return {"solutions": solutions, "errors": errors, "best_q": best[3], "best_position_error": best[1],
            "best_orientation_error": best[2], "attempts": attempts, "iterations": iterations,
            "timed_out": timed_out and not solutions}
