"""sim_driver as a real process: /joint_states out, /joint_commands in, ~/reset."""
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def driver(ros, robot_path):
    proc = ros.start("sim_driver", {"robot": robot_path("planar_3r"), "publish_rate": 200.0})
    received = []
    ros.node.create_subscription(JointState, "/joint_states", received.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: len(received) >= 3, 20.0, "three /joint_states messages")
    ros.wait_for_subscriber(commands)
    return proc, received, commands


def latest_positions(received):
    return np.array(received[-1].position)


def test_publishes_joint_states_and_follows_a_position_command(ros, driver):
    _, received, commands = driver
    assert received[-1].name == ["joint_1", "joint_2", "joint_3"]
    np.testing.assert_allclose(latest_positions(received), 0.0, atol=1e-12)

    target = np.array([0.4, -0.3, 0.2])
    commands.publish(JointState(name=["joint_1", "joint_2", "joint_3"], position=target.tolist()))
    ros.spin_until(lambda: np.allclose(latest_positions(received), target, atol=1e-9), 10.0,
                   "the joints to reach the commanded position")
    # Only one joint commanded: the others keep their targets.
    commands.publish(JointState(name=["joint_2"], position=[0.5]))
    ros.spin_until(lambda: np.allclose(latest_positions(received), [0.4, 0.5, 0.2], atol=1e-9), 10.0,
                   "joint_2 alone to move")


def stamp_seconds(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_motion_respects_the_velocity_limit(ros, robot_path):
    """The speed is measured, not read from the driver's velocity field: finite differences of
    the published positions over their stamps. Lockstep time, so each stamp is exactly the
    simulated time of its positions, however loaded the machine."""
    ros.start("sim_driver", {"robot": robot_path("planar_3r"), "time_mode": "lockstep",
                             "lockstep_period": 0.01, "physics_rate": 1000.0})
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: states, 20.0, "the initial joint state")
    ros.wait_for_subscriber(commands)
    moving = [states[-1]]
    for k in range(1, 131):                              # 1.3 s of simulated time
        commands.publish(JointState(name=["joint_1"], position=[3.0]))   # v_max = 3 rad/s
        ros.spin_until(lambda k=k: round(stamp_seconds(states[-1]) * 100) == k, 10.0,
                       f"the state after command {k}")
        moving.append(states[-1])
    t = np.array([stamp_seconds(m) for m in moving])
    q = np.array([m.position[0] for m in moving])
    np.testing.assert_allclose(np.diff(t), 0.01, rtol=1e-9)
    speed = np.abs(np.diff(q)) / np.diff(t)
    assert np.all(speed <= 3.0 * (1 + 1e-9)), f"fastest step {speed.max():.6f} rad/s > 3"
    assert speed.max() > 3.0 * (1 - 1e-6), "the arm reached its velocity limit, so the test checks it"
    assert q[-1] > 2.9


def test_bad_commands_are_rejected_and_the_driver_keeps_running(ros, driver):
    """Each bad command is rejected with its own message (logged, throttled to 1 s) and moves
    nothing; a good command after them is still followed."""
    import time

    proc, received, commands = driver
    commands.publish(JointState(name=["joint_1"], position=[0.3]))
    ros.spin_until(lambda: np.isclose(latest_positions(received)[0], 0.3, atol=1e-9), 10.0, "joint_1 at 0.3")
    cases = [
        (JointState(name=["no_such_joint"], position=[1.0]),
         "rejected /joint_commands: unknown joint 'no_such_joint' (model joints: joint_1, joint_2, joint_3)"),
        (JointState(name=["joint_1"], position=[float("nan")]),
         "rejected /joint_commands: position of 'joint_1' is not finite (nan)"),
        (JointState(name=["joint_1", "joint_2"], position=[1.0]),
         "rejected /joint_commands: position has 1 entries for 2 names"),
        # A joint named twice (issue 22): the out-of-limits first value must not hide behind the second.
        (JointState(name=["joint_1", "joint_1"], position=[1e300, 0.5]),
         "rejected /joint_commands: name: joint 'joint_1' appears twice"),
        (JointState(name=["joint_1"], position=[10.0]),              # beyond the limit
         "rejected /joint_commands: position command: joint joint_1 = 10 is outside its limits "
         "[-3.14159, 3.14159]"),
    ]
    for bad, message in cases:
        commands.publish(bad)
        ros.spin_until(lambda m=message: any(line.endswith(m) for line in proc.log().splitlines()),
                       10.0, f"the log line {message!r}")
        assert proc.alive()
        np.testing.assert_allclose(latest_positions(received), [0.3, 0.0, 0.0], atol=1e-9)
        time.sleep(1.1)   # the warning is throttled to one a second: let the next one through
    commands.publish(JointState(name=["joint_1"], position=[-0.2]))
    ros.spin_until(lambda: np.isclose(latest_positions(received)[0], -0.2, atol=1e-9), 10.0,
                   "joint_1 at -0.2 after the bad commands")


