"""PD + gravity and PID (mode joint_pd) on the third-party arms, as the driver's physics runs them
(pure, no ROS): the schedule of arm_control.controllers.sampling judged per unit of each joint's
inertia keeps them stable at rest at 1 kHz and at the slow, late states of a loaded machine,
where the nominal gains diverge (the Panda's last joint weighs 0.005 kg·m²: K_v = 40 N·m·s/rad
is 8,000 1/s per unit mass, unstable at any period over 0.1 ms).

Not covered: states both slow and late (25-70 ms, applied an interval or two late) diverge with
or without the schedule: the wrist's servo scaled that far down (s < 0.01) no longer holds the
uncompensated coupling and the delayed gravity terms; computed torque holds there
(test_stability_sampling.py). docs/controllers.md says so."""
import numpy as np
import pytest
from loop_at_rest import held_at_rest
from stability_rig import load_model

from arm_control.controllers import JointPDController, JointPDGains, MeasuredState
from arm_control.nodes.controller_parameters import GAIN_PARAMETERS

DEFAULTS = {gain: default[0] for gain, _, default, _ in GAIN_PARAMETERS["joint_pd"]}
PID = dict(DEFAULTS, ki=400.0)       # an integral on every joint (the default has none)


def pd_at_rest(robot, gains, scheduled, interval, delay, seconds=3.0, seed=3):
    """`robot` held by joint_pd with `gains` in DynamicJointSimulator, started 1 mrad off its
    hold pose; the state interval drawn from `interval` (s, low and high) and each effort applied
    `delay` intervals late (the state's latency says so) → (max |q̇|, max |q − q_hold|)."""
    model = load_model(robot)
    pd = JointPDController(model, JointPDGains(**dict(gains, integral_limit=0.05)))
    return held_at_rest(model, pd, scheduled, interval, delay, delay * float(np.mean(interval)),
                        interval[0], seconds, seed, check=True)


@pytest.mark.parametrize("robot", ["PANDA", "UR5"])
@pytest.mark.parametrize("gains", [DEFAULTS, PID], ids=["pd", "pid"])
@pytest.mark.parametrize("interval, delay", [((1e-3, 1e-3), 0), ((0.025, 0.07), 0)], ids=["1kHz", "slow"])
def test_joint_pd_holds_the_third_party_arms_only_when_scheduled(robot, gains, interval, delay):
    max_qd, off = pd_at_rest(robot, gains, True, interval, delay)
    assert max_qd < 0.3 and off < 0.01, (max_qd, off)        # the 1 mrad start decays
    fixed_qd, fixed_off = pd_at_rest(robot, gains, False, interval, delay)
    assert fixed_qd > 10.0 * max_qd, (fixed_qd, fixed_off)    # the nominal gains: unstable


def test_a_heavy_arm_keeps_its_nominal_pd_gains_at_1_khz():
    """The PUMA's rotors make every joint heavy enough: at 1 kHz nothing is scaled."""
    from arm_kinematics import RobotModel
    from arm_kinematics.robot_files import SOURCE_ROOT
    puma = RobotModel.from_yaml(SOURCE_ROOT / "config" / "robots" / "puma560.yaml")
    pd = JointPDController(puma, JointPDGains(**DEFAULTS))
    state = MeasuredState(np.zeros(6), np.zeros(6))
    pd.compute(state, pd.reset(state), 1e-3)
    np.testing.assert_array_equal(pd.bandwidth_scale, np.ones(6))
    np.testing.assert_array_equal(pd.kp, np.full(6, DEFAULTS["kp"]))
