"""Numeric inverse kinematics (F14): Levenberg–Marquardt with joint limits and seeded restarts.

References, independent of the code under test: the model's own FK (``RobotModel.fk``, not the
Pinocchio chain the solver iterates on); the closed-form solution set of the same arm (Pieper,
checked in test_ik_analytic.py against Craig's formulas) as a second formulation; the steady
clock for the timeout. Randomness is seeded; time budgets are generous where the answer, not
the speed, is under test (figures are in bench/bench_ik.py).
"""
import math

import numpy as np
import pytest
from robot_samples import ROBOTS, S_B_T

from arm_kinematics import RobotModel
from arm_kinematics.ik import solve_ik


def load(name):
    return RobotModel.from_yaml(ROBOTS / f"{name}.yaml")


def reached(model, q, T_goal, tip="tool"):
    """(position error, max rotation-entry error) of fk(q) against the goal, by the model's own FK."""
    T = model.fk(q, tip)
    return np.linalg.norm(T[:3, 3] - T_goal[:3, 3]), np.abs(T[:3, :3] - T_goal[:3, :3]).max()


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_random_goals_are_solved_within_tolerance_and_limits(name):
    m = load(name)
    rng = np.random.default_rng(7 if name == "panda" else 5)
    Q = rng.uniform(m.lower, m.upper, (150, m.n))
    seed = 0.5 * (m.lower + m.upper)
    for q in Q:
        T = m.fk(q)
        r = solve_ik(m, T, seed=seed, timeout=0.5, solver="numeric")   # the UR5 has a closed form too
        assert r.success and r.status == "SUCCESS" and r.solver_used == "numeric", r.message
        assert m.within_limits(r.q)
        dp, dR = reached(m, r.q, T)
        assert dp <= 1e-5 and dR <= 1e-5                  # the default tolerances (m, rad)
        assert r.position_error == pytest.approx(dp, abs=1e-12)


def test_panda_is_redundant_and_stays_near_the_seed():
    m = load("panda")
    assert m.n == 7
    rng = np.random.default_rng(11)
    for q0 in rng.uniform(m.lower + 0.3, m.upper - 0.3, (30, 7)):
        T = m.fk(q0 + rng.normal(0.0, 0.02, 7))           # a goal close to the seed's pose
        r = solve_ik(m, T, seed=q0, timeout=0.5)
        assert r.success and r.attempts == 1              # found by the descent from the seed
        assert np.linalg.norm(r.q - q0) < 0.3             # not some other point of the self-motion


def test_numeric_solution_is_one_of_the_closed_form_solutions():
    m = load("puma560")                                   # 6 joints: finitely many solutions
    rng = np.random.default_rng(21)
    for q in rng.uniform(m.lower, m.upper, (40, 6)):
        T = m.fk(q)
        numeric = solve_ik(m, T, solver="numeric", timeout=0.5, position_tolerance=1e-10,
                           orientation_tolerance=1e-10)
        closed = solve_ik(m, T, solver="analytic", all_solutions=True)
        assert numeric.success and closed.success
        # joint 6 spans more than 2π: the two solvers may pick different turns of it
        gap = min(np.abs(np.angle(np.exp(1j * (numeric.q - s)))).max() for s in closed.solutions)
        assert gap < 1e-6


def test_tolerances_are_honoured():
    m = load("ur5")
    q = np.array([0.5, -1.2, 1.0, -0.8, 1.1, 0.3])
    T = m.fk(q)
    for tolerance in (1e-3, 1e-11):
        r = solve_ik(m, T, seed=q + 0.2, timeout=0.5, solver="numeric", position_tolerance=tolerance,
                     orientation_tolerance=tolerance)
        assert r.success and r.position_error <= tolerance and r.orientation_error <= tolerance
        dp, _ = reached(m, r.q, T)
        assert dp <= tolerance


