"""The controller and the driver on each executor of ARM_EXECUTOR (real processes, lockstep):
timers, /joint_states, services, parameter services, ~/set_mode and the FollowJointTrajectory
action (goal, feedback, result) all work, and a running goal never holds up the loop."""
import numpy as np
import pytest
from closed_loop_rig import PUMA, Q0, Rig, set_mode, set_parameters, trajectory_message
from rcl_interfaces.srv import GetParameters

from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import plan
from arm_control.trajectory_execution import SUCCESSFUL
from arm_kinematics import RobotModel
from arm_ros.executor import EXECUTORS

TARGET = [0.3, -0.3, 0.5, 0.2, 0.2, 0.1]


@pytest.mark.parametrize("executor", EXECUTORS)
def test_goal_feedback_result_set_mode_and_parameters_on_each_executor(ros, executor):
    ros.env["ARM_EXECUTOR"] = executor
    rig = Rig(ros)
    model = RobotModel.from_yaml(PUMA)
    samples = plan("ruckig", np.array(Q0), [np.array(TARGET)], JointLimits.from_model(model),
                   velocity_scaling=0.5, acceleration_scaling=0.5, sample_period=0.01)
    feedback = []
    future = rig.action.send_goal_async(
        FollowJointTrajectory.Goal(trajectory=trajectory_message(model.joint_names, samples)),
        feedback_callback=lambda m: feedback.append(m.feedback))
    ros.spin_until(future.done, 30.0, "the goal to be accepted")
    handle = future.result()
    assert handle.accepted
    t_accepted = rig.now
    result = rig.result(handle)
    assert result.error_code == SUCCESSFUL, result.error_string
    # The loop ran through the goal (the driver steps only when the controller answers): the
    # states cover the whole move, and feedback came from the loop as it went.
    assert rig.now >= t_accepted + samples.duration - 0.1
    print(f"\n{executor}: {len(feedback)} feedback messages over {samples.duration:.2f} s simulated")
    assert len(feedback) >= 5 and list(feedback[-1].joint_names) == list(model.joint_names)
    stamps = [f.header.stamp.sec + f.header.stamp.nanosec * 1e-9 for f in feedback]
    # (two pump ticks may see the same snapshot when the loop is slow: equal stamps)
    assert np.all(np.diff(stamps) >= 0) and stamps[-1] > stamps[0], "feedback follows the loop's time"
    np.testing.assert_allclose(rig.states[-1][1], TARGET, atol=0.02)

    answer = set_mode(rig, "joint_pd")
    assert answer.success and answer.previous_mode == "computed_torque", answer.message
    assert set_parameters(rig, "arm_controller", {"constraints.goal_time": 2.0}) == [(True, "")]
    values = ros.call(ros.node.create_client(GetParameters, "/arm_controller/get_parameters"),
                      GetParameters.Request(names=["constraints.goal_time"])).values
    assert values[0].double_value == 2.0
    before = len(rig.states)
    ros.spin_until(lambda: len(rig.states) > before + 50, 60.0, "the loop running after the calls")

