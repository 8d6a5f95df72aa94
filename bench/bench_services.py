"""Round-trip latency of the real services: node processes on DDS, an rclpy client here.

Starts ik_server, dynamics_server, trajectory_server and fk_publisher (PUMA 560) on an isolated
localhost domain and times N sequential calls of each (p50 / p99 / mean). Beside each, in the
same run: a bare server of the same type (bench/bare_servers.py: same executor, no work, the
default response) for /compute_fk, /compute_ik, /compute_dynamics; for /plan_trajectory the
pure planner (plan_request) called in this process on the same requests. Figures only: the
ratios are printed beside what issue 19 asks, nothing passes or fails on time.
"""
import collections
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "test"))

CALLS = int(os.environ.get("ARM_BENCH_CALLS", "300"))
CHUNKS = 10             # a service and its bare reference are timed in turn, CALLS / CHUNKS each


def percentiles(samples_s):
    a = np.array(samples_s) * 1e3
    return f"p50 {np.percentile(a, 50):.3f} ms, p99 {np.percentile(a, 99):.3f} ms, mean {a.mean():.3f} ms"


def time_calls(graph, client, make_request, check, calls=range(CALLS)):
    """Round trips of sequential calls (request numbers `calls`): call_async, then spin this
    client until the answer.

    The harness's graph.call (re-sends, process checks) makes the first call; the timed ones
    spin the executor directly, as a lean client would.
    """
    graph.call(client, make_request(0))          # discovery and first-call caches
    round_trips, inside = [], []
    spin_once = graph.executor.spin_once
    for k in calls:
        request = make_request(k)
        start = time.perf_counter()
        future = client.call_async(request)
        deadline = start + 10.0
        while not future.done() and time.perf_counter() < deadline:
            spin_once(timeout_sec=0.05)
        round_trips.append(time.perf_counter() - start)
        if not future.done():
            raise RuntimeError(f"{client.srv_name}: no answer within 10 s")
        inside.append(check(future.result()))
    return round_trips, inside


def plan_profile(responses, response_type):
    """Where a /plan_trajectory round trip goes besides planning, in this process on the same answers:
    building the points (server), CDR serialisation (server) and deserialisation (the client)."""
    from rclpy.serialization import deserialize_message, serialize_message

    from arm_control.nodes.trajectory_server import joint_trajectory_points
    build, pack, unpack, points = [], [], [], []
    for response in responses:
        pts = response.trajectory.points
        times = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in pts])
        P, V, A = (np.array([getattr(p, f) for p in pts])
                   for f in ("positions", "velocities", "accelerations"))
        start = time.perf_counter()
        joint_trajectory_points(times, P, V, A)
        build.append(time.perf_counter() - start)
        start = time.perf_counter()
        data = serialize_message(response)
        pack.append(time.perf_counter() - start)
        start = time.perf_counter()
        deserialize_message(data, response_type)
        unpack.append(time.perf_counter() - start)
        points.append(len(pts))
    return (f"plan_trajectory_profile: {np.mean(points):.0f} points; build points "
            f"{np.mean(build) * 1e3:.2f} ms, serialise {np.mean(pack) * 1e3:.2f} ms (server), "
            f"deserialise {np.mean(unpack) * 1e3:.2f} ms (client), in this process on the same answers")


def ratio(name, round_trips, reference_s, reference, asked):
    value = np.percentile(round_trips, 50) / np.percentile(reference_s, 50)
    return f"{name}: p50 {value:.2f} x {reference} (issue 19 asks <= {asked:g} x)"


def pure_planning_times(model, requests):
    """The planner alone, in this process, on the requests /plan_trajectory got (seconds each)."""
    from arm_control.trajectory.limits import JointLimits
    from arm_control.trajectory.planner import TrajectoryRequest, plan_request
    from arm_control.trajectory.records import JointState
    limits, times = JointLimits.from_model(model), []
    for r in requests:
        start = time.perf_counter()
        plan_request(TrajectoryRequest("ruckig", JointState(np.array(r.start_state.position), None),
                                       np.array([r.joint_waypoints[0].positions]), limits, duration=0.0,
                                       velocity_scaling=1.0, acceleration_scaling=1.0, sample_period=0.01,
                                       model=model))
        times.append(time.perf_counter() - start)
    return times


