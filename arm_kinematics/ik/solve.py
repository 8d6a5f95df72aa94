"""solve_ik: one entry point for inverse kinematics (F14), closed form where the arm allows.

``solver="auto"`` uses a closed form when the model has one — Pieper's (F15, F16) for six
joints with a spherical wrist, subproblem decomposition (:mod:`arm_kinematics.ik.parallel`)
for six revolute joints with axes 2-3-4 or 3-4-5 parallel (the UR family), the planar 3R
solution for three parallel axes — and the numeric Levenberg–Marquardt solver otherwise.
Closed-form candidates are moved into the joint limits by ±2π where possible (others are
dropped), checked by FK against both tolerances, and ranked by distance to the seed (Euclidean
in joint space, 1 rad counted as 1 m; see :func:`arm_kinematics.ik.chain.seed_distance`). "No
solution" is a status, never an exception; malformed input raises ValueError naming the
argument. A goal outside the model's reach ball (:mod:`arm_kinematics.ik.reach`) is
NO_IK_SOLUTION before any solver runs.

Pieper's and the parallel-axes closed forms run compiled by default: one call into
``arm_kinematics._native.analytic_ik`` (:mod:`arm_kinematics.ik.native`) checks the goal and
the seed, solves, wraps, checks every solution by FK (the product of exponentials: a second
formulation, not the DH product) and ranks. The Python formulation (pieper.py, parallel.py,
the FK check by Pinocchio, the independent chain of :mod:`arm_kinematics.pinocchio_model`)
stays; it answers when the kernel is not built (one warning) or after
:func:`use_textbook_formulation`, and the tests compare the two on 10,000 goals per robot file.
Own kernel, not EAIK as a backend, by measurement (``./arm bench peers``, docs/bench.md): all
solutions in 1.4–1.7× EAIK's CPU time per call (PUMA 560, UR5; target ≤ 2×), while EAIK's
solutions put through the same limits, FK check and ranking take 1.7–2.6× this whole call, and
a binary wheel per CPython version would join the runtime.
"""
import math
import threading
import time
import weakref
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Optional

import numpy as np

from arm_kinematics.ik.chain import JointLimits, seed_distance, unique_rows
from arm_kinematics.ik.goals import check_transform, goal_in_base, pose_errors, tip_attachment
from arm_kinematics.ik.native import compiled_closed_form
from arm_kinematics.ik.numeric import backend_for, solve_numeric
from arm_kinematics.ik.parallel import parallel_axes_solver
from arm_kinematics.ik.pieper import pieper_solver
from arm_kinematics.ik.planar import planar_3r_solver
from arm_kinematics.ik.reach import beyond_reach, reach_ball
from arm_kinematics.transforms import inverse_transform

SOLVERS = ("auto", "analytic", "numeric")
SUCCESS, NO_IK_SOLUTION, TIMED_OUT = "SUCCESS", "NO_IK_SOLUTION", "TIMED_OUT"
NUMERIC_DUPLICATE = 1e-3   # rad | m: numeric solutions closer than this are one solution
CLOSED_FORM_DUPLICATE = 1e-7   # rad | m: closed-form branches meeting at a singularity

_first = itemgetter(0)   # sort key: the squared seed distance
_contexts = weakref.WeakKeyDictionary()
_contexts_lock = threading.Lock()


@dataclass
class IKResult:
    """What solve_ik found. Plain numpy and Python values.

    success: a solution within both tolerances and the joint limits was found.
    status: "SUCCESS", "NO_IK_SOLUTION" (none exists, or none within the limits) or
        "TIMED_OUT" (the numeric search ran out of time).
    q: the solution nearest the seed (n,), or None when success is False.
    solutions: every solution found, nearest the seed first (just [q] unless all_solutions).
    position_error (m), orientation_error (rad): of q; on failure of best_q, inf if none.
    best_q: on failure, the configuration that came closest (numeric only), else None.
    solver_used: "pieper", "parallel_axes", "planar_3r" or "numeric". solve_time: s (steady clock).
    """
    success: bool
    status: str
    q: Optional[np.ndarray]
    solutions: list
    position_error: float
    orientation_error: float
    solver_used: str
    solve_time: float
    message: str = ""
    best_q: Optional[np.ndarray] = None
    attempts: int = 0
    iterations: int = 0
    details: dict = field(default_factory=dict)


