"""sim_driver's brakes as a real process (effort interface, real time): held at start-up, the
emergency stop latches whatever is commanded until ~/release, the command timeout brakes; each
shows on ~/status (diagnostic_msgs/DiagnosticStatus) with its reason."""
import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from arm_control.nodes.sim_driver import LATCHED
from arm_dynamics import gravity_torques
from arm_kinematics import RobotModel
from arm_ros.common import RELIABLE

PUMA = str(ROBOTS / "puma560.yaml")
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]


def effort_driver(ros):
    """A real-time effort sim_driver (200 Hz states, command_timeout 0.3 s) and the test's view:
    (model, states, status, the /joint_commands publisher)."""
    model = RobotModel.from_yaml(PUMA)
    ros.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "publish_rate": 200.0,
                             "command_timeout": 0.3, "initial_positions": Q0})
    states, status = [], []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    return model, states, status, ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)


def test_brakes_at_start_up_emergency_stop_release_and_timeout(ros):
    model, states, status, commands = effort_driver(ros)
    ros.spin_until(lambda: len(states) > 100, 30.0, "0.5 s of joint states")
    ros.wait_for_subscriber(commands)
    # Start-up: the brakes hold the initial pose against gravity (no command yet).
    np.testing.assert_array_equal(states[-1].position, Q0)
    assert status[-1].level == DiagnosticStatus.WARN and "start-up" in status[-1].message

    def command(tau):
        commands.publish(JointState(name=list(model.joint_names), effort=list(tau)))
    hold = gravity_torques(model, np.array(Q0))
    push = hold + np.array([60.0, 0, 0, 0, 0, 0])        # well above joint 1's Coulomb friction
    command(push)
    ros.spin_until(lambda: states[-1].position[0] > Q0[0] + 0.05, 10.0, "joint 1 to move when commanded")
    assert status[-1].message == "running"

    call = ros.call
    response = call(ros.node.create_client(Trigger, "/sim_driver/emergency_stop"), Trigger.Request())
    assert response.success
    ros.spin_until(lambda: status[-1].level == DiagnosticStatus.ERROR, 10.0, "the emergency stop status")
    ros.spin_until(lambda: not any(states[-1].velocity), 10.0, "the arm to stop")
    stopped = np.array(states[-1].position)
    for _ in range(20):                                   # commands are ignored while latched
        command(push)
        ros.executor.spin_once(timeout_sec=0.02)
    count = len(states)
    ros.spin_until(lambda: len(states) > count + 60, 10.0, "0.3 s more")
    np.testing.assert_array_equal(states[-1].position, stopped)
    np.testing.assert_array_equal(states[-1].effort, 0.0)
    assert "emergency stop" in status[-1].message

    assert call(ros.node.create_client(Trigger, "/sim_driver/release"), Trigger.Request()).success
    ros.spin_until(lambda: status[-1].level == DiagnosticStatus.OK, 10.0, "the release")
    command(hold)                                          # hold still: gravity only
    ros.spin_until(lambda: any(states[-1].effort), 10.0, "the driver to apply the command")
    # No more commands: the timeout brakes and holds, and says so.
    ros.spin_until(lambda: "command timeout" in status[-1].message, 10.0, "the command timeout")
    ros.spin_until(lambda: not any(states[-1].velocity), 10.0, "the arm to stop")
    braked = np.array(states[-1].position)
    count = len(states)
    ros.spin_until(lambda: len(states) > count + 100, 10.0, "0.5 s of holding")
    np.testing.assert_array_equal(states[-1].position, braked)
    print(f"\nstatus messages: {[s.message for s in status]}")


def test_a_stale_command_does_not_release_the_timeout_brake(ros):
    """Real time: a command stamped more than command_timeout before the driver's clock (held back
    by a cut link and delivered when it heals) is refused and counted on ~/status; the timeout
    brake holds. A command stamped with the newest state's stamp (as arm_controller does), or
    unstamped (a user's `ros2 topic pub`), is taken and releases it."""
    model, states, status, commands = effort_driver(ros)
    ros.spin_until(lambda: states and status, 30.0, "a joint state and the status")
    ros.wait_for_subscriber(commands)
    hold = gravity_torques(model, np.array(Q0)).tolist()

    def values(msg):
        return {kv.key: kv.value for kv in msg.values}

    stale = JointState(name=list(model.joint_names), effort=hold)
    stale.header.stamp = states[-1].header.stamp
    stale.header.stamp.sec -= 2                      # two seconds before a state the driver sent
    commands.publish(stale)
    ros.spin_until(lambda: values(status[-1]).get("rejected_commands") == "1", 10.0, "the refusal")
    assert "stale" in values(status[-1])["last_rejection"]
    assert "braked" in status[-1].message, "a stale command released the brake"
    fresh = JointState(name=list(model.joint_names), effort=hold)

    def answer_the_newest_state():
        fresh.header.stamp = states[-1].header.stamp
        commands.publish(fresh)
    ros.spin_until(lambda: status[-1].message == "running" or answer_the_newest_state(), 10.0,
                   "a fresh command to release the brake")
    ros.spin_until(lambda: "command timeout" in status[-1].message, 10.0, "the command timeout")
    unstamped = JointState(name=list(model.joint_names), effort=hold)
    ros.spin_until(lambda: status[-1].message == "running" or commands.publish(unstamped), 10.0,
                   "an unstamped command to release the brake")
    assert values(status[-1])["rejected_commands"] == "1"
