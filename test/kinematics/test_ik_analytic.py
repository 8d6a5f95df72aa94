"""Closed-form inverse kinematics (F14, F15, F16): Pieper's method and the planar 3R arm.

References, independent of the code under test: Craig, *Introduction to Robotics* (3rd ed.),
eq. (3.14) (the PUMA 560's ^0_6T, in test/robot_samples.py) and the PUMA's closed-form θ1, θ3 of
§4.7 written out here; the planar 3R formulas of §4.4 written out here; the model's own FK
(``RobotModel.fk_batch``, not the Pinocchio chain the solver checks itself with); the joint
axes of ``RobotModel.joint_axes`` for the spherical-wrist geometry. Randomness is seeded.
"""
import math

import numpy as np
import pytest
import yaml
from robot_samples import ROBOTS, puma_0_6_T_craig

from arm_kinematics import RobotModel
from arm_kinematics.ik import analytic_solver, solve_ik
from arm_kinematics.ik.chain import LIMIT_SLACK, JointLimits, modified_dh_chain
from arm_kinematics.robot_description import description_from_dict

TWO_PI = 2.0 * math.pi
PUMA = dict(a2=0.4318, a3=0.0203, d3=0.15005, d4=0.4318)   # Craig Example 3.4, as in puma560.yaml


def load(name):
    return RobotModel.from_yaml(ROBOTS / f"{name}.yaml")


def variant(name, **changes):
    """The robot file `name` with top-level keys replaced and joints[i] fields updated."""
    tree = yaml.safe_load((ROBOTS / f"{name}.yaml").read_text())
    for i, fields in changes.pop("joints", {}).items():
        tree["joints"][i].update(fields)
    tree.update(changes)
    return RobotModel(description_from_dict(tree, source=f"{name} variant"))


def dh_model(name, convention, rows, tool=None):
    """A model from a DH table of (type, alpha, a, d, theta, lower, upper) rows."""
    joints = [dict(name=f"joint_{i + 1}", type=t, alpha=al, a=a, d=d, theta=th,
                   limits=dict(lower=lo, upper=hi, velocity=1.0, acceleration=1.0, jerk=1.0, effort=1.0))
              for i, (t, al, a, d, th, lo, hi) in enumerate(rows)]
    tree = dict(name=name, dh_convention=convention, joints=joints)
    if tool:
        tree["tool"] = tool
    return RobotModel(description_from_dict(tree))


def wide_limits(model_name, n=6):
    return variant(model_name, joints={i: {"limits": dict(lower=-TWO_PI, upper=TWO_PI, velocity=1.0,
                                                          acceleration=1.0, jerk=1.0, effort=1.0)}
                                       for i in range(n)})


def joint_difference(model, A, B):
    """A − B with revolute joints taken modulo 2π (into (−π, π])."""
    D = np.asarray(A) - np.asarray(B)
    return np.where(model.is_revolute, np.angle(np.exp(1j * D)), D)


def check_all_solutions(model, Q, reference_fk, pose_tolerance=1e-9, same_tolerance=1e-6, solver="pieper"):
    """For every q in Q: q is among the returned solutions and every solution reaches fk(q)."""
    goals = model.fk_batch(Q)
    solutions, owners, missing = [], [], []
    for k, q in enumerate(Q):
        r = solve_ik(model, goals[k], seed=q * 0.0 + 0.5 * (model.lower + model.upper), all_solutions=True)
        assert r.success and r.solver_used == solver, (k, r.status, r.message)
        S = np.array(r.solutions)
        if np.min(np.max(np.abs(joint_difference(model, S, q)), axis=1)) > same_tolerance:
            missing.append(k)
        solutions.append(S)
        owners.extend([k] * len(S))
    assert not missing, f"{len(missing)} configurations not among their solutions, e.g. {Q[missing[0]]}"
    S = np.concatenate(solutions)
    assert np.all(S >= model.lower - 1e-12) and np.all(S <= model.upper + 1e-12)
    error = np.abs(reference_fk(S) - goals[np.array(owners)]).max(axis=(1, 2))
    assert error.max() <= pose_tolerance, f"worst pose error {error.max():.3g} at {S[np.argmax(error)]}"
    return S, np.array(owners)


