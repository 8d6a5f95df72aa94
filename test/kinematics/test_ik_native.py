"""The compiled closed forms (arm_kinematics._native.analytic_ik) against the Python formulation.

solve_ik uses the kernel by default; :func:`use_textbook_formulation` makes a second model of the
same file answer with pieper.py / parallel.py and the Pinocchio FK check, and the two answers
are compared on 10,000 seeded goals per robot file (random seeds too, so the ±2π wrapping and
the ranking are exercised). The FK check of the kernel (a product of exponentials) is compared
with the model's own FK; the geometric cases without a robot file (the quartics, the reversed
chain) compare the raw candidates. Randomness is seeded.
"""
import math
import threading
import warnings

import numpy as np
import pytest
from robot_samples import ROBOTS, load, sample
from test_ik_analytic import joint_difference, random_spherical_wrist_arm, variant
from test_ik_parallel import axes_345_arm, tilted_ur5

import arm_kinematics._native as native_kernels
from arm_kinematics.ik import solve_ik
from arm_kinematics.ik.solve import _context, use_textbook_formulation

FILES = ["puma560.yaml", "ur5.yaml", "ur5.urdf", "stanford.yaml"]
SAME = 1e-9            # rad | m: the two formulations agree to rounding


def pair(file_name, make=None):
    """(model answered by the kernel, the same file answered by the Python formulation)."""
    make = make or (lambda: load(ROBOTS / file_name))
    compiled, textbook = make(), make()
    assert _context(compiled).native is not None
    use_textbook_formulation(textbook)
    return compiled, textbook


def assert_same_answer(a, b, all_solutions=True):
    assert (a.success, a.status, a.solver_used) == (b.success, b.status, b.solver_used), (a.message,
                                                                                           b.message)
    assert len(a.solutions) == len(b.solutions), (a.solutions, b.solutions)
    if a.success:
        assert np.abs(np.array(a.solutions) - np.array(b.solutions)).max() <= SAME
        assert np.array_equal(a.q, a.solutions[0]) and a.q is not a.solutions[0]
        # (the Python nearest-solution path of Pieper's arms words its message on its own)
        assert not all_solutions or (a.message, a.details) == (b.message, b.details)
    assert abs(a.position_error - b.position_error) <= 1e-12 or a.position_error == b.position_error


@pytest.mark.parametrize("file_name", FILES)
def test_kernel_and_python_give_the_same_solutions_on_10000_goals(file_name):
    compiled, textbook = pair(file_name)
    rng = np.random.default_rng(sum(map(ord, file_name)))
    Q = sample(compiled, rng, 10_000)
    seeds = sample(compiled, rng, 10_000)
    goals = compiled.fk_batch(Q)
    found, worst = 0, 0.0
    for k, (q, T) in enumerate(zip(Q, goals, strict=True)):
        seed = None if k % 2 else seeds[k]            # mid-limits and random seeds alike
        a = solve_ik(compiled, T, seed=seed, all_solutions=True)
        assert_same_answer(a, solve_ik(textbook, T, seed=seed, all_solutions=True))
        found += np.min(np.abs(joint_difference(compiled, np.array(a.solutions), q)).max(axis=1)) <= 1e-6
        worst = max(worst, np.abs(compiled.fk_batch(np.array(a.solutions)) - T).max())
        if k % 10 == 0:                               # the nearest solution alone
            one = solve_ik(compiled, T, seed=seed)
            assert_same_answer(one, solve_ik(textbook, T, seed=seed), all_solutions=False)
            assert np.array_equal(one.q, a.q)
    assert found == len(Q) and worst <= 1e-9


GEOMETRIES = {"quartic": lambda: random_spherical_wrist_arm(0),
              "quartic_prismatic": lambda: random_spherical_wrist_arm(2, True),
              "sin_alpha1_zero": lambda: random_spherical_wrist_arm(4, False, True),
              "sin_alpha1_zero_prismatic": lambda: random_spherical_wrist_arm(5, True, True),
              "parallel_rank_2": tilted_ur5, "parallel_reversed": axes_345_arm}