def test_reset_returns_to_the_initial_positions(ros, driver):
    _, received, commands = driver
    commands.publish(JointState(name=["joint_3"], position=[1.0]))
    ros.spin_until(lambda: np.isclose(latest_positions(received)[2], 1.0, atol=1e-9), 10.0, "joint_3 at 1")
    response = ros.call(ros.node.create_client(Trigger, "/sim_driver/reset"), Trigger.Request())
    assert response.success
    ros.spin_until(lambda: np.allclose(latest_positions(received), 0.0, rtol=0, atol=1e-12), 10.0,
                   "the reset pose")


def test_a_bad_robot_file_stops_the_driver_with_a_message(ros, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ndh_convention: modified\njoints: []\n")
    proc = ros.start("sim_driver", {"robot": str(bad)})
    assert proc.popen.wait(timeout=30) == 2
    assert "joints" in proc.log() and str(bad) in proc.log()


def test_lockstep_effort_driver_is_deterministic_and_owns_the_clock(ros, robot_path):
    """Each effort command advances the simulation by exactly one lockstep period; the result
    equals the pure simulator run offline with the same commands, to the last digit."""
    from rosgraph_msgs.msg import Clock

    from arm_control.simulation import DynamicJointSimulator
    from arm_dynamics import gravity_torques
    from arm_kinematics import RobotModel

    path = robot_path("planar_3r")
    q0 = [0.3, -0.4, 0.5]
    ros.start("sim_driver", {"robot": path, "command_interface": "effort", "time_mode": "lockstep",
                             "lockstep_period": 0.01, "physics_rate": 1000.0, "initial_positions": q0})
    states, clocks = [], []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.node.create_subscription(Clock, "/clock", clocks.append, 10)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: states, 20.0, "the initial joint state")
    ros.wait_for_subscriber(commands)
    assert states[-1].header.stamp.sec == 0 and states[-1].header.stamp.nanosec == 0
    model = RobotModel.from_yaml(path)
    offline = DynamicJointSimulator(model, np.array(q0))
    names = ["joint_1", "joint_2", "joint_3"]
    for k in range(20):
        # Gravity held, plus a small wobble: the arm stays below the driver's overspeed trip.
        push = np.array([0.4 * np.sin(0.3 * k), -0.2, 0.1])
        tau = (gravity_torques(model, offline.state.position) + push).tolist()
        commands.publish(JointState(name=names, effort=tau))
        stamp_ns = (k + 1) * 10_000_000
        ros.spin_until(lambda ns=stamp_ns: states[-1].header.stamp.nanosec == ns, 10.0,
                       f"the state after command {k}")
        offline.command(np.array(tau), np.ones(3, dtype=bool))
        offline.run(0.01, 0.001)
    last = states[-1]
    assert last.header.stamp.sec == 0 and last.header.stamp.nanosec == 200_000_000
    np.testing.assert_array_equal(last.position, offline.state.position)
    np.testing.assert_array_equal(last.velocity, offline.state.velocity)
    np.testing.assert_allclose(last.effort, tau)
    ros.spin_until(lambda: clocks and clocks[-1].clock.nanosec == 200_000_000, 10.0, "/clock at 0.2 s")
