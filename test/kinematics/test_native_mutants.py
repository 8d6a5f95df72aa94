"""Holes the mutation run of the C++ kernels found (tools/mutate_native.py, docs/mutation/
arm_kinematics.native.md): each test fails on the mutants named in its docstring.

The references are independent of the kernels: numpy products of the chain's own factors, the
Python formulation the kernel mirrors (pieper.py's raw candidates, goals.check_transform) and
the closed-form edge cases built here by hand. Randomness is seeded.
"""
import math

import numpy as np
import pytest
from robot_samples import ROBOTS, load
from test_ik_analytic import variant

import arm_kinematics._native as native_kernels
from arm_kinematics.ik import solve_ik
from arm_kinematics.ik.goals import check_transform, pose_errors
from arm_kinematics.ik.solve import _BAD_GOAL, _context


def ready_tip(model, tip="tool"):
    solve_ik(model, model.fk(np.zeros(model.n)), tip=tip)       # builds the kernel's Tip
    return _context(model).native_tips[tip]


def rz(q):
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def tz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def bare_chain(pre, post, revolute):
    """The compiled Chain of these factors alone (frames: base, tool at the last link)."""
    n = len(pre)
    as_q = lambda q: np.asarray(q, dtype=float)        # noqa: E731 - the model's converters' role
    return native_kernels.load("chain").Chain(pre, post, revolute, {"base": 0, "tool": 1},
                                              [(0, None), (n, None)], as_q, as_q, lambda name: 0)


# ---- analytic_ik: the goal check at its tolerance (analytic_ik_chain.hpp valid_transform) ------
def test_a_goal_exactly_at_the_rotation_tolerance_is_the_kernel_s_as_it_is_python_s():
    """`worst <= rotation_atol` → `<`: a rotation whose worst |RᵀR − I| entry is exactly 1e-9
    (columns 0 and 1 at a dot product of 1e-9, every norm 1 in floats) is accepted by
    goals.check_transform, so the kernel must not refuse it; 2e-9 is refused by both."""
    m = load(ROBOTS / "puma560.yaml")
    tip = ready_tip(m)
    at, beyond = m.fk(np.full(6, 0.2)), m.fk(np.full(6, 0.2))
    for T, off in ((at, 1e-9), (beyond, 2e-9)):
        T[:3, :3] = np.eye(3)
        T[0, 1] = off
    check_transform(at, "T_goal")
    assert tip.solve(at, None, True, 1e-5, 1e-5)[0] < _BAD_GOAL
    with pytest.raises(ValueError, match="not orthonormal"):
        check_transform(beyond, "T_goal")
    assert tip.solve(beyond, None, True, 1e-5, 1e-5)[0] == _BAD_GOAL


def test_the_kernel_takes_its_rotation_tolerance_from_its_own_slot(monkeypatch):
    """`rotation_atol = tolerances[1]` → `tolerances[0]` (the limit slack): both are 1e-9, so
    only a model built with another slack tells them apart (the wrapping slack of 1e-6 here)."""
    import arm_kinematics.ik.native as native_ik

    monkeypatch.setattr(native_ik, "LIMIT_SLACK", 1e-6)
    m = load(ROBOTS / "puma560.yaml")
    tip = ready_tip(m)
    T = m.fk(np.full(6, 0.2))
    T[:3, :3] = np.eye(3)
    T[0, 1] = 2e-9                                        # beyond 1e-9, within 1e-6
    assert tip.solve(T, None, True, 1e-5, 1e-5)[0] == _BAD_GOAL


def test_the_kernel_s_answer_codes_are_the_ones_solve_reads():
    """solve.py reads the kernel's codes as range(5); the module exports them (and BAD_SEED).
    `... < 0 || ...` → `&&` in the module's set-up skipped adding OUT_OF_REACH."""
    from arm_kinematics.ik import solve as solve_module

    kernel = native_kernels.load("analytic_ik")
    names = ["SOLVED", "OUT_OF_REACH", "NO_CANDIDATE", "NONE_FITS", "BAD_GOAL", "BAD_SEED"]
    assert [getattr(kernel, name) for name in names] == list(range(6))
    assert [getattr(solve_module, f"_{name}") for name in names[:5]] == list(range(5))


