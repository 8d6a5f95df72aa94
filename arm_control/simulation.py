"""The simulated joints behind the sim_driver node (pure, no ROS).

Two forms share one state record and one fixed physics step ``dt``:
- kinematic (position and velocity interfaces): each joint follows its command exactly, as far
  as its velocity limit allows in one step — position commands move towards the target at up
  to v_max, velocity commands are integrated (clipped to ±v_max);
- dynamic (effort interface): the rigid-body dynamics of the robot file with its actuators,
  q̈ = ABA(q, q̇, τ − b q̇, f_ext) by Pinocchio, called directly on preallocated buffers (the
  same numbers as our own Newton–Euler, see test_dynamics_pinocchio), with the reflected rotor
  inertias η² I_m and the friction (b + η² b_m) q̇ + f_c sgn(q̇) of F50, integrated by
  semi-implicit Euler (Coulomb friction as a non-reversing impulse, see
  ``DynamicJointSimulator.step``). Efforts are saturated at the effort limits, as a drive would.
Both stop at the position limits (an inelastic end stop: position clamped, velocity zeroed).

Contact (arm_control.contact): in the dynamic form the planes push back on the tool (the contact
force enters ABA as an external force on the last body, i.e. τ_ext = −Jᵀ F); in the kinematic
forms they do not, but the wrench of the penetration is still measured.

Brakes (effort interface): a braked joint gets no motor torque and a brake friction equal to its
effort limit, applied like Coulomb friction: it stops as fast as the effort limit allows and then
sticks while the load stays below the limit. The brakes are engaged at start-up (a real arm's
are) and on the command timeout, and a command releases them; a latched stop (``latch(cause)``:
the emergency stop, an overspeed trip, as a drive's safe-torque-off) ignores every command until
``release()`` or ``reset()``. The kinematic forms hold their position instead.
"""
from dataclasses import dataclass

import numpy as np

from arm_control.contact import contact_force_B

COMMAND_INTERFACES = ("position", "velocity", "effort")


@dataclass
class JointState:
    """Joint positions (rad | m), velocities (rad/s | m/s) and applied efforts (N·m | N)."""
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class CommandError(ValueError):
    """A command that cannot be applied; the message names the joint and the problem."""


def check_positions(model, q, what):
    q = np.asarray(q, dtype=float)
    if q.shape != (model.n,):
        raise CommandError(f"{what} needs {model.n} values, got {q.size}")
    if not np.isfinite(q).all():
        i = int(np.flatnonzero(~np.isfinite(q))[0])
        raise CommandError(f"{what}: joint {model.joint_names[i]} = {q[i]} is not finite")
    outside = (q < model.lower) | (q > model.upper)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise CommandError(f"{what}: joint {model.joint_names[i]} = {q[i]:.6g} is outside "
                           f"its limits [{model.lower[i]:.6g}, {model.upper[i]:.6g}]")
    return q


class ToolKinematics:
    """Pose and linear velocity of the tool origin in {B}, by Pinocchio on its own Data."""

    def __init__(self, model):
        import pinocchio as pin

        from arm_kinematics.pinocchio_model import build_pinocchio_model
        self.pin = pin
        self.pin_model = build_pinocchio_model(model)
        self.data = self.pin_model.createData()
        self.frame = self.pin_model.getFrameId("tool")

    def pose_velocity(self, q, qd):
        """(p_B, R_BT, v_B) of the tool origin."""
        pin = self.pin
        pin.forwardKinematics(self.pin_model, self.data, q, qd)
        oMf = pin.updateFramePlacement(self.pin_model, self.data, self.frame)
        v = pin.getFrameVelocity(self.pin_model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)
        return oMf.translation, oMf.rotation, v.linear