# ---- the 10,000-configuration checks ---------------------------------------------------------------
def test_puma560_every_solution_of_10000_configurations():
    m = load("puma560")
    Q = np.random.default_rng(560).uniform(m.lower, m.upper, (10_000, 6))
    S, _ = check_all_solutions(m, Q, lambda S: puma_0_6_T_craig(S, **PUMA))   # Craig eq. (3.14)
    assert len(S) > 4 * len(Q)      # typically several of the 8 branches fit the limits


def test_stanford_arm_every_solution_of_10000_configurations():
    m = load("stanford")                                     # RRP: joint 3 prismatic
    assert not m.is_revolute[2]
    Q = np.random.default_rng(1969).uniform(m.lower, m.upper, (10_000, 6))
    check_all_solutions(m, Q, m.fk_batch)


@pytest.mark.parametrize("name", ["puma560", "stanford"])
def test_nearest_solution_alone_is_the_first_of_all_solutions(name):
    """The single-answer path (branch and bound over the two subproblems) against ranking all 8."""
    m = load(name)
    rng = np.random.default_rng(12)
    Q = rng.uniform(m.lower, m.upper, (1000, 6))
    seeds = rng.uniform(m.lower, m.upper, (1000, 6))
    for seed, T in zip(seeds, m.fk_batch(Q), strict=True):
        one = solve_ik(m, T, seed=seed)
        every = solve_ik(m, T, seed=seed, all_solutions=True)
        assert one.success and np.array_equal(one.q, every.solutions[0])
        assert len(one.solutions) == 1


# ---- textbook references ----------------------------------------------------------------------------
def test_puma_theta1_theta3_match_craigs_closed_form():
    """Craig §4.7: θ1 = atan2(py, px) − atan2(d3, ±√(px²+py²−d3²)),
    θ3 = atan2(a3, d4) − atan2(K, ±√(a3²+d4²−K²)), K = (r − a2² − a3² − d3² − d4²)/(2 a2)."""
    m = wide_limits("puma560")
    a2, a3, d3, d4 = PUMA["a2"], PUMA["a3"], PUMA["d3"], PUMA["d4"]
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, (200, 6)):
        px, py, pz = puma_0_6_T_craig(q, **PUMA)[:3, 3]
        K = (px * px + py * py + pz * pz - a2 * a2 - a3 * a3 - d3 * d3 - d4 * d4) / (2.0 * a2)
        theta1 = [math.atan2(py, px) - math.atan2(d3, s * math.sqrt(px * px + py * py - d3 * d3))
                  for s in (1, -1)]
        theta3 = [math.atan2(a3, d4) - math.atan2(K, s * math.sqrt(a3 * a3 + d4 * d4 - K * K))
                  for s in (1, -1)]
        craig = {(round(math.remainder(t1, TWO_PI), 6), round(math.remainder(t3, TWO_PI), 6))
                 for t1 in theta1 for t3 in theta3}
        r = solve_ik(m, m.fk(q), all_solutions=True)
        ours = {(round(math.remainder(s[0], TWO_PI), 6), round(math.remainder(s[2], TWO_PI), 6))
                for s in r.solutions}
        assert len(r.solutions) == 8                      # Craig §4.7: eight solutions
        assert ours == craig


