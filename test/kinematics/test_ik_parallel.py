"""Closed-form IK by subproblem decomposition: 6R arms with three consecutive parallel axes (F16).

References, independent of the code under test: the model's own batch FK (``RobotModel.fk_batch``,
the numpy kernel, not the Pinocchio chain the solver checks itself with) and Hawkins' closed-form
UR5 forward kinematics (2013, the product of UR's published DH matrices written out here).
Randomness is seeded. Three geometries cover the solver's three branches: the UR5 (axes 2-3-4,
q1 and q5 by subproblem 4), a UR5 with tilted wrist twists (the quartic of subproblem 6), and a
modified-DH arm with axes 3-4-5 parallel (solved as the reversed chain).
"""
import math

import numpy as np
import pytest
from test_ik_analytic import check_all_solutions, dh_model, joint_difference, load, variant

from arm_kinematics.ik import analytic_solver, solve_ik
from arm_kinematics.ik.parallel import parallel_axes_solver

HALF_PI = math.pi / 2
UR5_DH = dict(d1=0.089159, a2=-0.425, a3=-0.39225, d4=0.10915, d5=0.09465, d6=0.0823)


def ur5_fk_hawkins(q):
    """^0_6 T of the UR5 from UR's standard DH table (Hawkins 2013, eq. for T06), written out."""
    g = UR5_DH
    c = [math.cos(v) for v in q]
    s = [math.sin(v) for v in q]
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    c234, s234 = math.cos(q[1] + q[2] + q[3]), math.sin(q[1] + q[2] + q[3])
    T = np.eye(4)
    T[0, 0] = c[5] * (s[0] * s[4] + c[0] * c234 * c[4]) - s234 * c[0] * s[5]
    T[0, 1] = -s[5] * (s[0] * s[4] + c[0] * c234 * c[4]) - s234 * c[0] * c[5]
    T[0, 2] = c[4] * s[0] - c[0] * c234 * s[4]
    T[1, 0] = -c[5] * (c[0] * s[4] - c234 * c[4] * s[0]) - s234 * s[0] * s[5]
    T[1, 1] = s[5] * (c[0] * s[4] - c234 * c[4] * s[0]) - s234 * c[5] * s[0]
    T[1, 2] = -c[0] * c[4] - c234 * s[0] * s[4]
    T[2, 0] = c234 * s[5] + s234 * c[4] * c[5]
    T[2, 1] = c234 * c[5] - s234 * c[4] * s[5]
    T[2, 2] = -s234 * s[4]
    T[0, 3] = (g["d6"] * (c[4] * s[0] - c[0] * c234 * s[4]) + g["d4"] * s[0]
               + c[0] * (g["a2"] * c[1] + g["a3"] * c23 + g["d5"] * s234))
    T[1, 3] = (-g["d6"] * (c[0] * c[4] + c234 * s[0] * s[4]) - g["d4"] * c[0]
               + s[0] * (g["a2"] * c[1] + g["a3"] * c23 + g["d5"] * s234))
    T[2, 3] = g["d1"] + g["a2"] * s[1] + g["a3"] * s23 - g["d5"] * c234 - g["d6"] * s234 * s[4]
    return T


def test_ur5_file_is_urs_published_dh():
    m = load("ur5")
    for q in np.random.default_rng(20).uniform(-math.pi, math.pi, (200, 6)):
        assert np.abs(m.fk(q) - ur5_fk_hawkins(q)).max() < 1e-12


def test_ur5_every_solution_quick():
    m = load("ur5")
    Q = np.random.default_rng(21).uniform(m.lower, m.upper, (500, 6))
    S, _ = check_all_solutions(m, Q, m.fk_batch, solver="parallel_axes")
    assert len(S) >= 6 * len(Q)                 # mostly 8 per goal


@pytest.mark.slow
def test_ur5_every_solution_of_10000_configurations():
    m = load("ur5")
    Q = np.random.default_rng(22).uniform(m.lower, m.upper, (10_000, 6))
    check_all_solutions(m, Q, m.fk_batch, solver="parallel_axes")


def tilted_ur5():
    return variant("ur5", joints={3: {"alpha": 1.2}, 4: {"alpha": -0.9, "a": 0.03}})


def axes_345_arm():
    lo, hi = -2 * math.pi, 2 * math.pi
    rows = [("revolute", 0.0, 0.0, 0.1, 0.0, lo, hi), ("revolute", HALF_PI, 0.05, 0.12, 0.0, lo, hi),
            ("revolute", -HALF_PI, 0.1, 0.08, 0.0, lo, hi), ("revolute", 0.0, 0.4, 0.03, 0.0, lo, hi),
            ("revolute", 0.0, 0.35, 0.07, 0.0, lo, hi), ("revolute", HALF_PI, 0.02, 0.09, 0.0, lo, hi)]
    return dh_model("axes_345", "modified", rows, tool={"xyz": [0.0, 0.02, 0.1], "rpy": [0.1, 0.0, 0.3]})


@pytest.mark.parametrize("make, case, rank", [(tilted_ur5, "parallel axes 2-3-4", 2),
                                              (axes_345_arm, "parallel axes 3-4-5 (reversed)", 2)])
def test_other_parallel_geometries(make, case, rank):
    m = make()
    solver, why = parallel_axes_solver(m)
    assert solver is not None, why
    assert (solver.case, solver.rank) == (case, rank)
    Q = np.random.default_rng(23).uniform(np.maximum(m.lower, -math.pi), np.minimum(m.upper, math.pi),
                                          (1000, 6))
    check_all_solutions(m, Q, m.fk_batch, solver="parallel_axes")


def test_auto_and_analytic_choose_the_subproblems_for_the_ur5():
    m = load("ur5")
    assert analytic_solver(m)[1] == "parallel_axes"
    q = np.array([0.4, -1.3, 1.1, -1.0, -1.2, 0.7])
    for solver in ("auto", "analytic"):
        r = solve_ik(m, m.fk(q), seed=q + 0.05, solver=solver)
        assert r.success and r.solver_used == "parallel_axes"
        assert np.abs(joint_difference(m, r.q, q)).max() < 1e-9
    r = solve_ik(m, m.fk(q), solver="numeric")
    assert r.success and r.solver_used == "numeric"


def test_geometries_it_does_not_solve_say_why():
    for name in ("panda", "puma560"):
        solver, why = parallel_axes_solver(load(name))
        assert solver is None and why
    m = variant("ur5", joints={2: {"alpha": 0.3}})        # axis 4 tilted: 2-3-4 no longer parallel
    assert parallel_axes_solver(m)[0] is None
    assert solve_ik(m, m.fk(np.full(6, 0.3)), timeout=1.0).solver_used == "numeric"