class JointSimulator:
    """What both forms share: state, reset, command bookkeeping, end stops, contact, safety."""

    command_interfaces = ()

    def __init__(self, model, initial_positions, command_interface, planes=()):
        if command_interface not in self.command_interfaces:
            raise ValueError(f"command_interface {command_interface!r}: {type(self).__name__} supports "
                             f"{', '.join(self.command_interfaces)}")
        self.model = model
        self.command_interface = command_interface
        self.initial_positions = check_positions(model, initial_positions, "initial_positions")
        self.planes = tuple(planes)
        self.tool = ToolKinematics(model) if self.planes else None
        self.time = 0.0
        self.reset()

    def reset(self):
        n = self.model.n
        self.state = JointState(self.initial_positions.copy(), np.zeros(n), np.zeros(n))
        self.command_values = self.initial_command()
        self.latched = ""          # the cause of a latched stop ("" = none)
        self.contact_wrench_T = np.zeros(6)

    @property
    def emergency_stopped(self):
        """A latched stop (emergency stop or overspeed trip): commands are ignored."""
        return bool(self.latched)

    def command(self, values, mask):
        """Apply command `values` to the joints where `mask` is True (others keep theirs).
        Returns False (command ignored) while a stop is latched."""
        if self.latched:
            return False
        self.command_values = self.check_command(np.where(mask, values, self.command_values))
        return True

    def latch(self, cause):
        """Stop now and ignore every command until release() or reset(); `cause` says why."""
        self.latched = cause
        self.stop()

    def emergency_stop(self):
        self.latch("emergency stop")

    def release(self):
        self.latched = ""

    def end_stops(self, q, qd):
        """Clamp to the position limits; a joint that hits one stops (its velocity is zeroed)."""
        clamped = np.clip(q, self.model.lower, self.model.upper)
        qd = np.where(clamped != q, 0.0, qd)
        return clamped, qd

    def measure_contact(self):
        """Wrench (f, m) the tool exerts on the planes, in {T}: N, N·m (contact at the tool
        origin, so the moment is zero)."""
        if self.tool is None:
            return self.contact_wrench_T
        p_B, R_BT, v_B = self.tool.pose_velocity(self.state.position, self.state.velocity)
        self.contact_wrench_T[:3] = R_BT.T @ contact_force_B(self.planes, p_B, v_B)
        return self.contact_wrench_T

    def run(self, duration, dt):
        """Advance by `duration` s in fixed steps of `dt` s (the last step may be shorter)."""
        steps = max(1, int(round(duration / dt)))
        for _ in range(steps):
            self.step(duration / steps)
        return self.state


class KinematicJointSimulator(JointSimulator):
    command_interfaces = ("position", "velocity")

    def initial_command(self):
        if self.command_interface == "position":
            return self.initial_positions.copy()
        return np.zeros(self.model.n)

    def check_command(self, values):
        if self.command_interface == "position":
            return check_positions(self.model, values, "position command")
        return values

    @property
    def braked(self):
        return self.emergency_stopped

    def stop(self):
        """Command timeout and emergency stop: hold where the joints are."""
        self.command_values = (self.state.position.copy() if self.command_interface == "position"
                               else np.zeros(self.model.n))

    def step(self, dt):
        vmax = self.model.velocity_limits
        q = self.state.position
        if self.command_interface == "position":
            step = np.clip(self.command_values - q, -vmax * dt, vmax * dt)
        else:
            step = np.clip(self.command_values, -vmax, vmax) * dt
        q_new, _ = self.end_stops(q + step, step)
        self.state.velocity = (q_new - q) / dt if dt > 0 else np.zeros_like(q)
        self.state.position = q_new
        self.time += dt
        return self.state


