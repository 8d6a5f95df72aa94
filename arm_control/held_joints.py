"""The joints off the controlled chain, as the sim_driver holds them. Pure, no ROS.

A whole robot has movable joints the chain does not contain (a gripper's fingers, passive
joints). The driver publishes them in /joint_states after the chain's joints, so that
robot_state_publisher, fk_publisher, RViz and MoveIt see the whole model: each starts at rest
(0 when 0 lies 10 % of its range inside the limits, else mid-range), stays there, and moves on a
gripper command towards a target inside its limits at its velocity limit, in simulated time.
A mimic joint follows its master (q = multiplier · q_master + offset); one whose master is a
chain joint is left to robot_state_publisher / fk_publisher, which compute it from the master.
The lists the driver appends to its message are rebuilt only when a joint moved.
"""
import numpy as np

from arm_kinematics.robot_tree import resting_position


class GripperCommandError(ValueError):
    """A gripper target that cannot be reached; the message names the joint and its limits."""


class HeldJoints:
    def __init__(self, tree, joint_names):
        chain = set(joint_names)
        off = [j for j in tree.off_chain(joint_names) if j.mimic is None or j.mimic.joint not in chain]
        self.names = [j.name for j in off]
        self.driven = [i for i, j in enumerate(off) if j.mimic is None]     # the gripper command's
        index = {j.name: i for i, j in enumerate(off)}
        self.mimics = [(i, index[j.mimic.joint], j.mimic.multiplier, j.mimic.offset)
                       for i, j in enumerate(off) if j.mimic is not None]
        self.lower = np.array([j.limits.lower for j in off])
        self.upper = np.array([j.limits.upper for j in off])
        self.velocity_limits = np.array([j.limits.velocity for j in off])
        self.initial = np.array([resting_position(j.limits) for j in off])
        self._follow_masters(self.initial)
        self.reset(0.0)

    def __len__(self):
        return len(self.names)

    @property
    def driven_names(self):
        return [self.names[i] for i in self.driven]

    def reset(self, t):
        """Back to the initial positions, at rest, at simulated time t."""
        self.position = self.initial.copy()
        self.target = self.initial.copy()
        self.time = t
        self.moving = False
        self._publish_lists()

    def command(self, position, t):
        """Move every driven joint towards `position` (rad | m) from simulated time t."""
        position = float(position)
        outside = [i for i in self.driven if not self.lower[i] <= position <= self.upper[i]]
        if not np.isfinite(position) or outside:
            i = outside[0] if outside else self.driven[0]
            raise GripperCommandError(f"position {position:g} is outside the limits of {self.names[i]} "
                                      f"[{self.lower[i]:g}, {self.upper[i]:g}]")
        self.advance(t)
        self.target[self.driven] = position
        self._follow_masters(self.target)
        self.moving = True

    def advance(self, t):
        """Move towards the target for the simulated time since the last call (cheap at rest)."""
        if not self.moving:
            self.time = t
            return
        dt = max(0.0, t - self.time)
        self.time = t
        before = self.position
        reach = self.velocity_limits * dt
        self.position = before + np.clip(self.target - before, -reach, reach)
        self._follow_masters(self.position)
        self.moving = not np.allclose(self.position, self.target, rtol=0.0, atol=1e-12)
        if not self.moving:         # arrived: exactly at the target, not a rounding away from it
            self.position = self.target.copy()
        velocity = (self.position - before) / dt if dt > 0.0 else 0.0 * before
        self.velocity_list = velocity.tolist() if self.moving else [0.0] * len(self.names)
        self.position_list = self.position.tolist()

    def _follow_masters(self, q):
        for i, master, multiplier, offset in self.mimics:
            q[i] = multiplier * q[master] + offset

    def _publish_lists(self):
        self.position_list = self.position.tolist()
        self.velocity_list = [0.0] * len(self.names)
        self.effort_list = [0.0] * len(self.names)
