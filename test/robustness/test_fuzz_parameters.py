"""Parameter sets and parallel callers against the four service nodes and robot_markers running
at once (issue 22): hostile SetParameters calls are refused with a reason and change nothing, valid ones
act and read back; several clients per service calling at the same time all get their right
answer. Counts and outcomes go to docs/robustness.md."""
import math
import time

import numpy as np
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK, PlanTrajectory
from fuzz_driver import hammer
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from rcl_interfaces.msg import ParameterValue
from service_probes import Tally, get_parameters, set_parameters, value_of
from test_fuzz_dynamics_planning import dynamics_makers, planning_makers
from test_fuzz_kinematics import fk_makers, ik_makers

from arm_control.nodes import trajectory_server
from arm_dynamics.nodes import dynamics_server
from arm_kinematics import RobotModel
from arm_kinematics.nodes import fk_publisher, ik_server, robot_markers
from arm_ros.common import ROBOT_PARAMETERS

PARAMETER_EXAMPLES, HAMMER_ROUNDS, CLIENTS_PER_SERVICE = 400, 25, 3
# node name -> (executable, its parameter table, its service and type)
NODES = {"forward_kinematics": ("fk_publisher", fk_publisher.PARAMETERS, "/compute_fk", ComputeFK),
         "inverse_kinematics": ("ik_server", ik_server.PARAMETERS, "/compute_ik", ComputeIK),
         "dynamics": ("dynamics_server", dynamics_server.PARAMETERS, "/compute_dynamics", ComputeDynamics),
         "trajectory_planner": ("trajectory_server", trajectory_server.PARAMETERS, "/plan_trajectory",
                                PlanTrajectory),
         "robot_markers": ("robot_markers", robot_markers.PARAMETERS, None, None)}
KINDS = ("bool", "integer", "double", "string", "bool_array", "integer_array", "double_array",
         "string_array", "byte_array", "not_set")


@pytest.fixture
def suite(ros, robot_path):
    """The four service nodes and robot_markers on the PUMA 560, and the model."""
    path = robot_path("puma560")
    processes = {name: ros.start(exe, {"robot": path}) for name, (exe, _, _, _) in NODES.items()}
    return RobotModel.from_yaml(path), processes


def kind_of(value):
    return {bool: "bool", int: "integer", float: "double", str: "string"}[type(value)]


def sample_of(kind):
    return {"bool": True, "integer": 7, "double": 0.5, "string": "x", "bool_array": [True],
            "integer_array": [1, 2], "double_array": [math.nan], "string_array": ["a"],
            "byte_array": [b"\x01"], "not_set": None}[kind]


def hostile_value(data, row):
    """(input class, ParameterValue) that must be refused for `row`."""
    kind = kind_of(row.default)
    classes = ["wrong type", "undeclared name"]
    if row.read_only:
        classes.append("read-only")
    if not row.read_only and (row.minimum is not None or row.maximum is not None):
        classes.append("out of range")
    if not row.read_only and kind == "double":
        classes.append("NaN / inf")
    chosen = data.draw(st.sampled_from(classes))
    if chosen == "wrong type":
        other = data.draw(st.sampled_from([k for k in KINDS if k != kind]))
        return chosen, value_of(other, sample_of(other))
    if chosen in ("read-only", "undeclared name"):
        return chosen, value_of(kind, row.default)
    if chosen == "NaN / inf":
        return chosen, value_of("double", data.draw(st.sampled_from((math.nan, math.inf, -math.inf))))
    below = row.minimum is not None and (row.maximum is None or data.draw(st.booleans()))
    if kind == "integer":
        value = row.minimum - data.draw(st.integers(1, 2**40)) if below else row.maximum + data.draw(
            st.integers(1, 2**40))
    else:
        value = (row.minimum - data.draw(st.floats(1e-3, 1e300)) if below
                 else row.maximum * (1 + data.draw(st.floats(1e-3, 1e10))))
    return chosen, value_of(kind, value)


def valid_value(data, name, row, current):
    """A value the node must accept, given the `current` values (default_timeout <= max_timeout)."""
    kind = kind_of(row.default)
    if kind == "bool":
        return value_of("bool", data.draw(st.booleans()))
    low, high = row.minimum, row.maximum
    if name == "default_timeout":
        high = current["max_timeout"]
    if name == "max_timeout":
        low = current["default_timeout"]
    if kind == "integer":
        return value_of("integer", data.draw(st.integers(int(low), int(high))))
    return value_of("double", data.draw(st.floats(low, high)))