class DynamicJointSimulator(JointSimulator):
    """Effort-driven joints under gravity, inertia, Coriolis forces, friction, rotor inertia,
    contact and brakes."""

    command_interfaces = ("effort",)

    def __init__(self, model, initial_positions, command_interface="effort", planes=(),
                 disturbance_torque=None, disturbance_wrench_B=None):
        """disturbance_torque (n, N·m | N) adds to the motor torques; disturbance_wrench_B (6: N,
        N·m in {B}, about the tool origin) is a force the environment applies to the tool —
        constant disturbances of the control tests (F47, F54, F58)."""
        import pinocchio as pin

        from arm_dynamics.actuator import armature_inertias, joint_damping
        from arm_kinematics.pinocchio_model import build_pinocchio_model

        missing = [j.name for j in model.joints if j.inertial is None]
        if missing:
            raise ValueError(f"the effort interface needs inertial data for every link; "
                             f"missing for joint(s) {', '.join(missing)}")
        self.pin = pin
        self.pin_model = build_pinocchio_model(model, with_armature=True)
        self.data = self.pin_model.createData()
        self.armature = armature_inertias(model)
        self.damping = joint_damping(model)
        self.coulomb = np.array([j.actuator.coulomb_friction if j.actuator else 0.0 for j in model.joints])
        # The contact force acts at the tool origin: its placement in the last joint's frame.
        self.tool_in_joint = pin.SE3(model.post[-1] @ model.N_T_T)
        self.fext = pin.StdVec_Force()
        for _ in range(self.pin_model.njoints):
            self.fext.append(pin.Force.Zero())
        super().__init__(model, initial_positions, command_interface, planes)
        self.set_disturbances(disturbance_torque, disturbance_wrench_B)

    def set_disturbances(self, torque=None, wrench_B=None):
        """Replace the constant disturbances (None or zeros = none)."""
        self.disturbance_torque = np.zeros(self.model.n) if torque is None else np.asarray(torque, float)
        self.disturbance_wrench_B = (None if wrench_B is None or not np.any(wrench_B)
                                     else np.asarray(wrench_B, float))
        if self.disturbance_wrench_B is not None and self.tool is None:
            self.tool = ToolKinematics(self.model)

    def initial_command(self):
        return np.zeros(self.model.n)

    def check_command(self, values):
        return np.clip(values, -self.model.effort_limits, self.model.effort_limits)

    def command(self, values, mask):
        accepted = super().command(values, mask)
        if accepted:
            self.braked = False
        return accepted

    def stop(self):
        """Engage the brakes: zero motor torque, brake friction at the effort limits."""
        self.braked = True
        self.command_values = np.zeros(self.model.n)

    def reset(self):
        super().reset()
        self.braked = True        # as at start-up: held until the first command or release()

    def release(self):
        super().release()
        self.braked = False

    def step(self, dt):
        """One semi-implicit Euler step. Viscous friction and contact enter the dynamics; Coulomb
        friction and the brakes are applied as an impulse that slows each joint towards rest but
        never reverses it, so a joint whose net torque stays below the friction sticks (an
        explicit sgn(q̇) term would chatter)."""
        pin, s = self.pin, self.state
        q, qd = s.position, s.velocity
        s.effort = np.zeros(self.model.n) if self.braked else self.command_values.copy()
        tau = s.effort + self.disturbance_torque - self.damping * qd
        if self.tool is not None:
            # The environment pushes on the tool with −f (f: what the tool exerts on it), in {T}.
            on_tool_T = np.concatenate((-self.measure_contact()[:3], np.zeros(3)))
            if self.disturbance_wrench_B is not None:
                R_BT = self.tool.pose_velocity(q, qd)[1]
                on_tool_T += np.concatenate((R_BT.T @ self.disturbance_wrench_B[:3],
                                             R_BT.T @ self.disturbance_wrench_B[3:]))
            force = pin.Force(on_tool_T[:3], on_tool_T[3:])
            self.fext[self.pin_model.njoints - 1] = self.tool_in_joint.act(force)
            qdd = pin.aba(self.pin_model, self.data, q, qd, tau, self.fext)
        else:
            qdd = pin.aba(self.pin_model, self.data, q, qd, tau)
        qd_free = qd + qdd * dt
        friction = self.model.effort_limits + self.coulomb if self.braked else self.coulomb
        if friction.any():
            inertia = np.diag(pin.crba(self.pin_model, self.data, q))   # includes the armature
            slow_down = dt * friction / inertia
            qd_free = np.sign(qd_free) * np.maximum(np.abs(qd_free) - slow_down, 0.0)
        s.position, s.velocity = self.end_stops(q + qd_free * dt, qd_free)
        self.time += dt
        return s
