"""sim_driver's parameters (issue 22): command_timeout applies at run time, every other setting
that cannot change while running is read-only (refused with a reason), and a bad
initial_positions stops the driver at start with a message naming it. The default start pose
keeps clear of the limits (issue 20: a Panda's joint 6 at 0 sits 0.0175 rad from its limit)."""
import numpy as np
import pytest
from closed_loop_rig import PUMA, Q0, set_parameters
from diagnostic_msgs.msg import DiagnosticStatus
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState

from arm_control.nodes.sim_driver import LATCHED
from arm_control.nodes.sim_driver_parameters import START_MARGIN, default_initial_positions
from arm_dynamics import gravity_torques
from arm_kinematics import RobotModel
from arm_kinematics.robot_files import load_robot_source
from arm_ros.common import RELIABLE


class Params:
    """set_parameters of closed_loop_rig needs only .ros"""

    def __init__(self, ros):
        self.ros = ros


def test_command_timeout_applies_at_run_time_and_the_rest_is_read_only(ros):
    model = RobotModel.from_yaml(PUMA)
    ros.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "publish_rate": 200.0,
                             "initial_positions": Q0})
    status, states = [], []
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: states, 30.0, "the first state")
    ros.wait_for_subscriber(commands)
    rig = Params(ros)
    for name, value in (("time_mode", "x"), ("command_interface", "x"), ("initial_positions", [float("nan")]),
                        ("initial_positions", [0.0]), ("publish_rate", 5.0), ("lockstep_period", 0.5)):
        [(ok, reason)] = set_parameters(rig, "sim_driver", {name: value})
        assert not ok and "read-only" in reason, (name, reason)
    [(ok, _)] = set_parameters(rig, "sim_driver", {"command_timeout": -1.0})
    assert not ok, "a negative timeout was accepted"
    assert set_parameters(rig, "sim_driver", {"command_timeout": 0.3}) == [(True, "")]
    commands.publish(JointState(name=list(model.joint_names),
                                effort=gravity_torques(model, np.array(Q0)).tolist()))
    ros.spin_until(lambda: status[-1].message == "running", 10.0, "the driver to run on the command")
    # No more commands: the timeout set at run time brakes.
    ros.spin_until(lambda: "command timeout" in status[-1].message, 10.0, "the run-time command timeout")
    assert "0.3 s" in status[-1].message, status[-1].message


@pytest.mark.parametrize("value, message", [
    ([0.0, 0.1], "parameter 'initial_positions' needs 6 values"),
    ([float("nan"), 0.0, 0.0, 0.0, 0.0, 0.0], "joint_1 = nan is not finite"),
    ([9.0, 0.0, 0.0, 0.0, 0.0, 0.0], "joint_1 = 9 is outside its limits"),
])
def test_a_bad_initial_pose_stops_the_driver_at_start_naming_it(ros, value, message):
    proc = ros.start("sim_driver", {"robot": PUMA, "initial_positions": value})
    assert proc.popen.wait(timeout=60) == 2
    assert "cannot start" in proc.log() and message in proc.log(), proc.log()


@pytest.mark.parametrize("robot", ["panda.yaml", "ur5.urdf", "puma560.yaml", "stanford.yaml"])
def test_the_default_start_pose_keeps_clear_of_the_limits(robot):
    model = load_robot_source(str(ROBOTS / robot)).model
    q0 = default_initial_positions(model)
    margin = np.minimum(q0 - model.lower, model.upper - q0) / (model.upper - model.lower)
    assert margin.min() >= START_MARGIN - 1e-12, dict(zip(model.joint_names, margin.round(4), strict=True))
