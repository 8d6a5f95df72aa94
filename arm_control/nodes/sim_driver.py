"""sim_driver: the simulated joint driver (node name ``sim_driver``).

Subscribes ``/joint_commands`` (sensor_msgs/JointState: the field of the command interface is
read by joint name; a subset of joints may be commanded), publishes ``/joint_states``
(reliable; effort = the applied effort in the effort interface), ``/ft_sensor/wrench`` (what the
tool exerts on the contact planes, in the tool frame, optionally with seeded Gaussian noise) and
``~/status`` (diagnostic_msgs/DiagnosticStatus, transient local: running / braked / emergency
stop, with the reason and the count of skipped physics steps), serves ``~/reset`` (joints back
to their initial positions, brakes engaged; time goes on), ``~/emergency_stop`` and
``~/release`` (std_srvs/Trigger).

Time: ``realtime`` steps the physics in fixed steps of 1/physics_rate against the wall clock,
the steps due since the last tick run in one batch per /joint_states period (stamps from the
node clock, so use_sim_time works); ``lockstep`` owns time: it publishes ``/clock`` and advances
by one ``lockstep_period`` per /joint_commands message (not for a second one carrying the stamp
of the command just stepped for: a resent duplicate), then publishes /joint_states stamped with
the simulated time — a controller and the simulation then run in step, deterministically,
however slow the machine. A bad command is rejected whole with a throttled warning; the joints
keep their previous command.
"""
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState as JointStateMsg
from std_srvs.srv import Trigger

from arm_control.nodes.sim_driver_parameters import PARAMETERS, checked_disturbance, declare_driver_parameters
from arm_control.simulation import CommandError, DynamicJointSimulator, KinematicJointSimulator
from arm_kinematics.nodes.conversions import wrench_from_vector
from arm_kinematics.nodes.ros_common import (
    LATCHED,
    RELIABLE,
    RELIABLE_PUBLISHER,
    JointStateError,
    positions_from_joint_state,
    run_node,
)

MAX_CATCH_UP = 0.25        # s of simulated time one tick may catch up; beyond it time is skipped
LOCKSTEP_REPEAT = 0.5      # s without commands after which lockstep re-publishes its state
OVERSPEED = 1.5            # × the velocity limit: the drive brakes (effort interface)