def test_a_joint_spanning_a_full_turn_goes_round_its_limit():
    m = load("ur5")                                       # shoulder_pan_joint: [−2π, 2π]
    seed = np.array([6.1, -1.2, 1.0, -0.8, 1.1, 0.3])
    goal = seed + np.array([0.4, 0.05, -0.05, 0.05, 0.05, 0.05])    # q1 = 6.5 > 2π: ≡ 6.5 − 2π
    r = solve_ik(m, m.fk(goal), seed=seed, max_attempts=1, timeout=1.0, solver="numeric")
    assert r.success and r.attempts == 1                  # the first descent, no restart
    assert r.q[0] == pytest.approx(6.5 - 2.0 * np.pi, abs=1e-4)


def test_same_random_seed_same_answer():
    m = load("panda")
    seed = 0.5 * (m.lower + m.upper)
    rng = np.random.default_rng(3)
    restarted = 0
    for q in rng.uniform(m.lower, m.upper, (15, 7)):
        T = m.fk(q)
        a = solve_ik(m, T, seed=seed, timeout=1.0, random_seed=42)
        b = solve_ik(m, T, seed=seed, timeout=1.0, random_seed=42)
        assert a.success and np.array_equal(a.q, b.q) and a.attempts == b.attempts
        restarted += a.attempts > 1
    assert restarted > 0                                  # the restarts were exercised too


def test_timeout_is_honoured_on_an_unreachable_goal():
    m = load("panda")
    T = np.eye(4)
    # 0.95 m from the shoulder: inside the reach ball (0.986 m, a bound) but beyond the Panda's
    # true reach (0.858 m), so only the search can find out, and it runs out of time
    T[:3, 3] = [0.95, 0.0, 0.333]
    solve_ik(m, m.fk(0.5 * (m.lower + m.upper)))          # the first call builds the model's caches
    for timeout in (0.002, 0.02):
        r = solve_ik(m, T, timeout=timeout)
        assert not r.success and r.status == "TIMED_OUT" and r.q is None
        # stops at the budget: the overshoot allowed is one more descent step plus the time a
        # loaded 2-core machine may not schedule the process (0.05 s failed at load 10)
        assert timeout <= r.solve_time < timeout + 0.25
        assert r.best_q is not None and m.within_limits(r.best_q)
        assert r.position_error == pytest.approx(reached(m, r.best_q, T)[0], abs=1e-9)
        assert r.position_error > 0.05


def test_max_attempts_ends_the_search_without_a_timeout():
    m = load("ur5")
    T = np.eye(4)
    T[:3, 3] = [1.15, 0.0, 0.0]            # inside the reach ball (1.19 m), beyond the reach (1.04 m)
    r = solve_ik(m, T, timeout=10.0, max_attempts=3, solver="numeric")
    assert r.status == "NO_IK_SOLUTION" and r.attempts == 3 and r.solve_time < 1.0


@pytest.mark.parametrize("solver", ["auto", "numeric"])
def test_a_goal_beyond_the_reach_bound_is_no_ik_solution_at_once(solver):
    m = load("panda")
    T = np.eye(4)
    T[:3, 3] = [5.0, 0.0, 0.0]                            # 5 m from the Panda's base
    r = solve_ik(m, T, solver=solver, timeout=1.0)
    assert r.status == "NO_IK_SOLUTION" and not r.success and r.q is None and r.attempts == 0
    assert "out of reach" in r.message and r.solve_time < 0.1       # no search ran (budget: 1 s)
    assert r.details["goal_distance"] > r.details["reach_radius"]


