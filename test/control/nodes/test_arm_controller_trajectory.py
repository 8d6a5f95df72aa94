"""The controller's trajectory execution and loop without ROS (as ros2_controllers tests its
trajectory and tolerance units without a controller)."""
import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_control.control_loop import ControlLoop
from arm_control.controllers import ComputedTorqueController, ComputedTorqueGains, MeasuredState
from arm_control.trajectory_execution import (
    GOAL_TOLERANCE_VIOLATED,
    INVALID_GOAL,
    INVALID_JOINTS,
    OLD_HEADER_TIMESTAMP,
    PATH_TOLERANCE_VIOLATED,
    RUNNING,
    SUCCESSFUL,
    ActiveTrajectory,
    GoalDefaults,
    GoalRejected,
    Tolerances,
    TrajectoryGoal,
    check_tolerances,
    segment_coefficients,
    validate_goal,
)
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
NAMES = list(MODEL.joint_names)
DEFAULTS = GoalDefaults(Tolerances.of(3), Tolerances.of(3, 0.01, 0.05), 0.5)


def goal(times, positions, velocities=(), names=NAMES, **kw):
    return TrajectoryGoal(names, times, positions, list(velocities) or [[] for _ in times],
                          [[] for _ in times], **kw)


def resolve(g, now=0.0):
    return validate_goal(MODEL, g, now, DEFAULTS)


@pytest.mark.parametrize("degree", [1, 3, 5])
def test_segments_meet_their_end_states(degree):
    rng = np.random.default_rng(1)
    p0, v0, a0, p1, v1, a1 = rng.normal(size=(6, 3))
    T = 0.7
    c = segment_coefficients(T, p0, v0, a0, p1, v1, a1, degree)
    powers = np.array([T**k for k in range(6)])
    np.testing.assert_allclose(powers @ c, p1, atol=1e-12)
    np.testing.assert_allclose(c[0], p0)
    if degree >= 3:
        np.testing.assert_allclose(np.arange(6) * np.r_[0, powers[:5]] @ c, v1, atol=1e-11)
        np.testing.assert_allclose(c[1], v0)
    if degree == 5:
        second = np.array([k * (k - 1) * T ** max(k - 2, 0) for k in range(6)])
        np.testing.assert_allclose(second @ c, a1, atol=1e-10)
        np.testing.assert_allclose(2 * c[2], a0)