def test_planar_3r_both_elbows_match_craigs_algebraic_solution():
    """Craig §4.4: c2 = (x²+y²−l1²−l2²)/(2 l1 l2), θ1 = atan2(y, x) − atan2(l2 s2, l1 + l2 c2),
    θ3 = φ − θ1 − θ2."""
    limits = dict(lower=-np.pi, upper=np.pi, velocity=1.0, acceleration=1.0, jerk=1.0, effort=1.0)
    m = variant("planar_3r", joints={i: {"limits": limits} for i in range(3)})
    assert analytic_solver(m)[1] == "planar_3r" and analytic_solver(m)[0] is not None
    l1, l2, l3 = 0.5, 0.4, 0.2                           # planar_3r.yaml: a1, a2, tool x
    for q in np.random.default_rng(4).uniform(-3.0, 3.0, (200, 3)):
        T = m.fk(q)                                      # the tool {T}: l3 beyond frame {3}
        phi = math.atan2(T[1, 0], T[0, 0])
        x, y = T[0, 3] - l3 * math.cos(phi), T[1, 3] - l3 * math.sin(phi)
        c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        expected = []
        for s2 in (math.sqrt(1 - c2 * c2), -math.sqrt(1 - c2 * c2)):
            t2 = math.atan2(s2, c2)
            t1 = math.atan2(y, x) - math.atan2(l2 * s2, l1 + l2 * c2)
            expected.append([t1, t2, phi - t1 - t2])
        r = solve_ik(m, T, all_solutions=True)
        assert r.success and r.solver_used == "planar_3r" and len(r.solutions) == 2
        for e in expected:
            assert min(np.abs(joint_difference(m, s, e)).max() for s in r.solutions) < 1e-9
        assert r.position_error < 1e-12 and r.orientation_error < 1e-12


def test_planar_3r_goal_off_the_plane_has_no_solution():
    m = load("planar_3r")
    T = m.fk([0.2, 0.3, 0.4])
    T[2, 3] += 0.01
    r = solve_ik(m, T)
    assert not r.success and r.status == "NO_IK_SOLUTION" and r.q is None and r.solutions == []


# ---- geometry detection, both DH conventions, the general (quartic) case ---------------------------
def axes_meet_in_one_point(model, q):
    """Independent check on the model's joint axes: do axes 4, 5, 6 pass through one point?"""
    Z, P = model.joint_axes(model.link_frames(q))
    # the point nearest all three lines (least squares), and its distance to each
    A = sum(np.eye(3) - np.outer(z, z) for z in Z[3:])
    b = sum((np.eye(3) - np.outer(z, z)) @ p for z, p in zip(Z[3:], P[3:], strict=True))
    c = np.linalg.solve(A, b)
    return max(np.linalg.norm((np.eye(3) - np.outer(z, z)) @ (c - p))
               for z, p in zip(Z[3:], P[3:], strict=True))


@pytest.mark.parametrize("name, closed_form", [("puma560", "pieper"), ("stanford", "pieper"),
                                               ("ur5", "parallel_axes"), ("panda", None)])
def test_closed_form_is_detected_from_the_geometry(name, closed_form):
    m = load(name)
    solver, kind, why = analytic_solver(m)
    has_closed_form = closed_form is not None
    assert (solver is not None) == has_closed_form, why
    assert kind == closed_form or not has_closed_form
    if m.n == 6 and closed_form != "parallel_axes":
        rng = np.random.default_rng(6)
        gaps = [axes_meet_in_one_point(m, q) for q in rng.uniform(m.lower, m.upper, (5, 6))]
        assert (max(gaps) < 1e-12) == has_closed_form
    if not has_closed_form:
        with pytest.raises(ValueError, match="solver: 'analytic' is not available"):
            solve_ik(m, m.fk(0.5 * (m.lower + m.upper)), solver="analytic")
        assert solve_ik(m, m.fk(0.5 * (m.lower + m.upper) + 0.1)).solver_used == "numeric"


def test_an_offset_wrist_falls_back_to_numeric():
    m = variant("puma560", joints={4: {"d": 0.05}})      # d5 ≠ 0: axes 4, 5, 6 no longer meet
    solver, _, why = analytic_solver(m)
    assert solver is None and "d5" in why
    r = solve_ik(m, m.fk([0.1, -0.5, -1.0, 0.3, 0.6, 0.2]))
    assert r.success and r.solver_used == "numeric"


