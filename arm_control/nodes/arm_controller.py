"""arm_controller: the closed loop on /joint_states (node name ``arm_controller``).

Event-driven: every /joint_states message runs one cycle of arm_control.control_loop and sends
one /joint_commands message (stamped with the state's stamp) in the driver's command interface,
and one ``~/controller_state``. Time is the stamps' time base: in lockstep the driver's simulated
time (so runs are deterministic), otherwise the driver's clock. A non-finite, older or unusable
state is answered by holding (no command), logged and reported on ``~/status``; a state repeated
with the stamp just answered (a lockstep driver asking again) gets the same command again; no
state for ``state_timeout`` aborts the running goal. At start-up no state is answered until the
readers already on the graph have matched the node's publishers (``match_timeout``): a command
sent before the driver matched it would be lost.

Interfaces: ``~/follow_joint_trajectory`` and ``~/joint_trajectory`` (nodes/trajectory_action.py),
``~/cartesian_target`` (geometry_msgs/PoseStamped in {B}: a straight line there),
``~/wrench_target`` (geometry_msgs/WrenchStamped: the force set-point in the constraint frame),
``~/set_mode`` (arm_interfaces/srv/SetControlMode, bumpless; these three in
nodes/controller_requests.py), gains as parameters (nodes/controller_parameters.py), the
parameter table in nodes/arm_controller_parameters.py. The driver's command interface, time
mode and brake cause come from its latched ~/status (nodes/driver_link.py).
"""
import time

import numpy as np
from arm_interfaces.msg import ControllerState
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState

from arm_control.control_loop import ControlLoop
from arm_control.controllers import CONTROLLERS, JointReference, scaled_model
from arm_control.nodes.arm_controller_parameters import (
    FORCE_MODES,
    NODE_PARAMETERS,
    PARAMETERS,
    TRAJECTORY_MODES,
)
from arm_control.nodes.controller_parameters import GainParameters
from arm_control.ros.controller_messages import fill_controller_state
from arm_control.ros.controller_requests import ControllerRequests
from arm_control.ros.driver_link import AUTO, DriverLink, effort_mode_refusal
from arm_control.ros.reader_matching import ReadersMatched
from arm_control.ros.trajectory_action import TrajectoryInterface
from arm_control.state_stamps import REFUSED, RESYNC, StampWatch
from arm_control.trajectory_execution import PATH_TOLERANCE_VIOLATED
from arm_ros.common import (
    LATCHED,
    RELIABLE,
    RELIABLE_PUBLISHER,
    declare_parameters,
    declare_robot,
    run_node,
)
from arm_ros.conversions import vector_from_wrench
from arm_ros.joint_state_cdr import FIELDS, JointStateReader, JointStateWriter
from arm_ros.node_clock import NodeClock