def test_a_trajectory_starts_from_the_state_it_takes_over():
    """No jump: at the start the reference is exactly the state being followed (q, q̇, q̈)."""
    g = resolve(goal([0.5, 1.0], [[0.2, 0.1, 0.0], [0.4, 0.2, 0.1]], [[0.3, 0.1, 0.0], [0.0, 0.0, 0.0]]))
    q, qd = np.array([0.1, -0.1, 0.05]), np.array([0.5, 0.2, -0.3])
    active = ActiveTrajectory(g, 2.0, q, qd, np.zeros(3))
    p, v, _ = active.sample(2.0)
    np.testing.assert_allclose(p, q)
    np.testing.assert_allclose(v, qd)
    np.testing.assert_allclose(active.sample(2.5)[0], [0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(active.sample(3.5)[0], [0.4, 0.2, 0.1])       # held after the end
    np.testing.assert_allclose(active.sample(1.0)[0], q)                       # before the start


def test_validation_codes_name_the_field():
    cases = [(goal([], []), INVALID_GOAL, "no points"),
             (goal([0.5], [[0, 0, 0]], names=["joint_1", "joint_2", "elbow"]), INVALID_JOINTS, "elbow"),
             (goal([0.5], [[0, 0]], names=NAMES[:2]), INVALID_JOINTS, "allow_partial_joints_goal"),
             (goal([0.5], [[0, 0, 0]], names=NAMES[:2] + NAMES[:1]), INVALID_JOINTS, "'joint_1' appears"),
             (goal([0.5, 0.5], [[0, 0, 0], [0, 0, 0]]), INVALID_GOAL, r"points\[1\].time_from_start"),
             (goal([0.5], [[9.0, 0, 0]]), INVALID_GOAL, "joint_1"),
             (goal([0.5], [[0, 0]]), INVALID_GOAL, r"points\[0\].positions: 2 values for 3"),
             (goal([0.5], [[np.nan, 0, 0]]), INVALID_GOAL, "positions of joint_1 is not finite"),
             (goal([0.5], [[0.0, 0, 0]], [[0.1, 0, 0]]), INVALID_GOAL, "not zero"),
             (goal([0.5, 1.0], [[0.0, 0, 0]] * 2, [[0, 1e300, 0], [0, 0, 0]]), INVALID_GOAL,
              r"points\[0\].velocities: joint joint_2 = 1e\+300 is beyond its limit"),
             (goal([0.5], [[0.0, 0, 0]], efforts=[[1.0, 0, 0]]), INVALID_GOAL, "effort"),
             (goal([0.5], [[0.0, 0, 0]], start_time=1.0), OLD_HEADER_TIMESTAMP, "before now"),
             (goal([0.5], [[0.0, 0, 0]], path_tolerance=(("joint_1", np.nan, 0, 0),)), INVALID_GOAL, "NaN")]
    for g, code, text in cases:
        with pytest.raises(GoalRejected, match=text) as caught:
            validate_goal(MODEL, g, 2.0, DEFAULTS)
        assert caught.value.code == code
    tolerant = resolve(goal([0.5], [[0, 0, 0]], path_tolerance=(("joint_2", 0.1, 0.0, 0.0),
                                                                 ("joint_3", -1.0, 0.0, 0.0))))
    assert tolerant.path.position.tolist() == [np.inf, 0.1, np.inf]


def test_an_illegal_tolerance_falls_back_to_the_defaults_as_the_jtc():
    """tolerances.hpp get_segment_tolerances: an unknown joint or a negative value other than -1
    anywhere makes the whole goal run with the defaults (and a warning), -1 s of goal time waits
    for ever, 0 keeps the default."""
    for entries, why in (((("joint_2", 0.1, 0.0, 0.0), ("elbow", 0.1, 0.0, 0.0)), "'elbow' does not exist"),
                         ((("joint_2", 0.1, 0.0, 0.0), ("joint_3", -0.5, 0.0, 0.0)), "-0.5")):
        g = resolve(goal([0.5], [[0, 0, 0]], path_tolerance=entries, goal_time_tolerance=2.0))
        assert why in g.warning and g.path is DEFAULTS.path and g.goal_time_tolerance == 0.5
    assert resolve(goal([0.5], [[0, 0, 0]], goal_time_tolerance=-1.0)).goal_time_tolerance == np.inf
    assert resolve(goal([0.5], [[0, 0, 0]], goal_time_tolerance=-2.0)).warning
    assert resolve(goal([0.5], [[0, 0, 0]], goal_time_tolerance=0.0)).goal_time_tolerance == 0.5


def test_a_partial_goal_holds_the_joints_it_leaves_out():
    partial = GoalDefaults(DEFAULTS.path, DEFAULTS.goal, 0.5, allow_partial=True)
    g = validate_goal(MODEL, goal([0.5], [[0.3]], names=["joint_2"]), 0.0, partial)
    assert g.given.tolist() == [False, True, False]
    q = np.array([0.1, -0.2, 0.25])
    active = ActiveTrajectory(g, 1.0, q, np.zeros(3), np.zeros(3))
    for t in (1.0, 1.2, 1.5, 2.0):
        p = active.sample(t)[0]
        assert p[0] == q[0] and p[2] == q[2]
    assert active.hold_end[0].tolist() == [0.1, 0.3, 0.25]
    with pytest.raises(GoalRejected, match="joint_names is empty"):
        validate_goal(MODEL, goal([0.5], [[]], names=[]), 0.0, partial)


def test_tolerances_decide_the_outcome():
    g = resolve(goal([1.0], [[0.3, 0.0, 0.0]], path_tolerance=(("joint_1", 0.05, 0.0, 0.0),)))
    active = ActiveTrajectory(g, 0.0, np.zeros(3), np.zeros(3), np.zeros(3))
    zero = np.zeros(3)
    desired = active.sample(0.5)
    assert check_tolerances(active, 0.5, desired, desired[0], desired[1], NAMES)[0] == RUNNING
    code, message = check_tolerances(active, 0.5, desired, desired[0] - [0.06, 0, 0], desired[1], NAMES)
    assert code == PATH_TOLERANCE_VIOLATED and "joint_1" in message
    end = active.sample(1.0)
    assert check_tolerances(active, 1.0, end, np.array([0.305, 0, 0]), zero, NAMES)[0] == SUCCESSFUL
    assert check_tolerances(active, 1.2, end, np.array([0.33, 0, 0]), zero, NAMES)[0] == RUNNING
    late = check_tolerances(active, 1.6, end, np.array([0.33, 0, 0]), zero, NAMES)
    assert late[0] == GOAL_TOLERANCE_VIOLATED
    forever = ActiveTrajectory(resolve(goal([1.0], [[0.3, 0.0, 0.0]], goal_time_tolerance=-1.0)), 0.0,
                               np.zeros(3), zero, zero)
    assert check_tolerances(forever, 1e6, end, np.array([0.33, 0, 0]), zero, NAMES)[0] == RUNNING


def test_the_first_sample_is_path_checked_even_past_the_end():
    """JTC checks the path tolerance of the first sample always (test_no_time_from_start_state_
    tolerance_fail): a single point at t = 0 the arm is not at is a path violation."""
    g = resolve(goal([0.0], [[0.3, 0.0, 0.0]], path_tolerance=(("joint_1", 0.01, 0.0, 0.0),)))
    active = ActiveTrajectory(g, 0.0, np.zeros(3), np.zeros(3), np.zeros(3))
    desired = active.sample(0.0)
    code, _ = check_tolerances(active, 0.0, desired, np.zeros(3), np.zeros(3), NAMES)
    assert code == PATH_TOLERANCE_VIOLATED


def test_the_loop_replaces_cancels_and_refuses_bad_states():
    controller = ComputedTorqueController(MODEL, ComputedTorqueGains.from_bandwidth(20.0))
    loop = ControlLoop(MODEL, {"computed_torque": controller}, "computed_torque")
    q, qd = np.zeros(3), np.zeros(3)
    assert loop.cycle(0.0, q, qd).command is not None
    loop.submit_trajectory("a", resolve(goal([1.0], [[0.5, 0.2, 0.0]])))
    references = []
    for k in range(1, 400):
        t = k * 1e-3
        if k == 200:
            loop.submit_trajectory("b", resolve(goal([1.0], [[-0.2, 0.0, 0.3]])))
        result = loop.cycle(t, q, qd)
        references.append(result.reference.q.copy())
        q = result.reference.q.copy()          # a perfect arm: the test is about the reference
    steps = np.abs(np.diff(references, axis=0)).max()
    outcomes = loop.take_outcomes()
    assert [(o.token, o.code) for o in outcomes] == [("a", None)] and "replaced" in outcomes[0].message
    assert steps < 5e-3, f"reference step {steps}"
    loop.submit_cancel("b")
    held = loop.cycle(0.4, q, qd).reference.q
    np.testing.assert_allclose(held, q)
    assert [o.token for o in loop.take_outcomes()] == ["b"]
    assert loop.cycle(0.4, q, qd).command is None, "a repeated stamp is not answered"
    assert "not finite" in loop.cycle(0.5, np.full(3, np.nan), qd).reason


def test_after_a_braked_driver_lets_go_the_loop_holds_with_its_own_output():
    """While the driver is braked it applies none of the efforts sent; on release the hold must
    not start from the last (mid-motion) command: the integrator is not preset to it."""
    gains = ComputedTorqueGains.from_bandwidth(20.0, integral=True)
    loop = ControlLoop(MODEL, {"computed_torque": ComputedTorqueController(MODEL, gains)},
                       "computed_torque")
    q, qd = np.zeros(3), np.zeros(3)
    loop.cycle(0.0, q, qd)
    loop.submit_trajectory("a", resolve(goal([0.5], [[0.8, -0.4, 0.3]])))
    for k in range(1, 100):        # a fast move with a lagging arm: large efforts
        loop.cycle(k * 1e-3, q, qd)
        q = q + 0.5 * (loop.reference.q - q)
    moving = loop.last_tau.copy()
    for k in range(100, 110):      # braked: the arm stops where it is
        braked = loop.cycle(k * 1e-3, q, np.zeros(3), driver_braked=True)
    released = loop.cycle(0.11, q, np.zeros(3)).command
    # Independent reference: a fresh controller holding the same still state (∫e = 0).
    fresh = ComputedTorqueController(MODEL, gains)
    state = MeasuredState(q, np.zeros(3))
    expected = fresh.compute(state, fresh.reset(state), 1e-3).tau
    assert np.abs(moving - expected).max() > 1.0, "the test needs a mid-motion effort far from holding"
    np.testing.assert_allclose(braked.command, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(released, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(loop.reference.q, q)


def test_a_first_point_at_time_zero_does_not_make_the_reference_jump():
    """MoveIt's first point is its start state, already behind a moving arm: skipped."""
    g = resolve(goal([0.0, 1.0], [[0.0, 0.0, 0.0], [0.4, 0.2, 0.1]]))
    q = np.array([0.1, 0.05, 0.0])
    active = ActiveTrajectory(g, 3.0, q, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(active.sample(3.0)[0], q)
    np.testing.assert_allclose(active.sample(3.5)[0], 0.5 * (q + [0.4, 0.2, 0.1]))
