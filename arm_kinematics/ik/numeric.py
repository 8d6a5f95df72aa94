"""Numeric inverse kinematics for any serial chain (F14 by iteration): Levenberg–Marquardt.

Each iteration takes the pose error of the tip in the base frame {B},

    e = [p_G − p;  log₃(R_G Rᵀ)]         (‖e_p‖ = position error, ‖e_o‖ = ∠(Rᵀ R_G))

the geometric Jacobian J of the tip in the same frame (F22), and the damped step

    Δq = (JᵀJ + λ I)⁻¹ Jᵀ e = Jᵀ (JJᵀ + λ I)⁻¹ e,       λ = c‖e‖² + λ₀

(the error-dependent damping of Sugihara 2011, "Solvability-unconcerned inverse kinematics by
the Levenberg–Marquardt method"): the damping vanishes at the solution, so convergence is
quadratic there, and grows far from it and at singularities. The n×n form is solved for
n ≤ 6, the 6×6 one for redundant arms, by Cholesky. Joint limits: q is projected onto the
limit box after each step, and a joint held at a limit that the gradient Jᵀe pushes further
out is left out of the next step (its column zeroed), so the others still move; a revolute
joint whose limits span a full turn (the UR5's ±2π) goes round by 2π instead of stopping.

A descent that stalls (‖e_p‖ + ‖e_o‖ not halved in STALL_ITERATIONS) or runs out of
iterations restarts from the best (nearest the goal by FK) of RESTART_CANDIDATES
configurations drawn uniformly inside the limits by a SplitMix64 generator seeded with
random_seed; the first start is the seed. For a fixed random_seed the sequence of starts —
and so the answer — is the same on every call, unless the steady-clock deadline cuts the
search short.

Redundant arms (n > 6): the first descent starts at the seed and every step is a damped
least-norm step, so a solution reachable from the seed is the one found; with all_solutions
the distinct solutions found are ranked nearest the seed first (by the caller).
A null-space pull towards the seed was tried and dropped: on the Panda benchmark it cut the
success rate from 99.8 % to 93 % and moved solutions only 3 % nearer the seed.

Two implementations of the same steps: the compiled one (``arm_kinematics._native.chain``,
chain_ik.hpp, on the chain kernel: ~0.5 µs per iteration, the steady clock checked in C, the
GIL released) answers by default; :func:`solve_numeric_reference` is this algorithm in numpy
on Pinocchio's FK and Jacobian, the readable formulation the tests compare it with, and the
fallback when the kernel is not built. The constants below drive both.
"""
import math
import secrets
import threading
import time
import weakref

import numpy as np
import pinocchio as pin

from arm_kinematics.ik.goals import pose_errors
from arm_kinematics.pinocchio_model import build_pinocchio_model

# Tuned with the compiled solver on the TRAC-IK protocol (10,000 goals each, UR5 and Panda) by
# iterations and CPU time per solve, which do not depend on the machine's load: c in 0.01–0.2,
# λ₀ in 1e-9–1e-4 (1e-4 slows the last digits: 5× the iterations), stall window 3–8, 1–64
# candidates. 16 candidates at w = 0.3 halve the Panda's worst case (1,031 → 544 iterations)
# for 7 % more CPU than 8 at w = 0.1; means are 12.7 (UR5) and 13.5 (Panda) iterations.
DAMPING_GAIN = 0.05           # c in λ = c‖e‖² + λ₀
DAMPING_FLOOR = 1e-9          # λ₀: keeps JᵀJ + λI invertible at exact singularities
MAX_ITERATIONS = 60           # per descent before a restart
STALL_ITERATIONS = 5          # restart when ‖e‖ has not halved over this many iterations
WRAP_FULL_TURNS = True        # a joint whose limits span ≥ 2π goes round instead of stopping
RESTART_CANDIDATES = 16       # random configurations drawn per restart; the descent starts ...
RESTART_WEIGHT = 0.3          # ... from the one with the least ‖e_p‖ + w ‖e_o‖ (m, w in m/rad)