class ArmController(Node):
    def __init__(self):
        super().__init__("arm_controller")
        self.model = declare_robot(self)
        self.names = list(self.model.joint_names)
        self.name_tuple = tuple(self.names)
        p = declare_parameters(self, NODE_PARAMETERS)
        mode = p.mode
        if p.command_interface != AUTO and effort_mode_refusal(mode, p.command_interface):
            raise ValueError(f"parameter 'mode': {effort_mode_refusal(mode, p.command_interface)}")
        self.control_model = self.model if p.model_mass_scale == 1.0 else scaled_model(self.model,
                                                                                       p.model_mass_scale)
        self.tolerance = {row.name: getattr(p, row.name) for row in NODE_PARAMETERS if not row.read_only}
        self.gain_parameters = GainParameters(self, self.model, self.on_gains)
        self.add_on_set_parameters_callback(self.gain_parameters.on_set)
        self.add_on_set_parameters_callback(self.on_set_tolerances)
        self.loop = ControlLoop(self.model, {mode: self.make_controller(mode)}, mode)
        self.wrench_T = None
        self.sent = False
        self.last_state_wall = None     # wall clock of the last usable state
        self.driver_lost = False        # no usable state for state_timeout: goals are refused
        resync = self.tolerance["state_timeout"] or 1.0
        self.stamps = StampWatch(max_jump=1.0, resync_after=resync)
        self.status = ""
        self.link = DriverLink(self, p.command_interface, p.driver_status_topic, self.on_interface)

        self.command_pub = self.create_publisher(JointState, "joint_commands", RELIABLE_PUBLISHER)
        self.state_pub = self.create_publisher(ControllerState, "~/controller_state", RELIABLE_PUBLISHER)
        self.status_pub = self.create_publisher(DiagnosticStatus, "~/status", LATCHED)
        self.readers = ReadersMatched(self, (self.command_pub, self.state_pub), (self.command_pub,),
                                      p.match_timeout)
        self.waiting_state = None     # the newest state received while readers.ready() was False
        self.answered_stamp = None    # the stamp of the last state answered by a command
        # raw: on_state reads the serialized state itself (arm_ros.joint_state_cdr)
        self.create_subscription(JointState, "joint_states", self.on_state, RELIABLE, raw=True)
        self.states = JointStateReader()
        self.clock = NodeClock(self)
        self.wrench_sub = None      # /ft_sensor/wrench, subscribed in the force modes only (it doubles
        self.need_wrench(mode)      # the executor's work per cycle: measured in bench_control)
        self.requests = ControllerRequests(self)
        self.trajectories = TrajectoryInterface(self)
        self.create_timer(0.25, self.watchdog)
        self.create_timer(0.02, self.answer_waiting_state)
        self.command = None             # the bytes of the last /joint_commands sent
        self.command_writers = {}       # interface -> JointStateWriter of that field
        self.controller_state = ControllerState(mode=mode, joint_names=self.names,
                                                output_interface=self.link.interface or "")
        self.report(DiagnosticStatus.OK, f"{mode}: waiting for /joint_states")
        self.get_logger().info(f"{self.model.name}: mode {mode}, {p.command_interface} commands")

    def on_interface(self, interface):
        """The driver announced its interface (learnt with auto, or checked against ours)."""
        self.controller_state.output_interface = interface
        self.stamps.max_jump = max(1.0, 2.0 * self.link.lockstep_period)
        problem = self.link.problem(self.loop.mode)
        if problem:
            self.report(DiagnosticStatus.ERROR, f"refusing goals: {problem}")
        else:
            self.get_logger().info(f"the driver reads {self.link.announced} commands, {self.link.time_mode} "
                                   f"time: sending {interface} commands")

    # ---- the loop -----------------------------------------------------------------------
    def answer_waiting_state(self):
        if self.waiting_state is not None and self.readers.ready():
            msg, self.waiting_state = self.waiting_state, None
            self.on_state(msg)

    def state_latency(self, t):
        """How old the state stamped t is now, on the clock that stamped it (the driver's node
        clock in real time); 0 (unknown) in lockstep, where stamps are simulated time, and for an
        age outside [0, 1) s (another clock: no use to the schedule)."""
        if self.link.lockstep:
            return 0.0
        age = self.clock.nanoseconds() * 1e-9 - t
        return age if 0.0 <= age < 1.0 else 0.0

    def on_state(self, data):
        """A /joint_states message: its bytes (the raw subscription) or a JointState."""
        wall = time.monotonic()
        if not self.readers.ready():
            self.waiting_state = data
            self.last_state_wall = wall
            return self.report(DiagnosticStatus.OK, "waiting for readers to match: "
                               + "; ".join(self.readers.waiting))
        try:
            msg = self.states.read(data)
        except ValueError as e:
            return self.report(DiagnosticStatus.WARN, f"holding: ignored /joint_states: {e}")
        stamp = (msg.sec, msg.nanosec)
        if self.sent and stamp == self.answered_stamp:
            # A lockstep driver repeats a state it got no command for: ours was lost (sent before
            # the driver's reader matched us). The same command again; the driver steps once per
            # stamp, so a late original is not stepped twice.
            self.last_state_wall = wall
            return self.command_pub.publish(self.command)
        problem = self.link.problem(self.loop.mode)
        if problem:
            self.last_state_wall = wall
            return self.report(DiagnosticStatus.ERROR if self.link.interface else DiagnosticStatus.WARN,
                               f"holding (no command sent): {problem}")
        t = msg.sec + msg.nanosec * 1e-9
        verdict = self.stamps.check(t, wall)
        if verdict == REFUSED:
            # Not usable: it does not refresh the watchdog (a stale stream is no driver).
            return self.report(DiagnosticStatus.WARN, f"holding: {self.stamps.reason} (ignored; "
                               f"{self.stamps.refused} in a row)")
        if verdict == RESYNC or self.driver_lost:
            self.resynchronise(verdict == RESYNC)
        self.last_state_wall = wall
        n = len(self.names)
        # A whole robot's driver carries the joints off the chain after the chain's: read the chain.
        if msg.name[:n] == self.name_tuple and len(msg.position) == len(msg.velocity) == len(msg.name):
            q, qd = np.array(msg.position[:n]), np.array(msg.velocity[:n])   # copies: views are read-only
        else:
            return self.report(DiagnosticStatus.WARN, "holding: /joint_states must carry position and "
                               f"velocity of {', '.join(self.names)} in that order, first")
        effort = self.link.interface == "effort"
        # The driver reports the effort it applies: all zero after we sent one = its brakes are on.
        # A kinematic driver holds still while its status says it is braked.
        braked = ((self.sent and len(msg.effort) == len(msg.name) and not msg.effort[:n].any()) if effort
                  else self.link.braked)
        if braked:
            braked = self.link.brake or True
            cause = "" if braked is True else f" ({braked})"
            self.report(DiagnosticStatus.WARN, f"the driver is braked{cause}: holding the measured state")
        result = self.loop.cycle(t, q, qd, self.wrench_T, braked, self.state_latency(t))
        if result.command is None:
            if not result.reason.startswith("stale"):
                self.report(DiagnosticStatus.WARN, f"holding: {result.reason}")
            return
        # A kinematic driver in real time holds its last command by itself: while idle the
        # controller stays silent there, so that another commander (the demo, a CLI move) may drive
        # the arm. A lockstep driver steps only when commanded: every state is answered.
        loop = self.loop
        if effort or self.link.lockstep or loop.trajectory is not None or loop.cartesian is not None:
            self.send(stamp, q, result)
            self.answered_stamp = stamp
        self.publish_controller_state(stamp, q, qd, result)
        if self.status != "running" and not braked:
            self.report(DiagnosticStatus.OK, "running")

    def resynchronise(self, clock_went_back):
        """The driver is back after a silence, or its clock went back (restarted, or a bad stamp
        was taken): end what was running and start from the stamps now coming in."""
        why = (f"{self.stamps.reason}: the driver's clock changed (restarted?)" if clock_went_back
               else "the driver is back after a silence")
        self.loop.abort(PATH_TOLERANCE_VIOLATED, f"aborted: {why}")
        self.loop.resynchronise()
        self.sent, self.answered_stamp, self.driver_lost = False, None, False
        self.get_logger().warn(f"/joint_states again: {why}; holding the measured state")

    def send(self, stamp, q, result):
        """/joint_commands stamped (sec, nanosec) like the state, in the driver's interface: one
        preallocated serialized message per interface, filled in place."""
        r, interface = result.reference, self.link.interface
        writer = self.command_writers.get(interface)
        if writer is None:
            sizes = tuple(len(self.names) if interface == field else 0 for field in FIELDS)
            writer = self.command_writers[interface] = JointStateWriter(self.names, sizes)
        if interface == "effort":
            values = result.command
        elif interface == "position":
            values = r.q if isinstance(r, JointReference) else q
        else:
            k = self.tolerance["velocity_feedback"]
            values = r.qd + k * (r.q - q) if isinstance(r, JointReference) else 0.0 * q
        getattr(writer, interface)[:] = values
        self.command = writer.write(*stamp)
        self.command_pub.publish(self.command)
        self.sent = True

    def publish_controller_state(self, stamp, q, qd, result):
        if not self.state_pub.get_subscription_count():
            return      # filling and serialising it costs more than the law: only for a reader
        self.state_pub.publish(fill_controller_state(self.controller_state, stamp, self.loop.mode, q, qd,
                                                     result, self.wrench_T))

    def watchdog(self):
        """No usable state for state_timeout: the running goal is aborted here (there may be no
        next cycle to do it), goals are refused until states come again."""
        timeout = self.tolerance["state_timeout"]
        if (self.last_state_wall is not None and not self.driver_lost
                and time.monotonic() - self.last_state_wall > timeout):
            self.driver_lost = True
            self.loop.abort(PATH_TOLERANCE_VIOLATED, f"aborted: no usable /joint_states for {timeout:g} s "
                            "(the driver stopped, restarted or sends stale stamps)")
            self.report(DiagnosticStatus.ERROR, f"driver lost: no usable /joint_states for {timeout:g} s; "
                        "holding, goals refused until it is back")

    def on_set_tolerances(self, parameters):
        """The defaults of goals and the loop's timeouts apply at run time (ranges: rclpy's)."""
        for p in parameters:
            if p.name in self.tolerance:
                self.tolerance[p.name] = float(p.value)
                if p.name == "state_timeout":
                    self.stamps.resync_after = float(p.value) or 1.0
        return SetParametersResult(successful=True)

    def report(self, level, message):
        if message == self.status:
            return
        self.status = message
        if level == DiagnosticStatus.OK:
            self.get_logger().info(message)
        else:
            self.get_logger().warn(message, throttle_duration_sec=1.0)
        self.status_pub.publish(DiagnosticStatus(level=level, name="arm_controller", message=message))

    # ---- outside the loop ----------------------------------------------------------------
    def make_controller(self, mode, force_axes=None):
        law = "computed_torque" if mode == "hold" else mode
        return CONTROLLERS[law](self.control_model, self.gain_parameters.gains(law, force_axes=force_axes))

    def on_gains(self, mode, gains):
        self.loop.submit_gains(mode, gains)

    def trajectory_refusal(self):
        mode = self.loop.mode
        if mode not in TRAJECTORY_MODES:
            return (f"mode {mode} does not follow joint trajectories; ~/set_mode one of "
                    f"{', '.join(TRAJECTORY_MODES)}")
        return self.driver_refusal()

    def driver_refusal(self):
        """Why no goal can run with this driver now ('' = goals can run)."""
        if self.driver_lost:
            return (f"driver lost: no usable /joint_states for {self.tolerance['state_timeout']:g} s "
                    "(goals are accepted again once it is back)")
        return self.link.mismatch() or effort_mode_refusal(self.loop.mode, self.link.interface or "effort")

    def stamp_from_seconds(self, t):
        return Time(nanoseconds=int(round(t * 1e9))).to_msg()

    def need_wrench(self, mode):
        if mode in FORCE_MODES and self.wrench_sub is None:
            self.wrench_sub = self.create_subscription(WrenchStamped, "ft_sensor/wrench", self.on_wrench,
                                                       RELIABLE)

    def on_wrench(self, msg):
        self.wrench_T = vector_from_wrench(msg.wrench)

def main(args=None):
    run_node(ArmController, args, PARAMETERS)


if __name__ == "__main__":
    main()