# ---- analytic_ik: reading arguments (analytic_ik_load.hpp read_doubles) -------------------------
def test_the_kernel_reads_only_a_4x4_goal():
    """`view.shape[1] == cols` → `shape[0]`: a (4, 5) float array passed the shape check."""
    m = load(ROBOTS / "ur5.yaml")
    ready_tip(m)
    kernel = _context(m).native
    seed = [0.0] * 6
    assert len(kernel.candidates(m.fk(np.full(6, 0.3)), seed)) > 0
    for goal in (np.zeros((4, 5)), np.zeros((5, 4)), np.zeros((4, 4, 1)), np.zeros(16)):
        with pytest.raises(ValueError, match="candidates: a float 4x4 goal"):
            kernel.candidates(goal, seed)


def test_a_little_endian_buffer_is_read_as_a_native_one():
    """ctypes arrays export the buffer format "<d" (numpy exports "d"): `strcmp(view.format,
    "<d") == 0` → `== 1` refused them. The same goal and seed as numpy arrays and as "<d"
    buffers give the same candidates and the same answer. (Through a memoryview: a ctypes
    array itself exports no strides, and the kernel reads view.strides unchecked — it crashes
    on one; reported in docs/mutation/arm_kinematics.native.md.)"""
    import ctypes

    m = load(ROBOTS / "puma560.yaml")
    tip = ready_tip(m)
    kernel = _context(m).native
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    T, seed = m.fk(q), q + 0.05
    T_c = ((ctypes.c_double * 4) * 4)()
    for i in range(4):
        T_c[i][:] = T[i].tolist()
    T_c, seed_c = memoryview(T_c), memoryview((ctypes.c_double * 6)(*seed))
    assert T_c.format == seed_c.format == "<d"
    assert kernel.candidates(T_c, seed_c) == kernel.candidates(T, seed.tolist())
    ours, theirs = tip.solve(T_c, seed_c, True, 1e-5, 1e-5), tip.solve(T, seed, True, 1e-5, 1e-5)
    assert ours[0] == theirs[0] == 0 and np.array_equal(ours[1], theirs[1])


def test_a_ctypes_goal_is_solved_as_a_numpy_goal():
    """In a child process: the crash it was (read_doubles read the NULL strides a ctypes array
    exports; found by the C++ mutation sample) would take pytest down with it."""
    import subprocess
    import sys
    from pathlib import Path

    code = """if True:
        import ctypes, sys
        import numpy as np
        sys.path.insert(0, "test")
        from robot_samples import ROBOTS, load
        from arm_kinematics.ik import solve_ik
        m = load(ROBOTS / "puma560.yaml")
        T = m.fk(np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5]))
        solve_ik(m, T)                    # the kernel's Tip is ready: the goal goes to it as it is
        goal = ((ctypes.c_double * 4) * 4)()
        for i in range(4):
            goal[i][:] = T[i].tolist()
        a, b = solve_ik(m, goal, all_solutions=True), solve_ik(m, T, all_solutions=True)
        assert a.success and np.array_equal(np.array(a.solutions), np.array(b.solutions))
    """
    root = Path(__file__).resolve().parents[2]
    run = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120,
                         env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"})
    assert run.returncode == 0, run.stderr[-500:]


# ---- analytic_ik: Pieper's prismatic joint 3 at the edge of its reach (analytic_ik_pieper.hpp) --
def test_stanford_wrist_centre_at_the_edge_of_reach_gives_the_python_candidates():
    """A prismatic joint 3 with a1 = 0 (the Stanford arm): w² + 2bw + K0 − r = 0 with the
    discriminant just below 0 (within REACH_SLACK) has the one root w = −b. `w3[0] = -b` →
    `w3[1]` left w3[0] unset; no goal of the other tests lands on that edge. The Stanford arm's
    b = d2 cos(α3) is 1e-17 (α3 = 90°), as good as the 0.0 an unset w3[0] reads: α3 = 1.2 rad
    makes b = 0.056 m."""
    m = variant("stanford", joints={2: {"alpha": 1.2}})
    ready_tip(m)
    context = _context(m)
    s = context.closed_form
    assert (s.case, s.prismatic3) == ("a1=0", True)
    K0 = s.k_const + s.kA * math.cos(s.theta3) + s.kB * math.sin(s.theta3)
    b = s.d2 * s.ca2
    assert abs(b) > 0.05
    radius = math.sqrt(K0 - b * b)                       # disc = b² − K0 + r = 0 there
    rng = np.random.default_rng(3)
    for shrink in (1e-9, 1e-10):
        direction = rng.normal(size=3)
        G = np.eye(4)                                    # ^0_6 T: wrist centre just inside
        G[:3, 3] = direction / np.linalg.norm(direction) * radius * (1.0 - shrink)
        W = np.linalg.inv(s.prefix_inv) @ G @ np.linalg.inv(s.suffix_inv)    # the goal in {B}
        seed = [0.1] * 6
        theirs = np.array(context.closed_form.solve(W, seed))
        ours = np.array(context.native.candidates(W, seed))
        assert len(theirs) > 0 and ours.shape == theirs.shape
        for c in theirs:
            assert np.abs(ours - c).max(axis=1).min() <= 1e-8


