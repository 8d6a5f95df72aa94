"""The closed-loop test rig: sim_driver (effort interface, lockstep) + arm_controller as real
processes, and, in the test process, the measurements and an action client written as MoveIt's
simple controller manager drives a FollowJointTrajectory controller (send the goal, wait for the
result, cancel on request; no tolerances unless given).

Lockstep: the driver advances LOCKSTEP s of simulated time per command and the controller
answers every state, so a run is the same on a slow, loaded machine as on a fast one. Measured
figures are computed from /joint_states, independently of what the controller reports.
"""
import numpy as np
from builtin_interfaces.msg import Duration
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.trajectory_action import FollowJointTrajectory

PUMA = str(ROBOTS / "puma560.yaml")
LOCKSTEP = 0.002                      # s of simulated time per control cycle (500 Hz)
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]  # rad, a PUMA pose away from singularities
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)   # keep what arrives while busy
# The nodes' ~/status writers keep one message (latched); a reader of depth 1 loses one replaced
# before it was taken (a refusal, then "running" at the next state): a test keeps them all.
STATUS_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)


def duration(t):
    return Duration(sec=int(t // 1), nanosec=int(round((t % 1) * 1e9)))


def trajectory_message(names, samples, start_time=0.0, every=1):
    """JointTrajectory of planner samples (positions, velocities, accelerations), as MoveIt sends."""
    msg = JointTrajectory(joint_names=list(names))
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(start_time // 1), int(round((start_time % 1) * 1e9))
    index = list(range(0, len(samples.times), every))
    if index[-1] != len(samples.times) - 1:
        index.append(len(samples.times) - 1)
    for k in index:
        msg.points.append(JointTrajectoryPoint(
            positions=samples.positions[k].tolist(), velocities=samples.velocities[k].tolist(),
            accelerations=samples.accelerations[k].tolist(), time_from_start=duration(samples.times[k])))
    return msg


class Rig:
    def __init__(self, ros, controller=None, driver=None, robot=PUMA, initial=Q0):
        self.ros = ros
        params = {"robot": robot, "command_interface": "effort", "time_mode": "lockstep",
                  "lockstep_period": LOCKSTEP, "physics_rate": 1000.0, "initial_positions": list(initial)}
        self.driver_params = dict(params, **(driver or {}))
        self.driver = ros.start("sim_driver", self.driver_params)
        self.controller = ros.start("arm_controller", dict({"robot": robot, "command_interface": "effort"},
                                                            **(controller or {})))
        self.states = []              # (t, q, qd, effort)
        ros.node.create_subscription(JointState, "/joint_states", self.on_state, DEEP)
        self.action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
        ros.spin_until(lambda: len(self.states) > 20, 60.0, "the loop to run (20 lockstep cycles)")
        ros.spin_until(self.action.server_is_ready, 30.0, "the follow_joint_trajectory action server")

    def on_state(self, msg):
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.states.append((t, np.array(msg.position), np.array(msg.velocity), np.array(msg.effort)))

    @property
    def now(self):
        return self.states[-1][0]

    def wait_until(self, t, what="simulated time"):
        self.ros.spin_until(lambda: self.now >= t - 1e-9, 120.0, f"{what} {t:.3f} s")

    def wait_for_state(self, condition, after=0, what="a state"):
        """Index of the first state from index `after` on for which condition(t, q, qd, effort)
        holds, spinning until one arrives. The test's view of /joint_states can lag the lockstep
        loop by a second of simulated time under load, so what a service call did is found in
        the states themselves, not at `now` when the call returned."""
        cursor = [after]

        def seen():
            while cursor[0] < len(self.states):
                if condition(*self.states[cursor[0]]):
                    return True
                cursor[0] += 1
            return False
        self.ros.spin_until(seen, 120.0, what)
        return cursor[0]

    def between(self, t0, t1):
        return [s for s in self.states if t0 - 1e-9 <= s[0] <= t1 + 1e-9]

    # ---- the action, as MoveIt's simple controller manager uses it ------------------------
    def send(self, trajectory, path_tolerance=(), goal_tolerance=(), goal_time_tolerance=0.0):
        goal = FollowJointTrajectory.Goal(trajectory=trajectory, path_tolerance=list(path_tolerance),
                                          goal_tolerance=list(goal_tolerance),
                                          goal_time_tolerance=duration(goal_time_tolerance))
        future = self.action.send_goal_async(goal)
        self.ros.spin_until(future.done, 30.0, "the goal to be accepted")
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle, timeout=120.0):
        future = handle.get_result_async()
        self.ros.spin_until(future.done, timeout, "the action result")
        return future.result().result

    def cancel(self, handle):
        future = handle.cancel_goal_async()
        self.ros.spin_until(future.done, 30.0, "the cancel response")
        return future.result()

    def trigger(self, service):
        return self.ros.call(self.ros.node.create_client(Trigger, service), Trigger.Request())


def tracking_errors(rig, samples, start):
    """Measured q minus the planned trajectory at every state stamp of the move (the samples
    are at the lockstep period, aligned with the cycles)."""
    # The result can arrive before this process has read the move's last states (its view of
    # /joint_states lags the lockstep loop under load): read up to the end of the move first.
    rig.wait_until(start + samples.duration, "the states of the whole move")
    errors = []
    for t, q, _, _ in rig.between(start, start + samples.duration):
        k = int(round((t - start) / LOCKSTEP))
        errors.append(q - samples.positions[min(k, len(samples.times) - 1)])
    return np.array(errors)


def set_parameters(rig, node, values):
    """Set parameters of a running node; [(successful, reason)] per parameter."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    request = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg()
                                                for k, v in values.items()])
    response = rig.ros.call(rig.ros.node.create_client(SetParameters, f"/{node}/set_parameters"), request)
    return [(r.successful, r.reason) for r in response.results]


def set_mode(rig, mode, force_selection=(), constraint_frame=""):
    from arm_interfaces.srv import SetControlMode

    request = SetControlMode.Request(mode=mode, force_selection=list(force_selection),
                                     constraint_frame=constraint_frame)
    return rig.ros.call(rig.ros.node.create_client(SetControlMode, "/arm_controller/set_mode"), request)


def frictionless_puma(tmp_path):
    """The PUMA 560 file without Coulomb friction (its stiction, ~20 N at the tool, would swamp
    the 10 N of the force tests): the same arm otherwise, for the driver and the controller."""
    import re
    text = re.sub(r"coulomb_friction: [0-9.eE+-]+", "coulomb_friction: 0.0", open(PUMA).read())
    path = tmp_path / "puma560_frictionless.yaml"
    path.write_text(text)
    return str(path)