class SimDriver(Node):
    def __init__(self):
        super().__init__("sim_driver")
        p = declare_driver_parameters(self)
        self.model, self.time_mode, self.command_timeout = p.model, p.time_mode, p.command_timeout
        self.publish_rate, self.lockstep_period = p.publish_rate, p.lockstep_period
        if p.command_interface == "effort":
            self.sim = DynamicJointSimulator(self.model, p.initial_positions, "effort", p.planes,
                                             p.disturbance_torque, p.disturbance_wrench_B)
        else:
            self.sim = KinematicJointSimulator(self.model, p.initial_positions, p.command_interface, p.planes)
        self.sensor = p.sensor
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.dt = 1.0 / p.physics_rate
        self.skipped_steps = 0
        self.overspeed = OVERSPEED * self.model.velocity_limits
        self.joint_names = list(self.model.joint_names)

        self.state_pub = self.create_publisher(JointStateMsg, "/joint_states", RELIABLE_PUBLISHER)
        self.wrench_pub = self.create_publisher(WrenchStamped, "/ft_sensor/wrench", RELIABLE_PUBLISHER)
        self.status_pub = self.create_publisher(DiagnosticStatus, "~/status", LATCHED)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if self.time_mode == "lockstep" else None
        self.create_subscription(JointStateMsg, "/joint_commands", self.on_command, RELIABLE)
        self.create_service(Trigger, "~/reset", self.on_reset)
        self.create_service(Trigger, "~/emergency_stop", self.on_emergency_stop)
        self.create_service(Trigger, "~/release", self.on_release)
        self.last_command_time = None
        self.stepped_stamp = None       # lockstep: the stamp of the last command stepped for
        self.status = None
        if self.sim.braked:
            self.set_status(DiagnosticStatus.WARN, "braked: start-up, holding the initial position "
                                                   "until the first command or ~/release")
        else:
            self.set_status(DiagnosticStatus.OK, "running")
        if self.time_mode == "realtime":
            self.start = None      # set on the first tick: start-up is not simulated time
            self.steps_done = 0
            self.create_timer(1.0 / self.publish_rate, self.on_tick)
        else:
            self.create_timer(LOCKSTEP_REPEAT, self.repeat_state)
        self.create_timer(1.0, self.publish_status)
        self.get_logger().info(
            f"{self.model.name}: {self.model.n} joints, {p.command_interface} commands, {self.time_mode} "
            f"time, physics {p.physics_rate:g} Hz, {len(p.planes)} contact plane(s)"
            + (f", {self.lockstep_period:g} s per command" if self.time_mode == "lockstep"
               else f", /joint_states {self.publish_rate:g} Hz"))

    def on_set_parameters(self, parameters):
        """disturbance_torque / disturbance_wrench may change at run time (effort interface)."""
        changes = {p.name: p.value for p in parameters if p.name.startswith("disturbance_")}
        if not changes:
            return SetParametersResult(successful=True)
        if self.sim.command_interface != "effort":
            return SetParametersResult(successful=False, reason="disturbances need the effort interface")
        try:
            current = self.sim.disturbance_wrench_B
            torque = checked_disturbance("disturbance_torque", changes.get(
                "disturbance_torque", self.sim.disturbance_torque), self.model.n)
            wrench = checked_disturbance("disturbance_wrench", changes.get(
                "disturbance_wrench", [] if current is None else current), 6)
        except ValueError as e:
            return SetParametersResult(successful=False, reason=str(e))
        self.sim.set_disturbances(torque, wrench)
        self.get_logger().info(f"disturbances: torque {torque}, tool wrench in {{B}} {wrench}")
        return SetParametersResult(successful=True)

    # ---- safety and status ---------------------------------------------------------------
    def set_status(self, level, message):
        """Log and publish a change of the driver's state (not repeated while it lasts)."""
        if self.status is not None and self.status.message == message:
            return
        self.status = DiagnosticStatus(level=level, name="sim_driver", message=message,
                                       hardware_id=self.model.name)
        # Two call sites: rclpy's logger refuses one call site with changing severities.
        if level == DiagnosticStatus.OK:
            self.get_logger().info(message)
        else:
            self.get_logger().warn(message)
        self.publish_status()

    def publish_status(self):
        self.status.values = [KeyValue(key="skipped_steps", value=str(self.skipped_steps)),
                              KeyValue(key="simulated_time", value=f"{self.sim.time:.6f}"),
                              KeyValue(key="braked", value=str(bool(self.sim.braked)).lower())]
        self.status_pub.publish(self.status)

    def on_emergency_stop(self, request, response):
        self.sim.emergency_stop()
        self.last_command_time = None
        self.set_status(DiagnosticStatus.ERROR, "emergency stop: braked and latched; commands are "
                                                "ignored until ~/release")
        response.success, response.message = True, "emergency stop engaged"
        return response

    def on_release(self, request, response):
        self.sim.release()
        self.set_status(DiagnosticStatus.OK, "running (released by ~/release)")
        response.success, response.message = True, "released: the joints follow their commands"
        return response

    def on_reset(self, request, response):
        self.sim.reset()
        self.last_command_time = None
        if self.sim.braked:
            self.set_status(DiagnosticStatus.WARN, "braked: reset, holding the initial position "
                                                   "until the next command or ~/release")
        response.success = True
        response.message = "joints reset to their initial positions"
        return response

    # ---- commands and time ---------------------------------------------------------------
    def on_command(self, msg):
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if self.time_mode == "lockstep" and stamp != (0, 0) and stamp == self.stepped_stamp:
            return      # a second answer to a state already stepped (the controller resent it)
        field = self.sim.command_interface
        try:
            values = positions_from_joint_state(self.model, msg, field, require_all=False)
            mask = ~np.isnan(values)
            if not mask.any():
                raise JointStateError(f"no {field} values")
            accepted = self.sim.command(np.nan_to_num(values), mask)
        except (JointStateError, CommandError) as e:
            self.get_logger().warn(f"rejected /joint_commands: {e}", throttle_duration_sec=1.0)
            return
        if not accepted:
            self.get_logger().warn("ignored /joint_commands: emergency stop latched (call ~/release)",
                                   throttle_duration_sec=2.0)
        else:
            self.last_command_time = time.monotonic()
            self.set_status(DiagnosticStatus.OK, "running")
        if self.time_mode == "lockstep":
            self.stepped_stamp = stamp
            self.sim.run(self.lockstep_period, self.dt)
            self.check_overspeed()
            self.publish_state()

    def check_overspeed(self):
        """A drive trips on overspeed: brake when a joint runs above OVERSPEED × its limit
        (e.g. the last effort of a dead controller, held until the command timeout)."""
        v = np.abs(self.sim.state.velocity)
        if self.sim.command_interface == "effort" and not self.sim.braked and np.any(v > self.overspeed):
            j = int(np.argmax(v / self.overspeed))
            self.sim.stop()
            self.last_command_time = None
            self.set_status(DiagnosticStatus.WARN, f"braked: overspeed, {self.model.joint_names[j]} at "
                                                   f"{v[j]:.3g} > {self.overspeed[j]:.3g} (rad|m)/s; holding")

    def check_command_timeout(self, now):
        if (self.command_timeout > 0.0 and self.last_command_time is not None
                and now - self.last_command_time > self.command_timeout and not self.sim.emergency_stopped):
            self.sim.stop()
            self.last_command_time = None
            self.set_status(DiagnosticStatus.WARN, f"braked: command timeout (no /joint_commands for "
                                                   f"{self.command_timeout:g} s); holding")

    def on_tick(self):
        now = time.monotonic()
        if self.start is None:
            self.start = now
        self.check_command_timeout(now)
        due = int((now - self.start) / self.dt) - self.steps_done
        limit = max(1, int(MAX_CATCH_UP / self.dt))
        if due > limit:
            self.get_logger().warn(f"simulation fell {due} steps behind the wall clock; skipping "
                                   f"{due - limit} (total skipped {self.skipped_steps + due - limit})",
                                   throttle_duration_sec=5.0)
            self.skipped_steps += due - limit
            self.steps_done += due - limit
            due = limit
        for _ in range(due):
            self.sim.step(self.dt)
        self.steps_done += due
        self.check_overspeed()
        self.publish_state()

    def repeat_state(self):
        """Lockstep: time stands still between commands; repeat the state for late subscribers
        (not while a controller is answering, which would make it take an extra step)."""
        self.check_command_timeout(time.monotonic())
        if self.last_command_time is None or time.monotonic() - self.last_command_time > LOCKSTEP_REPEAT:
            self.publish_state()

    def stamp(self):
        if self.time_mode == "lockstep":
            return Time(nanoseconds=int(round(self.sim.time * 1e9))).to_msg()
        return self.get_clock().now().to_msg()

    def publish_state(self):
        stamp = self.stamp()
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=stamp))
        # The wrench first: a controller woken by the state then most likely has the matching one.
        wrench = WrenchStamped(wrench=wrench_from_vector(self.sensor.measure(self.sim.measure_contact())))
        wrench.header.stamp = stamp
        wrench.header.frame_id = self.model.tool_frame
        self.wrench_pub.publish(wrench)
        state = self.sim.state
        msg = JointStateMsg(name=self.joint_names, position=state.position.tolist(),
                            velocity=state.velocity.tolist())
        if self.sim.command_interface == "effort":
            msg.effort = state.effort.tolist()
        msg.header.stamp = stamp
        self.state_pub.publish(msg)


def main(args=None):
    run_node(SimDriver, args, PARAMETERS)


if __name__ == "__main__":
    main()