# ---- chain: identity factors skipped (chain_math.hpp is_identity) -------------------------------
def test_a_pure_z_translation_is_not_taken_for_the_identity():
    """`T.p[2] == 0.0` → `T.p[3]`: reading past p[] reads the next factor's R[0]; a joint whose
    pre is a pure translation along z and whose post has R[0] = 0 (a URDF joint turning about x:
    post = Aᵀ with A ẑ = x̂) then lost its translation. Against the numpy product."""
    A_T = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    unit_y = np.eye(4)
    unit_y[1, 3] = 1.0                 # `T.p[1] == 0.0` → `== 1.0` took exactly this for the identity
    pre, post = [tz(0.3), tz(-0.2), unit_y], [A_T, A_T, np.eye(4)]
    chain = bare_chain(pre, post, [True, True, False])
    for q in np.random.default_rng(4).uniform(-math.pi, math.pi, (20, 3)):
        expected = pre[0] @ rz(q[0]) @ post[0] @ pre[1] @ rz(q[1]) @ post[1] @ pre[2] @ tz(q[2])
        assert np.abs(chain.fk(q) - expected).max() <= 1e-12


def random_factors(rng, n):
    """n (pre, post) pairs: random rotations and offsets, exactly as the Chain reads them."""
    def transform():
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        T = np.eye(4)
        T[:3, :3] = Q * np.sign(np.linalg.det(Q))
        T[:3, 3] = rng.uniform(-0.2, 0.2, 3)
        return T
    return [transform() for _ in range(n)], [transform() for _ in range(n)]


def test_the_longest_chain_the_kernel_takes_is_computed_whole():
    """MAX_JOINTS = 32 joints: link_frames_batch's stack buffer `frames[MAX_JOINTS + 1]` (→ `- 1`
    overflowed only past 30 joints; every robot here has at most 7) against the numpy products;
    33 joints are refused."""
    rng = np.random.default_rng(32)
    n = native_kernels.load("chain").MAX_JOINTS
    pre, post = random_factors(rng, n)
    revolute = [bool(k % 3) for k in range(n)]
    chain = bare_chain(pre, post, revolute)
    Q = rng.uniform(-1.0, 1.0, (3, n))
    frames = chain.link_frames_batch(Q)
    assert frames.shape == (3, n + 1, 4, 4)
    for k, q in enumerate(Q):
        T = np.eye(4)
        for i in range(n):
            T = T @ pre[i] @ (rz(q[i]) if revolute[i] else tz(q[i])) @ post[i]
            assert np.abs(frames[k, i + 1] - T).max() <= 1e-12
        assert np.abs(chain.fk(q) - T).max() <= 1e-12
    pre, post = random_factors(rng, n + 1)
    with pytest.raises(ValueError, match="at most 32"):
        bare_chain(pre, post, [True] * (n + 1))


# ---- chain: frame names (chain.cpp) ---------------------------------------------------------------
def test_an_unknown_frame_name_raises_the_model_s_error_in_every_call():
    """`t < 0 ? -1 : frame_index(...)` → `-0`: an unknown tip name left the error set and went
    on with frame 0 (jacobian_batch's tip was never given a bad name)."""
    from arm_kinematics.model import UnknownFrameError

    m = load(ROBOTS / "puma560.yaml")
    q, Q = np.full(6, 0.3), np.full((2, 6), 0.3)
    calls = [lambda: m.fk(q, "nope"), lambda: m.fk(q, "tool", "nope"),
             lambda: m.jacobian(q, "nope"), lambda: m.jacobian(q, "base", "nope"),
             lambda: m.fk_batch(Q, "nope"), lambda: m.jacobian_batch(Q, "nope"),
             lambda: m.jacobian_batch(Q, "base", "nope"), lambda: m.jacobian_batch(Q, tip="nope"),
             lambda: m.native.index("nope")]
    for call in calls:
        with pytest.raises(UnknownFrameError, match="unknown frame 'nope'"):
            call()
    J = m.jacobian_batch(Q, "base", "link_3")[0]
    assert np.abs(J - m.jacobian_from_axes(q, "base", "link_3")).max() < 1e-12