@pytest.mark.parametrize("make", GEOMETRIES.values(), ids=GEOMETRIES.keys())
def test_kernel_candidates_are_the_python_candidates(make):
    """The raw closed form (before limits and FK check) of the cases no robot file has."""
    m = make()
    context = _context(m)
    assert context.native is not None
    rng = np.random.default_rng(31)
    Q = rng.uniform(np.maximum(m.lower, -math.pi), np.minimum(m.upper, math.pi), (1000, 6))
    for q, W in zip(Q, m.fk_batch(Q, "wrist"), strict=True):
        seed = rng.uniform(-1.0, 1.0, 6).tolist()
        ours = np.array(context.native.candidates(W, seed))
        theirs = np.array(context.closed_form.solve(W, seed))
        assert ours.shape == theirs.shape
        # the root finders may list the roots of the quartic in another order
        for c in theirs:
            assert np.abs(ours - c).max(axis=1).min() <= 1e-8, (q, c)


@pytest.mark.parametrize("file_name", FILES)
def test_kernel_fk_is_the_models_fk(file_name):
    m = load(ROBOTS / file_name)
    kernel = _context(m).native
    for q in sample(m, np.random.default_rng(5), 500):
        assert np.abs(np.array(kernel.fk(q)) - m.fk(q, "wrist")).max() <= 1e-13