class _ModelContext:
    """What solve_ik derives from a model once: closed form, Pinocchio backend, limits, tips.

    ``compiled``: use the compiled closed form (``native``) when there is one; False keeps the
    Python (textbook) formulation, see :func:`use_textbook_formulation`.
    """

    def __init__(self, model, compiled=True):
        if model.n == 3:
            self.closed_form, why_not = planar_3r_solver(model)
            self.closed_form_name = "planar_3r"
        else:
            self.closed_form, why_not = pieper_solver(model)
            self.closed_form_name = "pieper"
            if self.closed_form is None:
                self.closed_form, why_not_parallel = parallel_axes_solver(model)
                if self.closed_form is not None:
                    self.closed_form_name, why_not = "parallel_axes", None
                else:
                    why_not = f"{why_not}; {why_not_parallel}"
        self.why_not_closed_form = why_not
        self.backend = backend_for(model)
        self.limits = JointLimits(model.lower, model.upper, model.is_revolute)
        lower, upper, revolute = model.lower, model.upper, model.is_revolute
        self.limits_arm = JointLimits(lower[:3], upper[:3], revolute[:3])       # Pieper's two halves
        self.limits_wrist = JointLimits(lower[3:], upper[3:], revolute[3:])
        self.mid_limits = mid_limits(model.lower, model.upper)
        self.mid_limits.setflags(write=False)          # shared default seed: never modified
        self.mid_limits_list = self.mid_limits.tolist()
        self.native = (compiled_closed_form(model, self.closed_form, self.closed_form_name, self.limits,
                                            self.mid_limits, CLOSED_FORM_DUPLICATE)
                       if compiled and self.closed_form is not None else None)
        self.native_tips = {}   # tip name → the kernel's Tip, for tips on the last link
        self.tips = {}
        self.reach = {}     # tip → (centre, radius) of the ball it cannot leave

    def tip(self, model, tip):
        """(k, Pinocchio frame id, (^k_tip T)⁻¹ or None for I) of a tip; ValueError naming `tip`."""
        entry = self.tips.get(tip) if isinstance(tip, str) else None
        if entry is None:
            k, k_tip_T = tip_attachment(model, tip)
            inverse = None if np.array_equal(k_tip_T, np.eye(4)) else inverse_transform(k_tip_T)
            entry = self.tips[tip] = (k, self.backend.frame_id(tip), inverse)
            centre, radius = self.reach[tip] = reach_ball(model, k, k_tip_T)
            if self.native is not None and k == model.n:
                offset = None if inverse is None else np.asarray(k_tip_T, float)
                self.native_tips[tip] = self.native.tip(offset, centre, radius)
        return entry


def mid_limits(lower, upper):
    """(lower + upper)/2, the default seed; 0 (or the finite limit) where a limit is infinite."""
    finite = np.isfinite(lower) & np.isfinite(upper)
    middle = np.where(finite, 0.5 * (np.where(finite, lower, 0.0) + np.where(finite, upper, 0.0)), 0.0)
    return np.clip(middle, lower, upper)


def _context(model):
    context = _contexts.get(model)
    if context is not None:
        return context
    with _contexts_lock:
        context = _contexts.get(model)
        if context is None:
            context = _contexts[model] = _ModelContext(model)
        return context


def use_textbook_formulation(model):
    """From now on solve_ik answers for `model` with the Python closed forms (pieper.py,
    parallel.py) and the Pinocchio FK check instead of the compiled kernel: the formulation the
    kernel is a port of, for comparisons and benchmarks. Returns the new context."""
    with _contexts_lock:
        context = _contexts[model] = _ModelContext(model, compiled=False)
    return context


def analytic_solver(model):
    """(solver, name, None) if `model` has a closed form here, else (None, name, why not)."""
    c = _context(model)
    return c.closed_form, c.closed_form_name, c.why_not_closed_form


def _positive(value, name):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a positive number, got {value!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name}: must be a positive finite number, got {value!r}")
    return value