DEG = math.pi / 180.0
PUMA_STANDARD = [("revolute", math.pi / 2, 0.0, 0.0, 0.0, -160 * DEG, 160 * DEG),      # Corke's Puma560
                 ("revolute", 0.0, 0.4318, 0.0, 0.0, -45 * DEG, 225 * DEG),
                 ("revolute", -math.pi / 2, 0.0203, 0.15005, 0.0, -225 * DEG, 45 * DEG),
                 ("revolute", math.pi / 2, 0.0, 0.4318, 0.0, -110 * DEG, 170 * DEG),
                 ("revolute", -math.pi / 2, 0.0, 0.0, 0.0, -100 * DEG, 100 * DEG),
                 ("revolute", 0.0, 0.0, 0.0, 0.0, -266 * DEG, 266 * DEG)]
STANFORD_STANDARD = [("revolute", -math.pi / 2, 0.0, 0.412, 0.0, -170 * DEG, 170 * DEG),
                     ("revolute", math.pi / 2, 0.0, 0.154, 0.0, -170 * DEG, 170 * DEG),
                     ("prismatic", 0.0, 0.0203, 0.0, -math.pi / 2, 0.3048, 1.27),
                     ("revolute", -math.pi / 2, 0.0, 0.0, 0.0, -170 * DEG, 170 * DEG),
                     ("revolute", math.pi / 2, 0.0, 0.0, 0.0, -90 * DEG, 90 * DEG),
                     ("revolute", 0.0, 0.0, 0.263, 0.0, -170 * DEG, 170 * DEG)]


@pytest.mark.parametrize("rows", [PUMA_STANDARD, STANFORD_STANDARD],
                         ids=["puma_standard", "stanford_standard"])
def test_standard_dh_arms_with_a_tool(rows):
    m = dh_model("standard", "standard", rows, tool={"xyz": [0.01, 0.02, 0.1], "rpy": [0.1, 0.2, 0.3]})
    Q = np.random.default_rng(7).uniform(m.lower, m.upper, (1000, 6))
    check_all_solutions(m, Q, m.fk_batch)