SINGULAR = {"puma560.yaml": [[0.3, -0.7, 0.4, 0.9, 0.0, -0.5],          # wrist: axes 4 and 6 aligned
                             [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                             [1.0, 0.2, -math.pi / 2 + math.atan2(0.0203, 0.4318), 0.3, 0.5, 0.1]],   # elbow
            "ur5.yaml": [[0.3, -1.2, 0.9, 0.4, 0.0, 0.2],                # wrist: axes 4 and 6 parallel
                         [0.5, -1.0, 0.0, 0.3, 0.7, 0.2],                # elbow stretched
                         [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]],
            "stanford.yaml": [[0.2, 0.4, 0.6, 0.3, 0.0, 0.1], [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]]}


@pytest.mark.parametrize("file_name", sorted(SINGULAR))
def test_singular_configurations_alike(file_name):
    """Branches meeting at a singularity count once (CLOSED_FORM_DUPLICATE) and the free angle
    comes from the seed, in both formulations."""
    compiled, textbook = pair(file_name)
    for q in SINGULAR[file_name]:
        T = compiled.fk(np.array(q))
        for seed in (None, np.array(q) + 0.1):
            a = solve_ik(compiled, T, seed=seed, all_solutions=True)
            assert_same_answer(a, solve_ik(textbook, T, seed=seed, all_solutions=True))
            assert a.success and np.abs(compiled.fk_batch(np.array(a.solutions)) - T).max() <= 1e-9


def test_shoulder_singularity_takes_joint_1_from_the_seed_alike():
    """A PUMA without its shoulder offsets, arm straight up: the wrist centre is on axis 1."""
    compiled, textbook = pair(None, lambda: variant("puma560", joints={2: {"d": 0.0}, 3: {"a": 0.0}}))
    q = np.array([0.3, -math.pi / 2, -math.pi / 2, 0.4, 0.5, 0.6])
    assert np.hypot(*compiled.fk(q, "wrist")[:2, 3]) < 1e-12
    for seed, q1 in ((None, 0.0), (q + 0.2, 0.5)):
        a = solve_ik(compiled, compiled.fk(q), seed=seed, all_solutions=True)
        assert_same_answer(a, solve_ik(textbook, compiled.fk(q), seed=seed, all_solutions=True))
        assert a.success and a.q[0] == pytest.approx(q1, abs=1e-12)
        assert np.abs(compiled.fk(a.q) - compiled.fk(q)).max() <= 1e-9


@pytest.mark.parametrize("name", ["puma560", "ur5", "stanford"])
def test_tool_and_station_goals_alike(name):
    station_and_tool = dict(station={"xyz": [1.0, -0.5, 0.3], "rpy": [0.0, 0.0, 0.7]},
                            tool={"xyz": [0.02, -0.01, 0.12], "rpy": [0.3, 0.4, -0.2]})
    compiled, textbook = pair(None, lambda: variant(name, **station_and_tool))
    rng = np.random.default_rng(8)
    for q in sample(compiled, rng, 300):
        for kwargs in (dict(tip="wrist", T=compiled.fk(q, "wrist")),
                       dict(tip="tool", T=compiled.fk(q, "tool")),
                       dict(goal_frame="station", T=compiled.S_B_T @ compiled.fk(q))):
            T = kwargs.pop("T")
            assert_same_answer(solve_ik(compiled, T, all_solutions=True, **kwargs),
                               solve_ik(textbook, T, all_solutions=True, **kwargs))


def test_no_solution_statuses_alike():
    compiled, textbook = pair("puma560.yaml")
    far, inside_but_unreachable = np.eye(4), np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    inside_but_unreachable[:3, 3] = [0.0, 0.0, 0.02]       # within the reach ball, not reachable
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    for T, status in ((far, "NO_IK_SOLUTION"), (inside_but_unreachable, "NO_IK_SOLUTION")):
        a, b = solve_ik(compiled, T, all_solutions=True), solve_ik(textbook, T, all_solutions=True)
        assert a.status == status and a.message == b.message and a.details == b.details
    limits = dict(lower=-0.1, upper=0.1, velocity=1.0, acceleration=1.0, jerk=1.0, effort=1.0)
    narrow = pair(None, lambda: variant("puma560", joints={0: {"limits": limits}}))
    a, b = (solve_ik(m, compiled.fk(q), all_solutions=True) for m in narrow)   # q1 = 0.3: outside
    assert a.status == "NO_IK_SOLUTION" and "none within the joint limits" in a.message
    assert (a.message, a.details) == (b.message, b.details)
    tight = 1e-30                                           # nothing meets it: "none within" messages
    a = solve_ik(compiled, compiled.fk(q), position_tolerance=tight)
    b = solve_ik(textbook, compiled.fk(q), position_tolerance=tight)
    assert not a.success and (a.message, a.details) == (b.message, b.details)


@pytest.mark.parametrize("T_goal, message", [
    (np.full((4, 4), np.nan), "T_goal: has non-finite entries"),
    (np.array([[1.0, 0.0, 0.0, np.inf], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
     "T_goal: has non-finite entries"),
    (np.diag([1.0, 1.0, 1.02, 1.0]), "T_goal: rotation part is not orthonormal"),     # scaled: not rigid
    (np.diag([1.0, -1.0, 1.0, 1.0]), "T_goal: rotation part is a reflection"),
    (np.vstack((np.eye(4)[:3], [0.0, 0.0, 0.5, 1.0])), "T_goal: bottom row"),
    (np.eye(3), "T_goal: must be a 4x4"),
    (np.zeros((4, 4), dtype=int), "T_goal: bottom row"),            # not float64: checked in Python
    ("pose", "T_goal"),
])
@pytest.mark.parametrize("all_solutions", [False, True])
def test_bad_goals_raise_naming_the_argument(T_goal, message, all_solutions):
    m = load(ROBOTS / "ur5.yaml")
    solve_ik(m, m.fk(np.zeros(6)))                          # the kernel's path is ready
    with pytest.raises(ValueError) as info:
        solve_ik(m, T_goal, all_solutions=all_solutions)
    assert str(info.value).startswith(message)


@pytest.mark.parametrize("seed", [[0.0] * 5, [0.0, 0.0, math.nan, 0.0, 0.0, 0.0], np.full(6, np.inf),
                                  "zeros"])
def test_bad_seeds_raise_naming_the_argument(seed):
    m = load(ROBOTS / "puma560.yaml")
    T = m.fk(np.full(6, 0.2))
    solve_ik(m, T)
    with pytest.raises(ValueError, match="^seed"):
        solve_ik(m, T, seed=seed)


def test_other_goal_and_seed_types_take_the_same_answer():
    """Nested lists, Fortran order, integer entries, tuples: read or converted, then solved alike."""
    m = load(ROBOTS / "puma560.yaml")
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    T, T_int = m.fk(q), np.eye(4, dtype=int)
    T_int[:3, 3] = [0, 0, 1]
    for goal, seed, reference_goal, reference_seed in (
            (T.tolist(), q.tolist(), T, q), (np.asfortranarray(T), tuple(q), T, q),
            (T[:, ::-1][:, ::-1], q[::-1][::-1], T, q), (T, [0, 0, 0, 1, 0, 0], T, np.eye(6)[3]),
            (T_int, None, T_int.astype(float), None)):
        r = solve_ik(m, goal, seed=seed, all_solutions=True)
        expected = solve_ik(m, reference_goal, seed=reference_seed, all_solutions=True)
        assert r.success == expected.success and len(r.solutions) == len(expected.solutions)
        assert all(np.array_equal(a, b) for a, b in zip(r.solutions, expected.solutions, strict=True))


def test_threads_share_one_kernel():
    m = load(ROBOTS / "ur5.yaml")
    Q = sample(m, np.random.default_rng(9), 400)
    goals = m.fk_batch(Q)
    expected = [np.array(solve_ik(m, T, all_solutions=True).solutions) for T in goals]
    failures = []

    def work():
        for T, E in zip(goals, expected, strict=True):
            if not np.array_equal(np.array(solve_ik(m, T, all_solutions=True).solutions), E):
                failures.append(T)
    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not failures


def test_without_the_kernel_the_python_formulation_answers_after_one_warning(monkeypatch):
    monkeypatch.delitem(native_kernels._loaded, "analytic_ik", raising=False)
    real_import = native_kernels.importlib.import_module

    def refuse(name, *args):
        if name.endswith("analytic_ik"):
            raise ImportError("not built (test)")
        return real_import(name, *args)
    monkeypatch.setattr(native_kernels.importlib, "import_module", refuse)
    m = load(ROBOTS / "puma560.yaml")
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    with pytest.warns(RuntimeWarning, match="analytic_ik is not built"):
        r = solve_ik(m, m.fk(q), seed=q, all_solutions=True)
    assert _context(m).native is None and r.success and r.solver_used == "pieper"
    assert np.allclose(r.q, q, atol=1e-9)
    other = load(ROBOTS / "ur5.yaml")                        # a second model: no second warning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert solve_ik(other, other.fk(np.full(6, 0.3)), all_solutions=True).solver_used == "parallel_axes"
    assert _context(other).native is None and not [w for w in caught if "analytic_ik" in str(w.message)]


def test_rank_of_given_candidates_is_solve():
    """Tip.rank (candidates from elsewhere, e.g. another solver) answers as solve does."""
    m = load(ROBOTS / "ur5.yaml")
    context = _context(m)
    solve_ik(m, m.fk(np.zeros(6)))
    tip = context.native_tips["tool"]
    for q in sample(m, np.random.default_rng(12), 200):
        T = m.fk(q)
        candidates = np.array(context.native.candidates(T, context.mid_limits_list))
        solved, ranked = tip.solve(T, None, True, 1e-5, 1e-5), tip.rank(T, None, True, 1e-5, 1e-5, candidates)
        assert solved[0] == ranked[0] == 0 and solved[3:] == ranked[3:]
        assert np.array_equal(np.array(solved[2]), np.array(ranked[2]))
    with pytest.raises(ValueError, match="rank: candidates"):
        tip.rank(T, None, True, 1e-5, 1e-5, np.zeros((3, 5)))
