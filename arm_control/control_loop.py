"""The arm_controller's real-time cycle, pure (no ROS): state in → command out, one per state.

Everything that is not the cycle (goal validation, action bookkeeping, parameter checks) happens
outside and hands its result over through single-slot buffers (``submit_*``): a Python
reference assignment is atomic, so the loop only ever reads a finished object, at the start of
its next cycle (the ros2_controllers pattern of realtime_tools' RealtimeBuffer). What the loop
tells the outside (outcomes of goals, the latest feedback) goes back the same way.

Per cycle (:meth:`ControlLoop.cycle`): take over what was handed in; sample the reference (a
joint trajectory, a Cartesian straight line, or hold); run the mode's controller; check the
goal's tolerances. An unusable state or controller output is reported and answered by holding.
"""
from dataclasses import dataclass, field

import numpy as np

from arm_control.controllers import CartesianReference, JointReference, MeasuredState
from arm_control.trajectory_execution import (
    GOAL_TOLERANCE_VIOLATED,
    PATH_TOLERANCE_VIOLATED,
    RUNNING,
    ActiveTrajectory,
    check_tolerances,
)

JOINT_MODES = ("hold", "joint_pd", "computed_torque")


@dataclass
class CycleResult:
    """What one cycle produced: ``command`` (None = send nothing: hold and report ``reason``)."""
    command: np.ndarray | None
    reason: str = ""
    reference: object = None
    output: object = None


@dataclass
class Outcome:
    token: object
    code: int
    message: str


@dataclass
class Feedback:
    time: float
    desired: tuple
    actual_q: np.ndarray
    actual_qd: np.ndarray


@dataclass
class _Handover:
    """What the outside hands to the loop; each slot is taken (and cleared) by the loop."""
    trajectory: tuple | None = None       # (token, ResolvedGoal)
    cancel: object = None                 # token of the goal to cancel
    cartesian: object = None              # a CartesianPath (sample(t, start) → CartesianReference)
    wrench_C: np.ndarray | None = None    # force set-point in {C}
    mode: tuple | None = None             # (mode, controller, R_B_C)
    gains: tuple | None = None            # (mode, gains record)
    outcomes: list = field(default_factory=list)