def test_reach_bound_holds_every_reachable_position():
    """The bound is conservative: no seeded FK sample of any frame of any robot lies outside it."""
    from arm_kinematics.ik.reach import reach_ball
    rng = np.random.default_rng(44)
    for path in sorted(ROBOTS.glob("*.yaml")):
        m = RobotModel.from_yaml(path)
        Q = rng.uniform(np.maximum(m.lower, -7.0), np.minimum(m.upper, 7.0), (10_000, m.n))
        for frame in ["tool", "wrist"] + [f"link_{i}" for i in range(1, m.n)]:
            k, offset = m.frame_link(frame)
            centre, radius = reach_ball(m, k, offset)
            distance = np.linalg.norm(m.fk_batch(Q, frame)[:, :3, 3] - centre, axis=1)
            assert distance.max() <= radius * (1 + 1e-12), f"{m.name} {frame}: {distance.max()} > {radius}"
            assert distance.max() >= 0.5 * radius       # and not uselessly loose


def test_all_solutions_are_distinct_and_nearest_first():
    m = load("ur5")
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.9, 0.2])
    seed = q + 0.1
    r = solve_ik(m, m.fk(q), seed=seed, all_solutions=True, timeout=2.0, max_attempts=60,
                 solver="numeric")
    assert r.success and len(r.solutions) >= 2
    distances = [np.linalg.norm(s - seed) for s in r.solutions]
    assert distances == sorted(distances)
    assert np.array_equal(r.q, r.solutions[0])
    S = np.array(r.solutions)
    assert min(np.abs(S[i] - S[j]).max() for i in range(len(S)) for j in range(i)) > 1e-3
    for s in S:
        assert reached(m, s, m.fk(q))[0] <= 1e-5


def test_a_tip_on_an_inner_link_moves_only_the_joints_before_it():
    m = load("panda")
    rng = np.random.default_rng(8)
    seed = 0.5 * (m.lower + m.upper)
    q = rng.uniform(m.lower, m.upper)
    T = m.fk(q, "link_6")                                 # 6 joints for a 6-D goal
    r = solve_ik(m, T, seed=seed, tip="link_6", timeout=1.0)
    assert r.success and r.solver_used == "numeric"
    assert r.q[6] == seed[6]
    assert reached(m, r.q, T, "link_6")[0] <= 1e-5


def test_goal_in_the_station_for_the_tool_numerically():
    m = RobotModel.from_urdf(ROBOTS / "ur5.urdf", None, "tool0")   # a URDF chain
    q = np.array([0.4, -1.3, 1.1, -1.0, -1.2, 0.7])
    B_G_T = m.fk(q, "tool0")
    r = solve_ik(m, m.S_B_T @ B_G_T, goal_frame="station", tip="tool0", seed=q + 0.05, timeout=0.5,
                 solver="numeric")
    assert r.success and r.solver_used == "numeric"
    assert reached(m, r.q, B_G_T, "tool0")[0] <= 1e-5


def test_numeric_on_a_closed_form_arm_when_asked():
    m = load("stanford")                                  # prismatic joint 3
    q = np.array([0.3, -0.7, 0.8, 0.4, 0.6, -0.2])
    r = solve_ik(m, m.fk(q), seed=q + 0.05, solver="numeric", timeout=0.5)
    assert r.success and r.solver_used == "numeric" and np.allclose(r.q, q, atol=1e-4)
    assert math.isfinite(r.solve_time) and r.iterations >= 1


@pytest.mark.parametrize("solver", ["numeric", "analytic"])
def test_goal_in_a_turned_station_with_a_turned_tool(station_robot_path, solver):
    """F14 with ^S_B T ≠ I and a rotated tool: the goal ^S_G T is built with the hand-typed
    ^S_B T (robot_samples), so dropping the station or using ^S_B T for ^B_S T fails."""
    m = RobotModel.from_yaml(station_robot_path)
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    B_G_T = m.fk(q)
    r = solve_ik(m, S_B_T @ B_G_T, goal_frame="station", seed=q + 0.05, solver=solver, timeout=0.5)
    assert r.success, r.message
    position_error, rotation_error = reached(m, r.q, B_G_T)
    assert position_error <= 1e-5 and rotation_error <= 1e-4