def solve_ik(model, T_goal, seed=None, all_solutions=False, solver="auto", timeout=0.005, *,
             tip="tool", goal_frame="base", position_tolerance=1e-5, orientation_tolerance=1e-5,
             random_seed=0, max_attempts=None):
    """F14 (F15, F16). Joint values that place `tip` at the goal {G}.

    T_goal: 4×4 ^B_G T (goal_frame="base", or the file's base frame name) or ^S_G T
        (goal_frame="station": mapped through ^B_S T, F14).
    seed: (n,) joint values the answer should be near; default mid-limits. Values outside the
        limits are allowed (the numeric search starts from the seed clipped into them).
    all_solutions: return every solution (closed form: all of up to 8; numeric: all distinct
        ones found until the timeout or max_attempts).
    solver: "auto" (closed form if the model has one, else numeric), "analytic", "numeric".
    timeout: s, steady clock; bounds the numeric search (the closed form needs ~tens of µs
        and ignores it), counted once the model's caches exist (a model's first call builds
        them, outside the budget; solve_time includes it).
    tip: the frame to place ("tool" {T}, "wrist" {W}, or any frame on a link; a frame on link
        k < n moves joints 1..k only, numerically).
    position_tolerance (m, default 1e-5) and orientation_tolerance (rad, default 1e-5): the
        accepted errors ‖p − p_goal‖ and ∠(Rᵀ R_goal), as in the TRAC-IK benchmark.
    random_seed: seeds the numeric restarts (same value, same answer). max_attempts: cap on
        numeric descents (None: until the timeout).

    >>> from arm_kinematics import RobotModel
    >>> m = RobotModel.from_yaml("config/robots/puma560.yaml")
    >>> q = np.array([0.3, -0.8, 0.2, 0.5, -0.7, 1.0])
    >>> r = solve_ik(m, m.fk(q), seed=q + 0.05, all_solutions=True)
    >>> r.status, r.solver_used, len(r.solutions) > 1, bool(np.allclose(r.q, q))
    ('SUCCESS', 'pieper', True, True)
    """
    start = time.perf_counter()
    # The compiled closed form in one call (it checks the goal and the seed itself) when every
    # other argument is plainly valid; anything else, or a goal or seed it refuses, takes the full
    # path below, whose checks raise the ValueError naming the argument.
    if ((solver == "auto" or solver == "analytic") and goal_frame == "base" and max_attempts is None
            and type(tip) is str and type(timeout) is float and 0.0 < timeout < _INF
            and type(position_tolerance) is float and 0.0 < position_tolerance < _INF
            and type(orientation_tolerance) is float and 0.0 < orientation_tolerance < _INF):
        context = _contexts.get(model)
        native = context.native_tips.get(tip) if context is not None else None
        if native is not None:
            out = native.solve(T_goal, seed, all_solutions, position_tolerance, orientation_tolerance)
            if out[0] < _BAD_GOAL:
                return _native_result(context.closed_form_name, out, start)
    T_goal = check_transform(T_goal, "T_goal")
    if solver not in SOLVERS:
        raise ValueError(f"solver: must be one of {', '.join(SOLVERS)}, got {solver!r}")
    # a positive finite float passes unchanged; anything else goes through the full check
    if not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = _positive(timeout, "timeout")
    if not (type(position_tolerance) is float and 0.0 < position_tolerance < math.inf):
        position_tolerance = _positive(position_tolerance, "position_tolerance")
    if not (type(orientation_tolerance) is float and 0.0 < orientation_tolerance < math.inf):
        orientation_tolerance = _positive(orientation_tolerance, "orientation_tolerance")
    if max_attempts is not None and (not isinstance(max_attempts, int) or max_attempts < 1):
        raise ValueError(f"max_attempts: must be a positive integer or None, got {max_attempts!r}")
    context = _context(model)
    # the budget is the search's: building a model's caches on its first call (tens of ms:
    # Pinocchio model, closed-form detection) must not eat it
    search_start = time.perf_counter()
    if seed is None:
        seed = context.mid_limits
        seed_list = context.mid_limits_list
    else:
        try:
            seed = np.asarray(seed, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"seed: must be {model.n} joint values, got {seed!r}") from None
        seed_list = seed.tolist() if seed.shape == (model.n,) else None
        if seed_list is None or not math.isfinite(sum(seed_list)):
            try:
                seed = model.check_configuration(seed)
            except ValueError as e:
                raise ValueError(f"seed: {e}") from None
            seed_list = seed.tolist()
    k, frame_id, tip_k_T = context.tip(model, tip)
    B_G_T = goal_in_base(model, T_goal, goal_frame)
    closed_form = context.closed_form
    if solver == "analytic" and (closed_form is None or k != model.n):
        why = context.why_not_closed_form if closed_form is None else f"tip {tip!r} is not on the last link"
        raise ValueError(f"solver: 'analytic' is not available for {model.name}: {why}")
    tolerances = (position_tolerance, orientation_tolerance)
    centre, radius = context.reach[tip]
    distance = beyond_reach(centre, radius, B_G_T[:3, 3], position_tolerance)
    if distance is not None:
        name = context.closed_form_name if closed_form is not None and solver != "numeric" else "numeric"
        return _out_of_reach(name, distance, radius, start)
    native = context.native_tips.get(tip) if solver != "numeric" else None
    out = native.solve(B_G_T, seed_list, all_solutions, *tolerances) if native is not None else (_BAD_GOAL,)
    if out[0] < _BAD_GOAL:
        return _native_result(context.closed_form_name, out, start)
    if closed_form is not None and k == model.n and solver != "numeric":
        B_N_T = B_G_T if tip_k_T is None else B_G_T @ tip_k_T        # F14: the goal for {N}
        result = _closed_form(context, frame_id, B_G_T, B_N_T, seed, all_solutions, tolerances, seed_list)
    else:
        result = _numeric(model, context.backend, frame_id, B_G_T, seed, all_solutions, tolerances,
                          search_start + timeout, random_seed, k, max_attempts)
        if closed_form is None and solver == "auto":
            result.details["why_not_analytic"] = context.why_not_closed_form
    result.solve_time = time.perf_counter() - start
    return result


