"""sim_driver: the simulated joint driver (node name ``sim_driver``).

Subscribes ``/joint_commands`` (sensor_msgs/JointState: the field of the command interface is
read by joint name; a subset of joints may be commanded), publishes ``/joint_states``
(reliable; effort = the applied effort in the effort interface) and ``/ft_sensor/wrench`` (zero:
there is no contact model yet), serves ``~/reset`` (std_srvs/Trigger: joints back to their
initial positions; time goes on).

Time: ``realtime`` steps the physics in fixed steps of 1/physics_rate against the wall clock
(stamps from the node clock, so use_sim_time works); ``lockstep`` owns time: it publishes
``/clock`` and advances by one ``lockstep_period`` per /joint_commands message, then publishes
/joint_states stamped with the simulated time — a controller and the simulation then run in
step, deterministically, however slow the machine. A bad command is rejected whole with a
throttled warning; the joints keep their previous command.
"""
import time

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState as JointStateMsg
from std_srvs.srv import Trigger

from arm_control.simulation import (
    COMMAND_INTERFACES,
    CommandError,
    DynamicJointSimulator,
    KinematicJointSimulator,
)
from arm_kinematics.nodes.ros_common import (
    RELIABLE,
    ROBOT_PARAMETERS,
    JointStateError,
    Parameter,
    declare_parameters,
    declare_robot,
    positions_from_joint_state,
    run_node,
)

PARAMETERS = ROBOT_PARAMETERS + (
    Parameter("publish_rate", 100.0, "Rate of /joint_states (realtime mode)", "Hz", 1.0, 2000.0),
    Parameter("physics_rate", 1000.0, "Rate of the fixed simulation step", "Hz", 1.0, 20000.0),
    Parameter("command_interface", "position", "Field of /joint_commands that drives the joints",
              choices=COMMAND_INTERFACES),
    Parameter("time_mode", "realtime", "realtime: steps follow the wall clock; lockstep: one "
              "lockstep_period per /joint_commands message, /clock published",
              choices=("realtime", "lockstep")),
    Parameter("lockstep_period", 0.0, "Simulated time per command in lockstep; 0 = 1/publish_rate",
              "s", 0.0, 10.0),
    Parameter("command_timeout", 0.0, "Hold (position/velocity) or brake (effort) when no command "
              "arrives for this long; 0 = never", "s", 0.0, 3600.0),
    Parameter("initial_positions", [float("nan")], "Initial joint positions in the model's joint "
              "order; [nan] = zero or mid-range", "rad | m"),
)
MAX_CATCH_UP_STEPS = 20   # a stalled process skips time rather than run a burst of steps


def default_initial_positions(model):
    """Zero where zero is within the limits, else the middle of the range."""
    mid = 0.5 * (model.lower + model.upper)
    return np.where((model.lower <= 0.0) & (model.upper >= 0.0), 0.0, mid)


class SimDriver(Node):
    def __init__(self):
        super().__init__("sim_driver")
        self.model = declare_robot(self)
        p = declare_parameters(self, PARAMETERS)
        self.publish_rate, self.physics_rate, interface = p.publish_rate, p.physics_rate, p.command_interface
        self.time_mode, self.command_timeout, initial = p.time_mode, p.command_timeout, p.initial_positions
        self.lockstep_period = p.lockstep_period or 1.0 / self.publish_rate
        q0 = default_initial_positions(self.model) if np.isnan(initial).all() else np.array(initial)
        simulator = DynamicJointSimulator if interface == "effort" else KinematicJointSimulator
        self.sim = simulator(self.model, q0, interface)
        self.dt = 1.0 / self.physics_rate

        self.state_pub = self.create_publisher(JointStateMsg, "/joint_states", RELIABLE)
        self.wrench_pub = self.create_publisher(WrenchStamped, "/ft_sensor/wrench", RELIABLE)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if self.time_mode == "lockstep" else None
        self.create_subscription(JointStateMsg, "/joint_commands", self.on_command, RELIABLE)
        self.create_service(Trigger, "~/reset", self.on_reset)
        self.last_command_time = None
        if self.time_mode == "realtime":
            self.start = None      # set on the first tick: start-up is not simulated time
            self.steps_done = 0
            self.create_timer(self.dt, self.on_physics_tick)
            self.create_timer(1.0 / self.publish_rate, self.publish_state)
        else:
            # Time stands still between commands; repeat the state so late subscribers see it.
            self.create_timer(0.5, self.publish_state)
        self.get_logger().info(
            f"{self.model.name}: {self.model.n} joints, {interface} commands, {self.time_mode} time, "
            f"physics {self.physics_rate:g} Hz" + (f", {self.lockstep_period:g} s per command"
                                                   if self.time_mode == "lockstep" else
                                                   f", /joint_states {self.publish_rate:g} Hz"))

    def on_command(self, msg):
        field = self.sim.command_interface
        try:
            values = positions_from_joint_state(self.model, msg, field, require_all=False)
            mask = ~np.isnan(values)
            if not mask.any():
                raise JointStateError(f"no {field} values")
            self.sim.command(np.nan_to_num(values), mask)
        except (JointStateError, CommandError) as e:
            self.get_logger().warn(f"rejected /joint_commands: {e}", throttle_duration_sec=1.0)
            return
        self.last_command_time = time.monotonic()
        if self.time_mode == "lockstep":
            self.sim.run(self.lockstep_period, self.dt)
            self.publish_state()

    def on_physics_tick(self):
        now = time.monotonic()
        if self.start is None:
            self.start = now
        if (self.command_timeout > 0.0 and self.last_command_time is not None
                and now - self.last_command_time > self.command_timeout):
            self.sim.stop()
            self.last_command_time = None
        due = int((now - self.start) / self.dt) - self.steps_done
        if due > MAX_CATCH_UP_STEPS:
            self.get_logger().warn(f"simulation fell {due} steps behind the wall clock; skipping "
                                   f"{due - MAX_CATCH_UP_STEPS}", throttle_duration_sec=5.0)
            self.steps_done += due - MAX_CATCH_UP_STEPS
            due = MAX_CATCH_UP_STEPS
        for _ in range(due):
            self.sim.step(self.dt)
        self.steps_done += due

    def stamp(self):
        if self.time_mode == "lockstep":
            return Time(nanoseconds=int(round(self.sim.time * 1e9))).to_msg()
        return self.get_clock().now().to_msg()

    def publish_state(self):
        stamp = self.stamp()
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=stamp))
        state = self.sim.state
        msg = JointStateMsg(name=list(self.model.joint_names), position=state.position.tolist(),
                            velocity=state.velocity.tolist())
        if self.sim.command_interface == "effort":
            msg.effort = state.effort.tolist()
        msg.header.stamp = stamp
        self.state_pub.publish(msg)
        wrench = WrenchStamped()
        wrench.header.stamp = stamp
        wrench.header.frame_id = self.model.tool_frame
        self.wrench_pub.publish(wrench)

    def on_reset(self, request, response):
        self.sim.reset()
        self.last_command_time = None
        response.success = True
        response.message = "joints reset to their initial positions"
        return response


def main(args=None):
    run_node(SimDriver, args, PARAMETERS)


if __name__ == "__main__":
    main()