def random_spherical_wrist_arm(seed, prismatic=False, parallel_12=False):
    """Random modified-DH arm, axes 4, 5, 6 meeting (a4 = a5 = d5 = 0), a1 ≠ 0, α1 ≠ 0 (or α1 = 0)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform
    pi = math.pi
    rows = [("revolute", u(-pi, pi), u(-0.3, 0.3), u(-0.3, 0.3), u(-pi, pi), -pi, pi),
            ("revolute", 0.0 if parallel_12 else u(0.3, 2.8), u(0.05, 0.3), u(-0.3, 0.3), u(-pi, pi),
             -pi, pi),
            ("prismatic", u(0.3, 2.8), u(0.1, 0.5), 0.2, u(-pi, pi), 0.2, 1.0) if prismatic else
            ("revolute", u(-pi, pi), u(0.1, 0.5), u(-0.3, 0.3), u(-pi, pi), -pi, pi),
            ("revolute", u(-pi, pi), u(-0.3, 0.3), u(0.1, 0.5), u(-pi, pi), -pi, pi),
            ("revolute", u(0.3, pi - 0.3), 0.0, 0.0, u(-pi, pi), -pi, pi),
            ("revolute", u(0.3, pi - 0.3), 0.0, u(-0.2, 0.2), u(-pi, pi), -pi, pi)]
    tool = {"xyz": [0.0, 0.05, 0.1], "rpy": [0.3, -0.2, 0.1]}
    return dh_model(f"random{seed}", "modified", rows, tool=tool)


@pytest.mark.parametrize("seed, prismatic, parallel_12, case", [
    (0, False, False, "quartic"), (1, False, False, "quartic"), (2, True, False, "quartic"),
    (3, True, False, "quartic"), (4, False, True, "sin(alpha1)=0"), (5, True, True, "sin(alpha1)=0")])
def test_general_pieper_geometry(seed, prismatic, parallel_12, case):
    """a1 ≠ 0 and α1 ≠ 0: the position subproblem is a quartic in u3 = tan(θ3/2) (F15) or in d3."""
    m = random_spherical_wrist_arm(seed, prismatic, parallel_12)
    solver, _, why = analytic_solver(m)
    assert solver is not None and solver.case == case, why
    Q = np.random.default_rng(seed + 100).uniform(m.lower, m.upper, (300, 6))
    check_all_solutions(m, Q, m.fk_batch, pose_tolerance=1e-9)


def test_canonical_chain_reproduces_a_modified_dh_table():
    m = load("puma560")
    chain = modified_dh_chain(m)
    assert np.allclose(chain.alpha, [j.alpha for j in m.joints], rtol=0, atol=1e-12)
    assert np.allclose(chain.a, [j.a for j in m.joints], rtol=0, atol=1e-12)
    assert np.allclose(chain.d, [j.d for j in m.joints], rtol=0, atol=1e-12)


# ---- goals (F14), limits, failure statuses ------------------------------------------------------------
def test_goal_in_the_station_with_a_tool_offset():
    m = variant("puma560", station={"xyz": [1.0, -0.5, 0.3], "rpy": [0.0, 0.0, 0.7]},
                tool={"xyz": [0.0, 0.0, 0.12], "rpy": [0.0, 0.4, 0.0]})
    q = np.array([0.4, -0.9, -0.5, 0.8, 0.6, -1.2])
    S_G_T = m.S_B_T @ m.fk(q)                            # the goal {G} for the tool, in {S}
    r = solve_ik(m, S_G_T, goal_frame="station", seed=q + 0.01)
    assert r.success and np.allclose(r.q, q, atol=1e-9)
    assert np.allclose(m.S_B_T @ m.fk(r.q, "tool"), S_G_T, rtol=0, atol=1e-12)
    # the same goal for the wrist instead: ^B_W T = ^B_S T ^S_G T ^T_W T
    B_W_T = np.linalg.inv(m.S_B_T) @ S_G_T @ np.linalg.inv(m.N_T_T)
    r = solve_ik(m, B_W_T, tip="wrist", seed=q + 0.01)
    assert r.success and np.allclose(r.q, q, atol=1e-9)
    # a goal given in {B} but read as in {S} is a different goal
    r = solve_ik(m, m.fk(q), goal_frame="station", seed=q, all_solutions=True)
    assert all(np.abs(joint_difference(m, s, q)).max() > 1e-3 for s in r.solutions)


def test_revolute_joints_are_wrapped_into_the_limits_nearest_the_seed():
    m = load("puma560")               # joint 6 spans ±4.64 rad: both −2.0 and −2.0 + 2π are inside
    q = np.array([0.3, -1.0, -0.4, 0.5, 0.7, -2.0])
    for seed6, expected6 in ((-1.9, -2.0), (-2.1 + TWO_PI, -2.0 + TWO_PI)):
        seed = q.copy()
        seed[5] = seed6
        r = solve_ik(m, m.fk(q), seed=seed)
        assert r.q[5] == pytest.approx(expected6, abs=1e-9)
        assert np.allclose(r.q[:5], q[:5], atol=1e-9)


def test_solutions_outside_the_limits_are_dropped():
    limits = dict(velocity=1.0, acceleration=1.0, jerk=1.0, effort=1.0)
    m = variant("planar_3r", joints={1: {"limits": dict(lower=0.1, upper=2.6, **limits)}})   # elbow up only
    r = solve_ik(m, m.fk([0.3, -1.0, 0.5]), all_solutions=True)    # an elbow-down goal
    assert r.success and len(r.solutions) == 1 and r.q[1] == pytest.approx(1.0)
    assert np.allclose(m.fk(r.q), m.fk([0.3, -1.0, 0.5]), rtol=0, atol=1e-12)
    m = variant("planar_3r", joints={1: {"limits": dict(lower=2.0, upper=2.6, **limits)}})
    r = solve_ik(m, m.fk([0.3, 1.0, 0.5]))                          # both elbows (±1.0) are outside
    assert not r.success and r.status == "NO_IK_SOLUTION" and "joint limits" in r.message


def test_unreachable_goal_is_a_status_not_an_exception():
    m = load("puma560")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]
    r = solve_ik(m, T, all_solutions=True)
    assert not r.success and r.status == "NO_IK_SOLUTION" and r.q is None and r.solutions == []
    assert math.isinf(r.position_error) and r.message


# ---- malformed input ----------------------------------------------------------------------------------
def bad_rotation():
    T = np.eye(4)
    T[0, 1] = 0.01
    return T


@pytest.mark.parametrize("kwargs, names", [
    (dict(T_goal=np.eye(3)), "T_goal"),
    (dict(T_goal=np.full((4, 4), np.nan)), "T_goal"),
    (dict(T_goal=bad_rotation()), "T_goal: rotation part is not orthonormal"),
    (dict(T_goal=np.diag([1.0, -1.0, 1.0, 1.0])), "T_goal: rotation part is a reflection"),
    (dict(T_goal=np.vstack((np.eye(4)[:3], [0.0, 0.0, 1.0, 1.0]))), "T_goal: bottom row"),
    (dict(T_goal="pose"), "T_goal"),
    (dict(seed=np.zeros(5)), "seed"),
    (dict(seed=[0.0, 0.0, np.nan, 0.0, 0.0, 0.0]), "seed"),
    (dict(solver="ikfast"), "solver"),
    (dict(timeout=-1.0), "timeout"),
    (dict(timeout=float("nan")), "timeout"),
    (dict(position_tolerance=0.0), "position_tolerance"),
    (dict(orientation_tolerance="tight"), "orientation_tolerance"),
    (dict(tip="elbow"), "tip: unknown frame"),
    (dict(tip="station"), "tip"),
    (dict(goal_frame="world"), "goal_frame"),
    (dict(max_attempts=0), "max_attempts"),
])
def test_malformed_input_raises_value_error_naming_the_argument(kwargs, names):
    m = load("puma560")
    args = dict(model=m, T_goal=m.fk(np.zeros(6)))
    args.update(kwargs)
    with pytest.raises(ValueError) as info:
        solve_ik(**args)
    assert str(info.value).startswith(names)


def test_limit_wrapping_follows_its_definition_for_every_kind_of_limit():
    """wrap_into_limits (as JointLimits.rank) against the definition, for every limit kind: a
    kept value is the candidate plus whole turns (revolute) or unchanged (prismatic), inside the
    limits; the distance is Σ(q − seed)²; nearest first."""
    rng = np.random.default_rng(44)
    kinds = [(-1.0, 1.5, False), (-2.0, 2.5, True), (-4.0, 9.0, True),     # prismatic, < 2π, ≥ 2π
             (-np.inf, np.inf, True), (-1.0, np.inf, True)]                # continuous, one-sided
    for _ in range(200):
        rows = [kinds[i] for i in rng.integers(0, len(kinds), int(rng.integers(1, 7)))]
        limits = JointLimits(*(np.array([r[i] for r in rows]) for i in range(3)))
        n = len(rows)
        candidates = [list(rng.uniform(-10.0, 10.0, n + 2)) for _ in range(int(rng.integers(0, 9)))]
        seed = list(rng.uniform(-8.0, 8.0, n))
        ranked, outside = limits.rank(candidates, seed)
        assert len(ranked) + outside == len(candidates)
        assert [d for d, _, _ in ranked] == sorted(d for d, _, _ in ranked)
        for distance, index, q in ranked:
            for v, c, (lo, hi, revolute) in zip(q, candidates[index], rows, strict=False):
                assert lo - LIMIT_SLACK <= v <= hi + LIMIT_SLACK
                turns = (v - c) / TWO_PI if revolute else v - c
                assert abs(turns - round(turns)) < 1e-9 and (revolute or round(turns) == 0)
            expected = sum((v - s) ** 2 for v, s in zip(q, seed, strict=True))
            assert distance == pytest.approx(expected, rel=1e-12)