def _out_of_reach(name, distance, radius, start):
    return IKResult(False, NO_IK_SOLUTION, None, [], math.inf, math.inf, name, time.perf_counter() - start,
                    f"the goal is out of reach: {distance:.4g} m from the base of joint 1, "
                    f"the arm reaches at most {radius:.4g} m",
                    details={"reach_radius": radius, "goal_distance": distance})


_SOLVED, _OUT_OF_REACH, _NO_CANDIDATE, _NONE_FITS, _BAD_GOAL = range(5)   # analytic_ik's codes
_INF = math.inf
_COUNTS = [f"{k} solution(s)" for k in range(33)]


def _native_result(name, out, start):
    """The IKResult of the compiled closed form's answer `out` (see analytic_ik_solve.hpp)."""
    code, elapsed = out[0], time.perf_counter() - start
    if code == _SOLVED:
        _, q, solutions, ep, eo, candidates, outside = out
        return IKResult(True, SUCCESS, q, solutions, ep, eo, name, elapsed, _COUNTS[len(solutions)],
                        details={"candidates": candidates, "outside_limits": outside})
    if code == _OUT_OF_REACH:
        return _out_of_reach(name, out[1], out[2], start)
    if code == _NO_CANDIDATE:
        return IKResult(False, NO_IK_SOLUTION, None, [], math.inf, math.inf, name, elapsed,
                        _NO_CANDIDATE_MESSAGE)
    _, reaching, candidates, outside = out
    return IKResult(False, NO_IK_SOLUTION, None, [], math.inf, math.inf, name, elapsed,
                    _none_fits_message(reaching),
                    details={"candidates": candidates, "outside_limits": outside})


_NO_CANDIDATE_MESSAGE = "the goal is out of reach (no closed-form candidate)"


def _none_fits_message(reaching):
    return (f"{reaching} candidate(s) reach the goal, none within the joint limits" if reaching
            else "no closed-form candidate reaches the goal within the tolerances")


def _nearest_pieper(context, frame_id, B_G_T, B_N_T, s, tolerances):
    """Only the solution nearest the seed, by branch and bound over Pieper's two subproblems.

    The squared distance of joints 1–3 bounds that of the whole solution from below, so the
    position solutions are taken nearest first and the wrist is solved only while one of them
    can still beat the best complete solution. None when the bound cannot settle it (an FK
    check failed): the caller then ranks every solution. `s`: the seed as a list of floats.
    Only the returned solution is checked by FK (the others are never needed).
    """
    solver = context.closed_form
    goal, positions = solver.position_solutions(B_N_T, s)
    arms, _ = context.limits_arm.rank(positions, s)      # wrap_into_limits for joints 1–3 only
    rank_wrist, s_wrist = context.limits_wrist.rank, s[3:]
    found, best, bound = [], math.inf, math.inf
    for d_arm, index, q_arm in arms:
        if found and d_arm >= best:
            bound = d_arm
            break
        wrists, _ = rank_wrist(solver.wrist_solutions(goal, positions[index]), s_wrist)
        for d_wrist, _, q_wrist in wrists:
            distance = d_arm + d_wrist
            found.append((distance, q_arm + q_wrist))
            if distance < best:
                best = distance
    if len(found) > 1:
        found.sort(key=_first)               # stable: ties keep the order they were found in
    backend = context.backend
    for distance, values in found:
        if distance > bound:
            return None
        q = np.array(values)
        e = pose_errors(backend.fk(q, frame_id), B_G_T)
        if e[0] <= tolerances[0] and e[1] <= tolerances[1]:
            return IKResult(True, SUCCESS, q, [q.copy()], e[0], e[1], "pieper", 0.0, "1 solution")
    return None