# ---- analytic_ik: the quartic's root at u3 = ∞ (analytic_ik_pieper.hpp quartic_revolute) --------
@pytest.mark.parametrize("delta", [1e-6, 1e-7, 1e-8, 0.0])
def test_joint_3_near_a_half_turn_gives_the_python_candidates(delta):
    """ψ3 = π + δ: u3 = tan(ψ3/2) → ∞ and the quartic's leading coefficient → 0; ψ3 = π is added
    when |poly[0]| <= 1e-9 · scale. `1e-9 * scale` → `1e-9 / scale` (scale < 1 for an arm of
    tenths of a metre) added π for δ where the quartic still has its large root."""
    from test_ik_analytic import random_spherical_wrist_arm

    m = random_spherical_wrist_arm(0)
    ready_tip(m)
    context = _context(m)
    s = context.closed_form
    assert s.case == "quartic"
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 6)
        q[2] = math.pi + delta - s.offsets[2]
        W = m.fk(q, "wrist")
        seed = rng.uniform(-1.0, 1.0, 6).tolist()
        ours = np.array(context.native.candidates(W, seed))
        theirs = np.array(context.closed_form.solve(W, seed))
        assert ours.shape == theirs.shape
        for c in theirs:
            assert np.abs(ours - c).max(axis=1).min() <= 1e-6


# ---- chain: batches (chain_py.hpp view_batch) ------------------------------------------------------
@pytest.mark.parametrize("row", [0, 2])
def test_a_non_finite_value_in_any_row_of_a_batch_is_refused(row):
    """view_batch's finiteness scan `for (k = 0; ...)` → `k = 1` let a NaN in the first row
    through (the tests had one in row 1 only). Every batch call names the row, as the model's
    check_batch does."""
    m = load(ROBOTS / "puma560.yaml")
    for bad in (np.nan, np.inf):
        Q = np.zeros((3, 6))
        Q[row, 4] = bad
        for call in (m.fk_batch, m.jacobian_batch, m.link_frames_batch):
            with pytest.raises(ValueError, match=rf"not finite in row\(s\) \[{row}\]"):
                call(Q)


# ---- chain: the numeric IK's arguments and frozen joints (chain.cpp solve, chain_ik.hpp) ----------
def test_a_frozen_first_joint_and_unbounded_limits_as_lists_alike_in_both_descents():
    """solve_ik freezes only joints beyond the tip, never joint 1: `for (i = 0; ...)` → `i = 1`
    in the step's blocking loop moved a frozen joint 1. Limits given as lists with an infinite
    bound go through numpy (read_values' second read, `finite=false` → `true` refused them).
    The compiled descent against solve_numeric_reference (the same steps, the same restarts)."""
    import time

    from robot_samples import sample

    from arm_kinematics.ik.numeric import solve_numeric, solve_numeric_reference

    m = load(ROBOTS / "puma560.yaml")
    context = _context(m)
    _, frame_id, _ = context.tip(m, "tool")
    active = np.array([False, True, True, True, True, True])
    lower, upper = m.lower.tolist(), m.upper.tolist()
    upper[5] = math.inf
    rng = np.random.default_rng(11)
    for q in sample(m, rng, 4):
        seed = q + rng.uniform(-0.3, 0.3, 6)
        seed[0] = q[0]
        args = (context.backend, frame_id, m.fk(q), seed, lower, upper, m.is_revolute, 1e-9, 1e-9,
                time.perf_counter() + 30.0, 7)
        a = solve_numeric(*args, active=active, max_attempts=2)
        b = solve_numeric_reference(*args[:4], np.array(lower), np.array(upper), *args[6:], active=active,
                                    max_attempts=2)
        assert a["best_q"][0] == seed[0] and b["best_q"][0] == seed[0]
        assert np.abs(np.asarray(a["best_q"]) - np.asarray(b["best_q"])).max() <= 1e-9
        assert len(a["solutions"]) == len(b["solutions"])


# ---- analytic_ik: the shoulder singularity's threshold (analytic_ik_pieper.hpp PIEPER_SINGULAR) ---
@pytest.mark.parametrize("offset", [2e-12, 3e-12, 5e-13])
def test_a_wrist_centre_picometres_off_axis_1_alike(offset):
    """PIEPER_SINGULAR = 1e-24 m² (pieper.SINGULAR): a wrist centre 2 or 3 pm off axis 1 has its
    own joint-1 angle, 0.5 pm off takes it from the seed. `1e-24` → `1e-23` (3.2 pm) took the
    seed at 2 and 3 pm. The kernel's raw candidates against pieper.py's (to 1e-3 rad: at 2 pm
    from the axis the angle carries the goal's rounding, 1e-16 m, as 5e-5 rad)."""
    m = variant("puma560", joints={2: {"d": 0.0}, 3: {"a": 0.0}})
    ready_tip(m)
    context = _context(m)
    q = np.array([0.3, -math.pi / 2, -math.pi / 2, 0.4, 0.5, 0.6])
    W = m.fk(q, "wrist")
    assert np.hypot(*W[:2, 3]) < 1e-15
    W[:2, 3] += offset * np.array([math.cos(2.0), math.sin(2.0)])
    seed = [-1.0, 0.1, 0.2, 0.3, 0.4, 0.5]
    ours = np.array(context.native.candidates(W, seed))
    theirs = np.array(context.closed_form.solve(W, seed))
    assert ours.shape == theirs.shape and len(theirs) > 0
    for c in theirs:
        assert np.abs(ours - c).max(axis=1).min() <= 1e-3


