"""run_node on real node processes: both executors, stop signals, errors before and after start.

Once a node runs, an exception in one of its callbacks is logged with the callback's name and the
node keeps serving; "cannot start" (exit 2) is for errors of the construction only; a SIGINT or
SIGTERM before the node runs exits 128 + the signal with one line saying so, no traceback.
"""
import os
import signal
import subprocess
import sys
import time

import pytest
from rcl_interfaces.msg import Parameter as ParameterMessage
from rcl_interfaces.msg import ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter as RosParameter
from std_msgs.msg import Int64
from std_srvs.srv import Trigger

from arm_ros.common import Parameter
from arm_ros.executor import CallbackFailures, callback_name, executor_kind

FAILING_NODE = os.path.join(os.path.dirname(__file__), os.pardir, "failing_node.py")
EXECUTORS = ("events", "single")
# From the signal to the exit of a node that runs: spin_once wakes at once on shutdown (its
# timeout is 0.1 s); measured 0.1-0.3 s on a loaded 2-core machine. The bound leaves room for load.
STOP_BOUND = 3.0    # s


def log_shows(proc, text):
    return lambda: text in proc.log()


def stop_and_time(proc, signum):
    start = time.monotonic()
    proc.popen.send_signal(signum)
    code = proc.popen.wait(timeout=20)
    return code, time.monotonic() - start


@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_running_node_stops_cleanly_and_at_once_on_sigint_and_sigterm(ros, robot_path, executor, signum):
    fk = ros.start("fk_publisher", {"robot": robot_path("puma560")}, env={"ARM_EXECUTOR": executor})
    # Answered: the node runs (its parameter services appear before its construction ends).
    ros.call(ros.node.create_client(GetParameters, "/forward_kinematics/get_parameters"),
             GetParameters.Request(names=["robot"]))
    code, elapsed = stop_and_time(fk, signum)
    print(f"\n{executor}: exit {code} {elapsed * 1e3:.0f} ms after {signal.Signals(signum).name}")
    assert code == 0, fk.log()
    assert elapsed < STOP_BOUND
    assert "Traceback" not in fk.log()


@pytest.mark.parametrize("executor", EXECUTORS)
def test_an_error_in_a_callback_is_logged_by_name_and_the_node_keeps_serving(ros, executor):
    proc = ros.start("python", args=(FAILING_NODE,), env={"ARM_EXECUTOR": executor})
    ticks = []
    ros.node.create_subscription(Int64, "/failing_node/ticks", lambda m: ticks.append(m.data), 10)
    fail = ros.node.create_client(Trigger, "/failing_node/fail")
    echo = ros.node.create_client(Trigger, "/failing_node/echo")
    ros.wait_for_service(fail)
    for _ in range(3):      # repeated failures: one log line, the node stays up
        fail.call_async(Trigger.Request())
        ros.spin_until(log_shows(proc, "callback FailingNode.fail raised ValueError: made to fail"), 20.0,
                       "the failure logged with the callback's name")
    answer = ros.call(echo, Trigger.Request())
    assert answer.success
    seen = len(ticks)
    ros.spin_until(lambda: len(ticks) >= seen + 5, 20.0, "the timer ticking after the failures")
    assert proc.alive()
    assert proc.log().count("callback FailingNode.fail raised") == 1, "throttled: one line per 5 s"
    code, _ = stop_and_time(proc, signal.SIGINT)
    assert code == 0, proc.log()


def test_a_message_info_callback_moves_the_node_to_the_default_executor(ros):
    proc = ros.start("python", {"message_info": True}, args=(FAILING_NODE,), env={"ARM_EXECUTOR": "events"})
    echo = ros.node.create_client(Trigger, "/failing_node/echo")
    seen = []

    def count():
        seen.append(int(ros.call(echo, Trigger.Request()).message.split()[-1]))
        return seen[-1] >= 10
    ros.spin_until(count, 30.0, "ten ticks read through the MessageInfo callback")
    assert "FailingNode.on_tick_seen takes a MessageInfo" in proc.log()
    assert "raised" not in proc.log(), "no message failed before the switch"


