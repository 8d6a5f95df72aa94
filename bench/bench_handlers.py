"""In-process cost of each service handler: the node's own work per call, no DDS.

`python -m bench handlers`; ARM_BENCH_CALLS sets the calls per figure (default 3000).

Builds fk_publisher's, ik_server's and dynamics_server's node objects in this process (PUMA 560)
and calls their service callbacks directly with a ready request and a fresh response, as the
executor does after taking a request: what is timed is conversion, validation, the pure
function and the response filling. Beside each figure the pure function alone (the floor the
handler cannot go under), so the handler's own overhead reads as the difference.
"""
import os
import time

import numpy as np

CALLS = int(os.environ.get("ARM_BENCH_CALLS", "3000"))


def per_call_us(function, calls=CALLS):
    """Median over 5 rounds of the mean time of `calls` calls, µs (median: robust to a busy core)."""
    rounds = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls // 5):
            function()
        rounds.append((time.perf_counter() - start) / (calls // 5))
    return float(np.median(rounds)) * 1e6


def run():
    import rclpy
    from arm_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState

    from arm_dynamics import inverse_dynamics
    from arm_dynamics.nodes.dynamics_server import Dynamics
    from arm_kinematics.ik import solve_ik
    from arm_kinematics.nodes.fk_publisher import ForwardKinematics
    from arm_kinematics.nodes.ik_server import InverseKinematics
    from arm_ros.conversions import pose_from_transform

    rclpy.init(args=["--ros-args", "-p", "robot:=config/robots/puma560.yaml"])
    try:
        fk, ik, dyn = ForwardKinematics(), InverseKinematics(), Dynamics()
        model = fk.model
        q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
        state = JointState(name=list(model.joint_names), position=q.tolist())

        fk_request, fk_response = ComputeFK.Request(robot_state=state), ComputeFK.Response()
        fk_us = per_call_us(lambda: fk.on_compute_fk(fk_request, fk_response))
        fk_pure = per_call_us(lambda: model.fk(q))
        print(f"/compute_fk handler (tool, base frame): {fk_us:.1f} us per call; model.fk alone "
              f"{fk_pure:.1f} us")

        T = model.fk(q)
        ik_request = ComputeIK.Request(target=PoseStamped(pose=pose_from_transform(T)), seed=state)
        ik_response = ComputeIK.Response()
        ik_us = per_call_us(lambda: ik.on_compute_ik(ik_request, ik_response))
        ik_pure = per_call_us(lambda: solve_ik(model, T, seed=q))
        print(f"/compute_ik handler (closed form, seeded): {ik_us:.1f} us per call; solve_ik alone "
              f"{ik_pure:.1f} us")

        qd, qdd = np.full(6, 0.3), np.full(6, -0.2)
        dyn_request = ComputeDynamics.Request(position=q.tolist(), velocity=qd.tolist(),
                                              acceleration=qdd.tolist())
        dyn_response = ComputeDynamics.Response()
        dyn_us = per_call_us(lambda: dyn.on_compute_dynamics(dyn_request, dyn_response))
        dyn_pure = per_call_us(lambda: inverse_dynamics(model, q, qd, qdd))
        print(f"/compute_dynamics handler (inverse, newton_euler): {dyn_us:.1f} us per call; "
              f"inverse_dynamics alone {dyn_pure:.1f} us")
        # fk_publisher's /joint_states callback: /tool_pose, /tool_twist, /link_poses, /tf (no
        # subscriber, so publishing is only the serialisation): above the publish period, the
        # keep-last-10 subscription drops states and /tf carries fewer messages (issue 20)
        moving = JointState(name=list(model.joint_names), position=q.tolist(), velocity=[0.1] * model.n)
        js_us = per_call_us(lambda: fk.on_joint_state(moving, q, np.full(model.n, 0.1)), CALLS // 3)
        print(f"fk_publisher /joint_states callback (4 topics, {model.n} tf transforms): {js_us:.1f} us "
              f"per state, {1e6 / js_us:.0f} states/s on one core")
        for node in (fk, ik, dyn):
            node.destroy_node()
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    run()