TWO_PI = 2.0 * math.pi
_MASK64 = (1 << 64) - 1
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_backends = weakref.WeakKeyDictionary()
_backends_lock = threading.Lock()


def settings():
    """The constants above, in the order the compiled solver takes them."""
    return (DAMPING_GAIN, DAMPING_FLOOR, MAX_ITERATIONS, STALL_ITERATIONS, RESTART_CANDIDATES,
            RESTART_WEIGHT, WRAP_FULL_TURNS)


class PinocchioBackend:
    """Pinocchio model of one RobotModel (a frame for every named model frame), one Data per
    thread, and access to the model's compiled chain (:attr:`native`)."""

    def __init__(self, robot):
        self.model = build_pinocchio_model(robot)
        # weak: the backend is the value of a WeakKeyDictionary keyed by the robot, and the
        # compiled chain holds the robot's methods, so a strong reference would keep both alive
        self._robot = weakref.ref(robot)
        _ = robot.native             # built now, with the caches, outside any solve's time budget
        self.use_compiled = True     # False: the reference formulation answers (tests)
        self._local = threading.local()
        self._native_tips = {}

    @property
    def native(self):
        """The model's compiled chain, or None (not built, or use_compiled is False)."""
        robot = self._robot() if self.use_compiled else None
        return None if robot is None else robot.native

    @property
    def data(self):
        """This thread's pinocchio.Data (Data is scratch space and must not be shared)."""
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def frame_id(self, name):
        """Pinocchio's id of a model frame; also records the compiled chain's index of it."""
        frame_id = self.model.getFrameId(name)
        native = self.native
        if native is not None:
            self._native_tips[frame_id] = native.index(name)
        return frame_id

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
    The compiled solver answers; without it, :func:`solve_numeric_reference`.
    """
    random_seed = secrets.randbits(64) if random_seed is None else int(random_seed) & _MASK64
    native = backend.native
    if native is None:
        return solve_numeric_reference(backend, frame_id, B_G_T, seed, lower, upper, revolute,
                                       position_tolerance, orientation_tolerance, deadline, random_seed,
                                       all_solutions, active, max_attempts)
    tip = backend._native_tips.get(frame_id)
    if tip is None:
        tip = backend._native_tips[frame_id] = native.index(backend.model.frames[frame_id].name)
    return native.solve(tip, B_G_T, seed, lower, upper, active, position_tolerance, orientation_tolerance,
                        deadline - time.perf_counter(), random_seed, all_solutions, max_attempts, settings())


class SplitMix64:
    """The restart generator (Steele, Lea & Flood 2014), as chain_ik.hpp has it: uniform() in [0, 1)."""

    def __init__(self, seed):
        self.state = int(seed) & _MASK64

    def uniform(self):
        self.state = z = (self.state + 0x9E3779B97F4A7C15) & _MASK64
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return ((z ^ (z >> 31)) >> 11) * 2.0 ** -53


def project_into_limits(q, lower, upper, turnable):
    """q onto the limit box in place, turnable joints by whole turns; True if another joint stopped."""
    clamped = False
    for i, (x, lo, hi) in enumerate(zip(q.tolist(), lower.tolist(), upper.tolist(), strict=True)):
        if x > hi:
            if turnable[i]:
                q[i] = x - TWO_PI * math.ceil((x - hi) / TWO_PI)
            else:
                q[i], clamped = hi, True
        elif x < lo:
            if turnable[i]:
                q[i] = x + TWO_PI * math.ceil((lo - x) / TWO_PI)
            else:
                q[i], clamped = lo, True
    return clamped


def solve_numeric_reference(backend, frame_id, B_G_T, seed, lower, upper, revolute, position_tolerance,
                            orientation_tolerance, deadline, random_seed, all_solutions=False, active=None,
                            max_attempts=None):
    """:func:`solve_numeric` in numpy on Pinocchio: the same steps as the compiled solver."""
    model, data = backend.model, backend.data
    n = model.nq
    active = np.ones(n, bool) if active is None else np.asarray(active, bool)
    finite = np.isfinite(lower) & np.isfinite(upper)
    turnable = (WRAP_FULL_TURNS & revolute & finite & (upper - lower >= TWO_PI)).tolist()
    sample_lower = np.where(np.isfinite(lower), lower, np.where(np.isfinite(upper), upper - TWO_PI, -math.pi))
    sample_upper = np.where(np.isfinite(upper), upper, sample_lower + TWO_PI)
    start = np.minimum(np.maximum(seed, lower), upper)
    q = start.copy()
    rng = SplitMix64(random_seed)
    solutions, errors = [], []
    best = (math.inf, math.inf, math.inf, q.copy())        # score, ep, eo, q
    attempts = iterations = 0
    timed_out = False
    while True:
        attempts += 1
        history, clamped = [], False
        for _ in range(MAX_ITERATIONS):
            iterations += 1
            pin.computeJointJacobians(model, data, q)           # FK and all joint Jacobians
            T = pin.updateFramePlacement(model, data, frame_id).homogeneous
            J = pin.getFrameJacobian(model, data, frame_id, _LWA)   # [v; ω] of the tip, in {B}
            ep, eo = pose_errors(T, B_G_T)
            e = np.concatenate((B_G_T[:3, 3] - T[:3, 3], pin.log3(B_G_T[:3, :3] @ T[:3, :3].T)))
            if ep + eo < best[0]:
                best = (ep + eo, ep, eo, q.copy())
            if ep <= position_tolerance and eo <= orientation_tolerance:
                solutions.append(q.copy())
                errors.append((ep, eo))
                break
            history.append(ep + eo)
            if len(history) > STALL_ITERATIONS and ep + eo > 0.5 * history[-1 - STALL_ITERATIONS]:
                break                                             # stalled: restart
            if time.perf_counter() > deadline:
                timed_out = True
                break
            blocked = ~active
            if clamped:      # held at a limit that the gradient pushes further out: no part in the step
                g = J.T @ e
                blocked |= ((q <= lower) & (g < 0.0)) | ((q >= upper) & (g > 0.0))
            J[:, blocked] = 0.0
            damping = DAMPING_GAIN * (ep * ep + eo * eo) + DAMPING_FLOOR
            if n <= 6:
                step = np.linalg.solve(J.T @ J + damping * np.eye(n), J.T @ e)
            else:
                step = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), e)
            if not np.all(np.isfinite(step)):
                break                                             # numerically singular: restart
            q = q + step
            clamped = project_into_limits(q, lower, upper, turnable)
        if timed_out or (solutions and not all_solutions):
            break
        if max_attempts is not None and attempts >= max_attempts:
            break
        if time.perf_counter() > deadline:
            timed_out = True
            break
        # restart from the candidate whose tip is nearest the goal (FK only)
        best_candidate = math.inf
        for _ in range(RESTART_CANDIDATES):
            u = np.array([rng.uniform() for _ in range(n)])       # one draw per joint, frozen ones too
            c = np.where(active, sample_lower + (sample_upper - sample_lower) * u, start)
            if RESTART_CANDIDATES == 1:
                q = c
                break
            ep, eo = pose_errors(backend.fk(c, frame_id), B_G_T)
            if ep + RESTART_WEIGHT * eo < best_candidate:
                best_candidate, q = ep + RESTART_WEIGHT * eo, c
    return {"solutions": solutions, "errors": errors, "best_q": best[3], "best_position_error": best[1],
            "best_orientation_error": best[2], "attempts": attempts, "iterations": iterations,
            "timed_out": timed_out and not solutions}