def _closed_form(context, frame_id, B_G_T, B_N_T, seed, all_solutions, tolerances, seed_list=None):
    name, backend = context.closed_form_name, context.backend
    if seed_list is None:
        seed_list = seed.tolist()
    if name == "pieper" and not all_solutions:
        result = _nearest_pieper(context, frame_id, B_G_T, B_N_T, seed_list, tolerances)
        if result is not None:
            return result
    candidates = context.closed_form.solve(B_N_T, seed_list)
    if not candidates:
        return IKResult(False, NO_IK_SOLUTION, None, [], math.inf, math.inf, name, 0.0, _NO_CANDIDATE_MESSAGE)
    ranked, outside = context.limits.rank(candidates, seed_list)      # wrap_into_limits
    solutions, kept, errors = [], [], None
    fk, (position_tolerance, orientation_tolerance) = backend.fk, tolerances
    for _, _, values in ranked:
        if all_solutions and any(_same(values, other) for other in kept):
            continue
        q = np.array(values)
        e = pose_errors(fk(q, frame_id), B_G_T)
        if e[0] <= position_tolerance and e[1] <= orientation_tolerance:
            solutions.append(q)
            kept.append(values)
            errors = errors or e
            if not all_solutions:
                break
    details = {"candidates": len(candidates), "outside_limits": outside}
    if not solutions:
        reaching = sum(1 for c in candidates if _reaches(backend, frame_id, np.array(c), B_G_T, tolerances))
        return IKResult(False, NO_IK_SOLUTION, None, [], math.inf, math.inf, name, 0.0,
                        _none_fits_message(reaching), details=details)
    return IKResult(True, SUCCESS, solutions[0].copy(), solutions, errors[0], errors[1], name, 0.0,
                    f"{len(solutions)} solution(s)", details=details)


def _same(a, b):
    """Two closed-form solutions (lists of floats) within CLOSED_FORM_DUPLICATE in every joint.

    Plain Python: for six floats this is ~10× faster than a numpy max-abs reduction.
    """
    for x, y in zip(a, b, strict=True):
        if x - y > CLOSED_FORM_DUPLICATE or y - x > CLOSED_FORM_DUPLICATE:
            return False
    return True


def _reaches(backend, frame_id, q, B_G_T, tolerances):
    e = pose_errors(backend.fk(q, frame_id), B_G_T)
    return e[0] <= tolerances[0] and e[1] <= tolerances[1]


def _numeric(model, backend, frame_id, B_G_T, seed, all_solutions, tolerances, deadline,
             random_seed, k, max_attempts):
    active = None if k == model.n else np.arange(model.n) < k
    out = solve_numeric(backend, frame_id, B_G_T, seed, model.lower, model.upper, model.is_revolute,
                        tolerances[0], tolerances[1], deadline, random_seed, all_solutions, active,
                        max_attempts)
    counts = {"attempts": out["attempts"], "iterations": out["iterations"]}
    if not out["solutions"]:
        status = TIMED_OUT if out["timed_out"] else NO_IK_SOLUTION
        message = (f"no solution within the timeout ({out['attempts']} descents)" if out["timed_out"]
                   else f"no solution in {out['attempts']} descents")
        return IKResult(False, status, None, [], out["best_position_error"], out["best_orientation_error"],
                        "numeric", 0.0, message, best_q=out["best_q"], **counts)
    if len(out["solutions"]) == 1:          # the usual answer: nothing to rank
        q = out["solutions"][0]
        ep, eo = out["errors"][0]
        return IKResult(True, SUCCESS, q.copy(), [q.copy()], ep, eo, "numeric", 0.0, "1 solution(s)",
                        **counts)
    Q = np.array(out["solutions"])
    Q = Q[unique_rows(Q, np.argsort(seed_distance(Q, seed), kind="stable"), NUMERIC_DUPLICATE)]
    ep, eo = pose_errors(backend.fk(Q[0], frame_id), B_G_T)
    return IKResult(True, SUCCESS, Q[0].copy(), [q.copy() for q in Q], ep, eo, "numeric", 0.0,
                    f"{len(Q)} solution(s)", **counts)
