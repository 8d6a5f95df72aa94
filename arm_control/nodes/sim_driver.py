"""sim_driver: the simulated joint driver (node name ``sim_driver``).

Subscribes ``/joint_commands`` (sensor_msgs/JointState: the field of the command interface is
read by joint name; a subset of joints may be commanded), publishes ``/joint_states``
(reliable; effort = the applied effort in the effort interface), ``/ft_sensor/wrench`` (what the
tool exerts on the contact planes, in the tool frame, optionally with seeded Gaussian noise) and
``~/status`` (diagnostic_msgs/DiagnosticStatus, transient local: running / braked / emergency
stop, with the reason and the count of skipped physics steps), serves ``~/reset`` (joints back
to their initial positions, brakes engaged; time goes on), ``~/emergency_stop`` and
``~/release`` (std_srvs/Trigger). With ``publish_off_chain_joints``, /joint_states also carry the
URDF's joints off the chain (arm_control.held_joints), after the chain's, and
``~/gripper_command`` (std_msgs/Float64: a position in rad | m within the limits) moves the
driven ones (the non-mimic off-chain joints: a gripper's fingers) at their velocity limit.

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
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState as JointStateMsg
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from arm_control.held_joints import GripperCommandError
from arm_control.nodes.sim_driver_parameters import PARAMETERS, checked_disturbance, declare_driver_parameters
from arm_control.ros.message_buffers import StateMessages
from arm_control.simulation import CommandError, DynamicJointSimulator, KinematicJointSimulator
from arm_ros.common import (
    LATCHED,
    RELIABLE,
    RELIABLE_PUBLISHER,
    JointStateError,
    positions_from_joint_state,
    run_node,
)
from arm_ros.joint_state_cdr import JointStateReader
from arm_ros.node_clock import NodeClock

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
        self.rejected_commands, self.last_rejection = 0, ""   # on ~/status: the log is throttled
        self.overspeed = OVERSPEED * self.model.velocity_limits
        self.joint_names = list(self.model.joint_names)
        # What a controller needs to agree with this driver, announced (latched) on ~/status.
        self.announced = [KeyValue(key="command_interface", value=p.command_interface),
                          KeyValue(key="time_mode", value=self.time_mode),
                          KeyValue(key="lockstep_period", value=f"{self.lockstep_period:g}"),
                          KeyValue(key="joints", value=",".join(self.joint_names))]

        self.state_pub = self.create_publisher(JointStateMsg, "joint_states", RELIABLE_PUBLISHER)
        self.wrench_pub = self.create_publisher(WrenchStamped, "ft_sensor/wrench", RELIABLE_PUBLISHER)
        self.status_pub = self.create_publisher(DiagnosticStatus, "~/status", LATCHED)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if self.time_mode == "lockstep" else None
        # raw: on_command reads the serialized command itself (arm_ros.joint_state_cdr)
        self.create_subscription(JointStateMsg, "joint_commands", self.on_command, RELIABLE, raw=True)
        self.commands = JointStateReader()
        self.clock = NodeClock(self)
        self.every_joint = np.ones(self.model.n, dtype=bool)
        self.create_service(Trigger, "~/reset", self.on_reset)
        self.create_service(Trigger, "~/emergency_stop", self.on_emergency_stop)
        self.create_service(Trigger, "~/release", self.on_release)
        self.held = p.held
        self.messages = StateMessages(self.model, p.command_interface == "effort",
                                      self.held.names if self.held else ())
        if self.held:
            self.create_subscription(Float64, "~/gripper_command", self.on_gripper_command, RELIABLE)
        self.last_command_time = None
        self.commanded = False          # a command was accepted since start-up (or the last reset)
        self.stepped_stamp = None       # lockstep: the stamp of the last command stepped for
        self.status = None
        self.brake = ""                 # why the brakes are on ("" = they are not)
        self.report_initial_hold("start-up")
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
        """command_timeout and disturbance_torque / disturbance_wrench (effort interface) apply at
        run time; every other parameter is read-only (declared so)."""
        changes = {p.name: p.value for p in parameters}
        if "command_timeout" in changes:
            self.command_timeout = float(changes["command_timeout"])
            self.get_logger().info(f"command_timeout: {self.command_timeout:g} s")
        changes = {k: v for k, v in changes.items() if k.startswith("disturbance_")}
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
    def set_status(self, level, message, brake=""):
        """Log and publish a change of the driver's state (not repeated while it lasts); `brake`
        names why the brakes are on (start-up, reset, command timeout, emergency stop, overspeed)."""
        if self.status is not None and self.status.message == message:
            return
        self.brake = brake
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
                              KeyValue(key="braked", value=str(bool(self.sim.braked)).lower()),
                              KeyValue(key="brake", value=self.brake),
                              KeyValue(key="rejected_commands", value=str(self.rejected_commands)),
                              KeyValue(key="last_rejection", value=self.last_rejection)] + self.announced
        self.status_pub.publish(self.status)

    def report_initial_hold(self, why):
        """Start-up and reset: the brakes (effort) hold the initial pose until a command comes."""
        if self.sim.braked:
            self.set_status(DiagnosticStatus.WARN, f"braked: {why}, holding the initial position "
                                                   "until the first command or ~/release", why)
        else:
            self.set_status(DiagnosticStatus.OK, "running" if why == "start-up" else f"running ({why})")

    def latch(self, cause, detail):
        """A latched stop: braked, commands ignored until ~/release or ~/reset."""
        self.sim.latch(cause)
        self.last_command_time = None
        self.set_status(DiagnosticStatus.ERROR, f"{cause}: {detail}braked and latched; commands are "
                                                "ignored until ~/release or ~/reset", cause)

    def on_emergency_stop(self, request, response):
        self.latch("emergency stop", "")
        response.success, response.message = True, "emergency stop engaged"
        return response

    def on_release(self, request, response):
        self.sim.release()
        self.set_status(DiagnosticStatus.OK, "running (released by ~/release)")
        response.success, response.message = True, "released: the joints follow their commands"
        return response

    def on_gripper_command(self, msg):
        try:
            self.held.command(msg.data, self.sim.time)
        except GripperCommandError as e:
            self.get_logger().warn(f"rejected ~/gripper_command: {e}", throttle_duration_sec=1.0)

    def on_reset(self, request, response):
        self.sim.reset()
        if self.held:
            self.held.reset(self.sim.time)
        self.last_command_time = None
        self.commanded = False
        self.report_initial_hold("reset")
        response.success = True
        response.message = "joints reset to their initial positions"
        return response

    # ---- commands and time ---------------------------------------------------------------
    def on_command(self, data):
        """A /joint_commands message: its bytes (the raw subscription) or a JointState."""
        try:
            msg = self.commands.read(data)
        except ValueError as e:
            self.get_logger().warn(f"rejected /joint_commands: {e}", throttle_duration_sec=1.0)
            return
        stamp = (msg.sec, msg.nanosec)
        lockstep = self.time_mode == "lockstep"
        if lockstep and stamp != (0, 0) and stamp == self.stepped_stamp:
            return      # a second answer to a state already stepped (the controller resent it)
        if not lockstep and self.command_timeout > 0.0 and stamp != (0, 0):
            # A command carries the stamp of the state it answers (this node's clock). One older
            # than command_timeout is stale: e.g. held back by a cut link and delivered when it
            # healed, it would release the timeout brake on an old effort (seen over veth).
            age = (self.clock.nanoseconds() - (msg.sec * 1_000_000_000 + msg.nanosec)) * 1e-9
            if age > self.command_timeout:
                reason = (f"stale: stamped {age:.3g} s ago, older than command_timeout "
                          f"({self.command_timeout:g} s)")
                self.rejected_commands, self.last_rejection = self.rejected_commands + 1, reason
                self.get_logger().warn(f"ignored /joint_commands: {reason}", throttle_duration_sec=1.0)
                return
        field = self.sim.command_interface
        try:
            values = positions_from_joint_state(self.model, msg, field, require_all=False)
            if len(msg.name) == self.model.n:       # known names, none twice: every joint
                mask = self.every_joint
            else:
                mask = ~np.isnan(values)
                if not mask.any():
                    raise JointStateError(f"no {field} values")
            accepted = self.sim.command(values, mask)       # NaN only where mask is False: not taken
        except (JointStateError, CommandError) as e:
            self.rejected_commands, self.last_rejection = self.rejected_commands + 1, str(e)
            self.get_logger().warn(f"rejected /joint_commands: {e}", throttle_duration_sec=1.0)
            return
        if not accepted:
            self.get_logger().warn(f"ignored /joint_commands: {self.sim.latched} latched (call ~/release "
                                   "or ~/reset)", throttle_duration_sec=2.0)
        else:
            self.last_command_time = time.monotonic()
            self.commanded = True
            if self.brake:
                self.set_status(DiagnosticStatus.OK, "running")
        if lockstep:
            self.stepped_stamp = stamp
            self.sim.run(self.lockstep_period, self.dt)
            self.check_overspeed()
            self.publish_state()

    def check_overspeed(self):
        """A drive trips on overspeed: brake and latch (safe torque off) when a joint runs above
        OVERSPEED × its limit (e.g. the last effort of a dead controller, an unstable loop)."""
        if self.sim.command_interface != "effort" or self.sim.braked:
            return
        v = np.abs(self.sim.state.velocity)
        if (v > self.overspeed).any():
            j = int(np.argmax(v / self.overspeed))
            self.latch("overspeed", f"{self.joint_names[j]} at {v[j]:.3g} > {self.overspeed[j]:.3g} "
                                    "(rad|m)/s; ")

    def check_command_timeout(self, now):
        if (self.command_timeout > 0.0 and self.last_command_time is not None
                and now - self.last_command_time > self.command_timeout and not self.sim.latched):
            self.sim.stop()
            self.last_command_time = None
            self.set_status(DiagnosticStatus.WARN, f"braked: command timeout (no /joint_commands for "
                                                   f"{self.command_timeout:g} s); holding until the next "
                                                   "command", "command timeout")

    def on_tick(self):
        now = time.monotonic()
        if self.start is None:
            self.start = now
        self.check_command_timeout(now)
        due = int((now - self.start) / self.dt) - self.steps_done
        limit = max(1, int(MAX_CATCH_UP / self.dt))
        if due > limit:
            if self.commanded:
                self.get_logger().warn(f"simulation fell {due} steps behind the wall clock; skipping "
                                       f"{due - limit} (total skipped {self.skipped_steps + due - limit})",
                                       throttle_duration_sec=5.0)
                self.skipped_steps += due - limit
            # else: start-up (nothing commands the arm yet, the process is still settling in its
            # graph): the clock is re-anchored, not counted as time the simulation fell behind.
            self.steps_done += due - limit
            due = limit
        # The drive watches its speed every physics step, as a real one does every servo cycle: a
        # batch of up to MAX_CATCH_UP checked only at its end let a runaway reach 600+ rad/s.
        for _ in range(due):
            self.sim.step(self.dt)
            self.check_overspeed()
        self.steps_done += due
        self.publish_state()

    def repeat_state(self):
        """Lockstep: time stands still between commands; repeat the state for late subscribers
        (not while a controller is answering, which would make it take an extra step)."""
        self.check_command_timeout(time.monotonic())
        if self.last_command_time is None or time.monotonic() - self.last_command_time > LOCKSTEP_REPEAT:
            self.publish_state()

    def stamp(self):
        """(sec, nanosec) of the state now: simulated time in lockstep, else the node clock's."""
        nanoseconds = (int(round(self.sim.time * 1e9)) if self.time_mode == "lockstep"
                       else self.clock.nanoseconds())
        return divmod(nanoseconds, 1_000_000_000)

    def publish_state(self):
        sec, nanosec = self.stamp()
        # /clock and the wrench only when someone listens (each publish costs as much as the state's;
        # both topics are volatile, so a reader joining later misses nothing it could have had).
        if self.clock_pub is not None and self.clock_pub.get_subscription_count():
            self.clock_pub.publish(Clock(clock=TimeMsg(sec=sec, nanosec=nanosec)))
        # The wrench first: a controller woken by the state then most likely has the matching one.
        m = self.messages
        wrench_T = self.sensor.measure(self.sim.measure_contact())      # drawn always: seeded noise
        if self.wrench_pub.get_subscription_count():
            self.wrench_pub.publish(m.wrench(sec, nanosec, wrench_T))
        if self.held:           # the joints off the chain, after the chain's
            self.held.advance(self.sim.time)
            m.hold(self.held.position_list, self.held.velocity_list)
        self.state_pub.publish(m.joint_state(sec, nanosec, self.sim.state))


def main(args=None):
    run_node(SimDriver, args, PARAMETERS)


if __name__ == "__main__":
    main()