def test_the_compiled_descent_refuses_a_tip_on_the_base_and_empty_iteration_counts():
    """`frames[tip].link < 1` → `< 0` let a tip on link 0 (nothing moves it) through;
    `max_iterations < 1` → `< 0` took 0 iterations. solve_ik never passes either."""
    from arm_kinematics.ik.numeric import settings

    m = load(ROBOTS / "puma560.yaml")
    native, T, seed = m.native, m.fk(np.full(6, 0.3)), np.zeros(6)

    def solve(tip, options):
        return native.solve(tip, T, seed, m.lower, m.upper, None, 1e-6, 1e-6, 1.0, 3, False, 1, options)

    assert len(solve(native.index("tool"), settings())["solutions"]) <= 1
    with pytest.raises(ValueError, match="tip must be the index of a frame on a moving link"):
        solve(native.index("base"), settings())
    for k in (2, 3, 4):
        options = list(settings())
        options[k] = 0
        with pytest.raises(ValueError, match="counts must be positive"):
            solve(native.index("tool"), tuple(options))


@pytest.mark.parametrize("axis", [[-1.0, 0.3, 0.2], [0.2, -1.0, 0.4], [0.3, 0.2, -1.0], [1.0, -0.6, 0.0]])
def test_a_half_turn_orientation_error_alike_in_both_descents(axis):
    """Near a half turn (angle >= 3 rad) the rotation vector's axis comes from the symmetric
    part and its sign from the skew part (chain_ik.hpp pose_error): `a[0] * sx` → `a[1] * sx`
    flipped it for axes along x. The first step from a seed 3.1 rad off the goal, compiled and
    solve_numeric_reference (the same steps): the same iterates."""
    import time

    from arm_kinematics.ik.numeric import solve_numeric, solve_numeric_reference
    from arm_kinematics.rotations import matrix_from_axis_angle

    m = load(ROBOTS / "puma560.yaml")
    context = _context(m)
    _, frame_id, _ = context.tip(m, "tool")
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    goal = m.fk(q)
    goal[:3, :3] = matrix_from_axis_angle(np.asarray(axis) / np.linalg.norm(axis), 3.1) @ goal[:3, :3]
    args = (context.backend, frame_id, goal, q, m.lower, m.upper, m.is_revolute, 1e-9, 1e-9,
            time.perf_counter() + 30.0, 5)
    a = solve_numeric(*args, max_attempts=1)
    b = solve_numeric_reference(*args, max_attempts=1)
    assert a["iterations"] == b["iterations"]
    assert np.abs(np.asarray(a["best_q"]) - np.asarray(b["best_q"])).max() <= 1e-9


# ---- analytic_ik: the reported pose errors (analytic_ik_chain.hpp pose_errors) -----------------
def test_the_kernel_reports_the_textbook_pose_errors_of_an_inexact_candidate():
    """A solution found within a loose tolerance is off the goal by 1e-4 rad: its reported
    position and orientation errors are goals.pose_errors of it, to rounding. (One product of
    the trace RᵀR_goal with a flipped sign survived: exact solutions have errors ~1e-16
    whichever way the trace is summed.)"""
    m = load(ROBOTS / "ur5.yaml")
    tip = ready_tip(m)
    rng = np.random.default_rng(160)
    for _ in range(50):
        q = rng.uniform(-2.5, 2.5, 6)
        T = m.fk(q)
        near = q + rng.uniform(-3e-4, 3e-4, 6)
        code, first, solutions, position_error, orientation_error = tip.rank(T, None, True, 1e-2, 1e-2,
                                                                           near[None, :])[:5]
        assert code == 0
        p, o = pose_errors(m.fk(np.array(first)), T)
        assert 1e-6 < o and position_error == pytest.approx(p, rel=1e-9, abs=1e-15)
        assert orientation_error == pytest.approx(o, rel=1e-9, abs=1e-15)