class ControlLoop:
    """controllers: {mode: Controller}; the mode's controller decides the reference kind:
    joint modes follow JointReference, the others CartesianReference."""

    def __init__(self, model, controllers, mode):
        self.model = model
        self.controllers = dict(controllers)
        self.mode = mode
        self.controller = self.controllers[mode]
        self.inbox = _Handover()
        self.trajectory = None                # (token, ActiveTrajectory)
        self.cartesian = None                 # CartesianPath being followed
        self.reference = None                 # the reference of the last cycle
        self.wrench_C = np.zeros(6)
        self.R_B_C = np.eye(3)
        self.last_time = None
        self.last_state = None
        self.last_tau = None
        self.feedback = None

    # ---- called from outside the loop (any thread) -------------------------------------
    def submit_trajectory(self, token, goal):
        self.inbox.trajectory = (token, goal)

    def submit_cancel(self, token):
        self.inbox.cancel = token

    def submit_cartesian(self, path):
        self.inbox.cartesian = path

    def submit_wrench(self, wrench_C):
        self.inbox.wrench_C = np.array(wrench_C, dtype=float)

    def submit_mode(self, mode, controller, R_B_C=None):
        """Switch to `controller` (built outside the loop); R_B_C: orientation of the constraint
        frame {C} in {B} for the force modes."""
        self.inbox.mode = (mode, controller, R_B_C)

    def submit_gains(self, mode, gains):
        """New gains for `mode` (validated outside: Controller.set_gains only re-sizes them)."""
        self.inbox.gains = (mode, gains)

    def abort(self, code, message):
        """End the running goal now (e.g. no state from the driver for the watchdog's timeout), and
        hold where the arm is measured at the next cycle. Called from the loop's own thread (the
        node's executor is single-threaded): there may be no next cycle to hand this over to."""
        if self.trajectory is not None:
            self._finish_goal(code, message)
        self.reference, self.cartesian = None, None

    def resynchronise(self):
        """Take the next state's stamp as it comes (the driver restarted, its clock went back)."""
        self.last_time = None

    def take_outcomes(self):
        """Results of goals that ended since the last call (token, code, message)."""
        outcomes, self.inbox.outcomes = self.inbox.outcomes, []
        return outcomes

    # ---- the cycle ----------------------------------------------------------------------
    def _finish_goal(self, code, message):
        token, _ = self.trajectory
        self.inbox.outcomes = self.inbox.outcomes + [Outcome(token, code, message)]
        self.trajectory = None

    def _hold_here(self, state, tau_applied=True):
        """Hold where the arm is now (the reference of a mode switch, a cancel or an abort).
        tau_applied=False: the driver did not apply the last efforts (braked), so the controller
        starts from its own hold output instead of presetting its integrator to them (a preset
        to the torque of a braked mid-motion command pushed the arm away after a release)."""
        self.reference = self.controller.reset(state, self.last_tau if tau_applied else None)
        self.cartesian = None

    def _take_inbox(self, t, state):
        box = self.inbox
        if box.mode is not None:
            (mode, controller, R_B_C), box.mode = box.mode, None
            self.R_B_C = np.eye(3) if R_B_C is None else R_B_C
            if self.trajectory is not None:
                self._finish_goal(PATH_TOLERANCE_VIOLATED, f"aborted: the mode changed to {mode}")
            self.mode, self.controller = mode, controller
            self.controllers[mode] = controller
            self._hold_here(state)
        if box.gains is not None:
            (mode, gains), box.gains = box.gains, None
            if mode in self.controllers:
                self.controllers[mode].set_gains(gains)
        if box.cancel is not None:
            token, box.cancel = box.cancel, None
            if self.trajectory is not None and self.trajectory[0] == token:
                self._finish_goal(None, "canceled: holding where the arm is")
                self._hold_here(state)
        if box.trajectory is not None:
            (token, goal), box.trajectory = box.trajectory, None
            if self.trajectory is not None:
                self._finish_goal(None, "replaced by a new goal")
            q, qd, qdd = self.joint_reference_now(state)
            start = t if goal.start_time is None else goal.start_time
            self.trajectory = (token, ActiveTrajectory(goal, start, q, qd, qdd))
        if box.cartesian is not None:
            self.cartesian, box.cartesian = box.cartesian, None
            self.cartesian.begin(t, state, self.reference)
        if box.wrench_C is not None:
            self.wrench_C, box.wrench_C = box.wrench_C, None

    def joint_reference_now(self, state):
        """The joint reference being followed (a new trajectory starts from it: no jump)."""
        r = self.reference
        if isinstance(r, JointReference):
            return r.q, r.qd, r.qdd
        return state.q, np.zeros(self.model.n), np.zeros(self.model.n)

    def cycle(self, t, q, qd, wrench_T=None, driver_braked="", latency=0.0):
        """One control cycle at time t (s, the state's stamp) → CycleResult. driver_braked (True or
        the cause the driver gives): the driver applies no effort (emergency stop, overspeed trip,
        command timeout): the goal ends, and the reference follows the measured state so nothing
        jumps or winds up when it lets go. latency (s): how old the state is now (0 = unknown):
        the law schedules its servo on it (controllers/sampling.py), a late state must never
        destabilise the loop."""
        state = MeasuredState(q, qd, wrench_T, latency=latency)
        if not (np.isfinite(q).all() and np.isfinite(qd).all()):
            return CycleResult(None, "the measured state is not finite: holding (no command sent)")
        if self.last_time is not None and t <= self.last_time:
            return CycleResult(None, f"stale state (stamp {t:.6f} s not after {self.last_time:.6f} s)")
        previous = self.last_time
        dt = t - previous if previous is not None else None
        self.last_time, self.last_state = t, state
        if self.reference is None:
            self._hold_here(state)
        self._take_inbox(t, state)
        if driver_braked:
            if self.trajectory is not None:
                cause = (driver_braked if isinstance(driver_braked, str)
                         else "emergency stop, overspeed trip or command timeout")
                self._finish_goal(PATH_TOLERANCE_VIOLATED, "the path cannot be followed: the driver is "
                                  f"braked ({cause})")
            self._hold_here(state, tau_applied=False)
        reference = self.sample_reference(t, state)
        out = self.controller.compute(state, reference, dt or 1e-3)
        if not out.valid:
            if self.trajectory is not None:
                self._finish_goal(PATH_TOLERANCE_VIOLATED, f"aborted: {out.reason}")
            self._hold_here(state)
            # Not answered: the same state, repeated (lockstep does after 0.5 s), is tried again
            # (e.g. the first state of a force mode, before its first wrench arrived).
            self.last_time = previous
            return CycleResult(None, out.reason, reference, out)
        self.last_tau = out.tau
        if self.trajectory is not None:
            token, active = self.trajectory
            desired = (reference.q, reference.qd, reference.qdd)
            self.feedback = Feedback(t, desired, q, qd)
            code, message = check_tolerances(active, t, desired, q, qd, self.model.joint_names)
            if code != RUNNING:
                self._finish_goal(code, message)
                if code in (PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED):
                    self._hold_here(state)      # as JTC: a failed goal holds where the arm is
                else:
                    self.reference = JointReference(*active.hold_end)
        return CycleResult(out.tau, "", reference, out)

    def sample_reference(self, t, state):
        if self.trajectory is not None and isinstance(self.reference, JointReference):
            q, qd, qdd = self.trajectory[1].sample(t)
            self.reference = JointReference(q, qd, qdd)
        elif self.cartesian is not None:
            self.reference = self.cartesian.sample(t)
        if isinstance(self.reference, CartesianReference):
            self.reference.wrench_C = self.wrench_C
            self.reference.R_B_C = self.R_B_C
        return self.reference


class CartesianLine:
    """A straight line of the tool to ``T_goal`` (4×4 in {B}) from where the reference is when
    the loop takes it over, timed by a rest-to-rest quintic that keeps the tool's peak speed at
    ``speed`` m/s and ``angular_speed`` rad/s (a quintic's peak is 15/8 of its mean)."""

    def __init__(self, model, T_goal, speed, angular_speed, min_duration=0.2):
        self.model, self.T_goal = model, np.asarray(T_goal, float)
        self.speed, self.angular_speed, self.min_duration = speed, angular_speed, min_duration
        self.reference_at, self.start, self.T_start = None, None, None

    def begin(self, t, state, reference):
        from arm_control.controllers import line_reference
        from arm_control.trajectory.cartesian import axis_angle_between

        T_0 = reference.T_B_T if isinstance(reference, CartesianReference) else self.model.fk(state.q)
        distance = float(np.linalg.norm(self.T_goal[:3, 3] - T_0[:3, 3]))
        _, angle = axis_angle_between(T_0[:3, :3], self.T_goal[:3, :3])
        self.duration = max(self.min_duration, 15.0 / 8.0 * max(distance / self.speed,
                                                                abs(angle) / self.angular_speed))
        self.reference_at, self.start, self.T_start = line_reference(T_0, self.T_goal, self.duration), t, T_0

    def sample(self, t):
        return self.reference_at(t - self.start)