@pytest.mark.parametrize("executor", EXECUTORS)
def test_a_parameter_of_an_undefined_type_does_not_take_the_node_down(ros, robot_path, executor):
    # rclpy's parameter service raises a ValueError on ParameterValue(type=42) (issue 22): before,
    # run_node turned it into exit 2 "cannot start" and bringup stopped the whole suite.
    fk = ros.start("fk_publisher", {"robot": robot_path("puma560")}, env={"ARM_EXECUTOR": executor})
    set_parameters = ros.node.create_client(SetParameters, "/forward_kinematics/set_parameters")
    get_parameters = ros.node.create_client(GetParameters, "/forward_kinematics/get_parameters")
    ros.wait_for_service(set_parameters)
    bad = SetParameters.Request(parameters=[ParameterMessage(name="robot", value=ParameterValue(type=42))])
    set_parameters.call_async(bad)
    ros.spin_until(log_shows(fk, "raised ValueError"), 20.0, "the parameter service's error logged")
    assert fk.alive()
    assert "_set_parameters_callback raised ValueError" in fk.log()
    answer = ros.call(get_parameters, GetParameters.Request(names=["robot"]))
    assert answer.values[0].string_value == robot_path("puma560")
    code, _ = stop_and_time(fk, signal.SIGINT)
    assert code == 0, fk.log()


def test_a_service_error_of_the_node_itself_does_not_take_it_down(ros, station_robot_path):
    # issue 22: /compute_fk of the station frame with compute_jacobian raised a ValueError the
    # service did not catch, and run_node turned it into exit 2. Whether the service answers it
    # (once fixed there) or raises, the node keeps serving.
    from arm_interfaces.msg import ErrorCode
    from arm_interfaces.srv import ComputeFK
    from sensor_msgs.msg import JointState

    from arm_kinematics import RobotModel
    model = RobotModel.from_yaml(station_robot_path)
    fk = ros.start("fk_publisher", {"robot": station_robot_path})
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    state = JointState(name=model.joint_names, position=[0.1] * model.n)
    ros.call(client, ComputeFK.Request(robot_state=state, fk_link_names=["tool"]))
    future = client.call_async(ComputeFK.Request(robot_state=state, fk_link_names=["station"],
                                                 compute_jacobian=True))
    ros.spin_until(lambda: future.done() or "raised" in fk.log(), 20.0, "an answer or a logged error")
    if not future.done():
        assert "callback ForwardKinematics." in fk.log() and "the node keeps running" in fk.log()
    answer = ros.call(client, ComputeFK.Request(robot_state=state, fk_link_names=["tool"]))
    assert answer.error_code.val == ErrorCode.SUCCESS and fk.alive()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_start_up_exits_non_zero_with_one_line(ros, signum):
    # The node waits in its construction for a URDF nobody publishes.
    fk = ros.start("fk_publisher", {"robot_description_topic": "/nobody_publishes_this"})
    ros.spin_until(log_shows(fk, "waiting for the robot's URDF"), 30.0, "fk_publisher waiting for its URDF")
    fk.popen.send_signal(signum)
    code = fk.popen.wait(timeout=20)
    name = signal.Signals(signum).name
    assert code == 128 + signum, fk.log()
    assert f"[ForwardKinematics] stopped by {name} during start-up: the node did not run" in fk.log()
    assert "Traceback" not in fk.log() and "cannot start" not in fk.log()


def test_an_unknown_executor_cannot_start(ros, robot_path):
    fk = ros.start("fk_publisher", {"robot": robot_path("puma560")}, env={"ARM_EXECUTOR": "threads"})
    assert fk.popen.wait(timeout=60) == 2
    assert "cannot start: ARM_EXECUTOR='threads': must be one of events, single" in fk.log()


def test_executor_kind_defaults_to_events():
    assert executor_kind({}) == "events" and executor_kind({"ARM_EXECUTOR": " Single "}) == "single"


def test_a_failure_names_its_callback_and_is_throttled():
    lines = []

    class Logger:
        def error(self, text):
            lines.append(text)

    now = [0.0]
    failures = CallbackFailures(Logger(), clock=lambda: now[0])
    for t in (0.0, 1.0, 2.0, 6.0):
        now[0] = t
        try:
            raise ValueError("bad field")
        except ValueError as e:     # its traceback starts here: this test is the "callback"
            assert callback_name(e)[0] == "test_a_failure_names_its_callback_and_is_throttled"
            failures.log(e)
    assert len(lines) == 2 and "throttled raised ValueError: bad field (at " in lines[0]
    assert "2 more failures since the last report" in lines[1]


def test_help_shows_an_empty_array_default_as_a_user_types_it():
    p = Parameter("disturbance_torque", RosParameter.Type.DOUBLE_ARRAY, "Torque added to each joint")
    assert p.help_text().startswith("  disturbance_torque (default [])")


def test_help_into_a_closed_pipe_exits_quietly():
    # `sim_driver --help | head -1`: the reader is gone before the help is written.
    proc = subprocess.Popen([os.path.join(os.path.dirname(sys.executable), "sim_driver"), "--help"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0 and b"Traceback" not in err, err.decode()