def run():
    from arm_interfaces.msg import ErrorCode
    from arm_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK, PlanTrajectory
    from geometry_msgs.msg import PoseStamped
    from ros_harness import RosGraph, pick_domain_id
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectoryPoint

    from arm_kinematics import RobotModel
    from arm_ros.conversions import pose_from_transform
    from arm_ros.executor import executor_kind

    robot = str(pathlib.Path(__file__).resolve().parent.parent / "config" / "robots" / "puma560.yaml")
    model = RobotModel.from_yaml(robot)
    rng = np.random.default_rng(0)
    Q = rng.uniform(model.lower, model.upper, (CALLS, model.n))
    load = " / ".join(f"{x:.2f}" for x in os.getloadavg())
    with tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(pick_domain_id(), logs, executor="events")
        try:
            for exe in ("ik_server", "dynamics_server", "trajectory_server", "fk_publisher"):
                graph.start(exe, {"robot": robot})
            graph.start("python", args=["-m", "bench.bare_servers"])
            print(f"robot: {model.name}; {CALLS} sequential calls per service; servers on the "
                  f"{executor_kind()} executor, client on the events executor; load {load} before")

            def ok(response, field):
                assert response.error_code.val == ErrorCode.SUCCESS, response.error_code.message
                return getattr(response, field)

            def compare(name, kind, make_request, timing_field=None):
                """timing_field: the response's own compute time, if it reports one."""
                real, inside, bare = [], [], []
                clients = (graph.node.create_client(kind, f"/{name}"),
                           graph.node.create_client(kind, f"/bare/{name}"))
                for chunk in range(CHUNKS):     # in turn: the machine's load changes within seconds
                    calls = range(chunk, CALLS, CHUNKS)
                    r, i = time_calls(graph, clients[0], make_request,
                                      lambda r: ok(r, timing_field or "error_code"), calls)
                    real, inside = real + r, inside + i
                    bare += time_calls(graph, clients[1], make_request, lambda r: 0.0, calls)[0]
                own = f" (server's own {np.mean(inside) * 1e6:.0f} us)" if timing_field else ""
                print(f"{name}: {percentiles(real)}{own} | bare server: {percentiles(bare)}")
                print("  " + ratio(name, real, bare, "the bare server", 1.25))

            def fk_request(k):
                state = JointState(name=model.joint_names, position=Q[k].tolist())
                return ComputeFK.Request(robot_state=state)
            compare("compute_fk", ComputeFK, fk_request)

            def ik_request(k):
                r = ComputeIK.Request(target=PoseStamped(pose=pose_from_transform(model.fk(Q[k]))))
                mid = 0.5 * (model.lower + model.upper)
                r.seed = JointState(name=model.joint_names, position=mid.tolist())
                return r
            compare("compute_ik", ComputeIK, ik_request, "solve_time")

            def dyn_request(k):
                return ComputeDynamics.Request(position=Q[k].tolist(), velocity=Q[k].tolist(),
                                               acceleration=Q[k].tolist())
            compare("compute_dynamics", ComputeDynamics, dyn_request, "compute_time")

            answers = collections.deque(maxlen=50)      # a growing list would make the GC slow the loop

            def planned(response):
                answers.append(response)
                return ok(response, "planning_time")
            plan_client = graph.node.create_client(PlanTrajectory, "/plan_trajectory")
            # The same plans twice: as trajectory.points (the standard message) and as the flat
            # `samples` array (flat_samples), which a Python client deserialises as one block.
            for flat, name in ((False, "plan_trajectory"), (True, "plan_trajectory_flat_samples")):
                def plan_request(k, flat=flat):
                    waypoint = JointTrajectoryPoint(positions=Q[k].tolist())
                    r = PlanTrajectory.Request(joint_waypoints=[waypoint], flat_samples=flat)
                    r.start_state = JointState(name=model.joint_names, position=Q[k - 1].tolist())
                    return r
                rt, inside = time_calls(graph, plan_client, plan_request, planned)
                pure = pure_planning_times(model, [plan_request(k) for k in range(CALLS)])
                print(f"{name}: {percentiles(rt)} (server's planning_time {np.mean(inside) * 1e3:.2f} ms, "
                      f"ruckig, 1 waypoint, 0.01 s samples) | pure planner in-process: {percentiles(pure)}")
                print("  " + ratio(name, rt, pure, "the pure planner", 1.5))
                if not flat:
                    print(plan_profile(list(answers), PlanTrajectory.Response))
        finally:
            graph.close()
    print("load after: " + " / ".join(f"{x:.2f}" for x in os.getloadavg()))