def test_parameter_sets_are_refused_or_act_and_change_nothing_else(ros, suite):
    model, processes = suite
    tally = Tally("fuzz-parameters", "SetParameters on the service nodes, test_fuzz_parameters.py")
    snapshot = {node: get_parameters(ros, node, [p.name for p in table])
                for node, (_, table, _, _) in NODES.items()}

    @settings(derandomize=True, database=None, max_examples=PARAMETER_EXAMPLES, deadline=None,
              phases=(Phase.explicit, Phase.generate, Phase.shrink), suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one(data):
        node = data.draw(st.sampled_from(sorted(NODES)))
        table = NODES[node][1]
        own = [p for p in table if p not in ROBOT_PARAMETERS]   # the node's own, more often than the robot's
        row = data.draw(st.sampled_from(own if own and data.draw(st.integers(0, 3)) else table))
        valid = not row.read_only and data.draw(st.booleans())
        if valid:
            input_class, value = "valid value, in range", valid_value(data, row.name, row, snapshot[node])
        else:
            input_class, value = hostile_value(data, row)
        name = row.name if input_class != "undeclared name" else row.name + "_typo"
        start = time.monotonic()
        result, = set_parameters(ros, node, {name: value})
        after = get_parameters(ros, node, [p.name for p in table])
        elapsed = time.monotonic() - start
        expected = "accepted, read back" if valid else "refused with a reason, nothing changed"
        read_back = valid and after[row.name] == _python(value)
        observed = ("accepted" if result.successful else "refused") + (", read back" if read_back else "")
        tally.record(f"/{node}/set_parameters", input_class, expected, observed, elapsed)
        if valid:
            assert result.successful, f"{node} {row.name}: {result.reason}"
            assert after[row.name] == _python(value)
            # back to the start, so that every example meets the same node (hypothesis replays)
            original = value_of(kind_of(row.default), snapshot[node][row.name])
            assert set_parameters(ros, node, {row.name: original})[0].successful
            assert get_parameters(ros, node, [p.name for p in table]) == snapshot[node]
        else:
            assert not result.successful and result.reason, f"{node} {name} {input_class}: accepted"
            assert after == snapshot[node], f"{node} {name} {input_class}: parameters changed"

    one()
    for node, proc in processes.items():
        assert proc.alive(), f"{node} died"
    _probe_every_service(ros, model)
    tally.write()
    assert tally.total >= PARAMETER_EXAMPLES


def _python(value):
    from service_probes import python_value
    return python_value(value)


def _probe_every_service(ros, model):
    """A valid request to each service, answered right (the pure functions' values)."""
    from sensor_msgs.msg import JointState

    from arm_dynamics import inverse_dynamics
    q = np.array([0.3, -0.6, 0.2, 0.9, -0.4, 1.0])
    state = JointState(name=model.joint_names, position=q.tolist())
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    r = ros.call(client, ComputeFK.Request(robot_state=state))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    from arm_ros.conversions import pose_from_transform, transform_from_pose
    np.testing.assert_allclose(transform_from_pose(r.pose_stamped[0].pose), model.fk(q), atol=1e-12)
    client = ros.node.create_client(ComputeIK, "/compute_ik")
    request = ComputeIK.Request(seed=state)
    request.target.pose = pose_from_transform(model.fk(q))
    r = ros.call(client, request)
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(r.solution.position, q, atol=1e-9)
    client = ros.node.create_client(ComputeDynamics, "/compute_dynamics")
    r = ros.call(client, ComputeDynamics.Request(position=q.tolist(), velocity=[0.1] * 6))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(r.effort, inverse_dynamics(model, q, np.full(6, 0.1), np.zeros(6)), atol=1e-12)
    client = ros.node.create_client(PlanTrajectory, "/plan_trajectory")
    from trajectory_msgs.msg import JointTrajectoryPoint
    r = ros.call(client, PlanTrajectory.Request(start_state=state, joint_waypoints=[
        JointTrajectoryPoint(positions=(q * 0.5).tolist())], sample_period=0.05))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(r.trajectory.points[-1].positions, q * 0.5, atol=1e-9)


def test_a_parameter_value_of_an_undefined_type_leaves_every_node_serving(ros, suite):
    """Issue 22: SetParameters with ParameterValue(type=42) made rclpy raise a ValueError that
    run_node turned into "cannot start" (exit 2). Passes once run_node keeps a node running
    when a callback raises (the `runner` engineer's change to ros_common.run_node); no answer
    is required, only that every node still serves."""
    model, processes = suite
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters
    for node in NODES:
        client = ros.node.create_client(SetParameters, f"/{node}/set_parameters")
        ros.wait_for_service(client)
        row = NODES[node][1][-1]
        future = client.call_async(SetParameters.Request(parameters=[
            ParameterMsg(name=row.name, value=ParameterValue(type=42))]))
        deadline = time.monotonic() + 2.0
        while not future.done() and time.monotonic() < deadline:
            ros.executor.spin_once(timeout_sec=0.05)
    for node, proc in processes.items():
        assert proc.alive(), f"{node} died of a parameter of type 42: {proc.log_tail()}"
    _probe_every_service(ros, model)


def test_several_callers_at_once_on_every_service(ros, suite):
    model, processes = suite
    tally = Tally("fuzz-parallel", "Several clients per service at once, test_fuzz_parameters.py")
    services = [(name, [ros.node.create_client(kind, name) for _ in range(CLIENTS_PER_SERVICE)], makers)
                for name, kind, makers in (("/compute_fk", ComputeFK, fk_makers(model)),
                                           ("/compute_ik", ComputeIK, ik_makers(model)),
                                           ("/compute_dynamics", ComputeDynamics, dynamics_makers(model)),
                                           ("/plan_trajectory", PlanTrajectory, planning_makers(model)))]
    hammer(ros, tally, services, HAMMER_ROUNDS)
    for node, proc in processes.items():
        assert proc.alive(), f"{node} died"
    _probe_every_service(ros, model)
    tally.write()
    assert tally.total >= HAMMER_ROUNDS * CLIENTS_PER_SERVICE * 4
