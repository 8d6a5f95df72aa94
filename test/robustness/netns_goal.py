"""Send one FollowJointTrajectory goal to /arm_controller (one point, in --duration s) from
inside a network namespace (run with ``ip netns exec``, next to the controller), print JSON
lines (accepted / result, stamped with time.monotonic()) and stay until SIGINT."""
import argparse
import json
import sys
import time

import rclpy
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

NAMES = [f"joint_{i}" for i in range(1, 7)]


def out(**fields):
    sys.stdout.write(json.dumps(fields) + "\n")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--positions", required=True, help="comma-separated, one per joint")
    ap.add_argument("--duration", type=float, default=4.0)
    args = ap.parse_args()
    q = [float(v) for v in args.positions.split(",")]
    rclpy.init()
    node = rclpy.create_node("netns_goal")
    client = ActionClient(node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    try:
        deadline = time.monotonic() + 60.0
        while not client.server_is_ready():
            rclpy.spin_once(node, timeout_sec=0.1)
            if time.monotonic() > deadline:
                out(ev="error", t=time.monotonic(), message="no action server in 60 s")
                return
        d = Duration(sec=int(args.duration), nanosec=int(round(args.duration % 1 * 1e9)))
        goal = FollowJointTrajectory.Goal(trajectory=JointTrajectory(
            joint_names=NAMES, points=[JointTrajectoryPoint(positions=q, time_from_start=d)]))
        future = client.send_goal_async(goal)
        rclpy.spin_until_future_complete(node, future, timeout_sec=60.0)
        handle = future.result()
        out(ev="accepted", t=time.monotonic(), accepted=bool(handle and handle.accepted))
        if not (handle and handle.accepted):
            return
        result = handle.get_result_async()
        while not result.done():
            rclpy.spin_once(node, timeout_sec=0.1)
        r = result.result().result
        out(ev="result", t=time.monotonic(), error_code=int(r.error_code), error_string=r.error_string)
        while True:
            rclpy.spin_once(node, timeout_sec=0.5)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
