"""Joint states of a whole robot: the chain's configuration and the joints off the chain. Pure.

/joint_states of a whole robot carry the controlled chain's joints and the others (a gripper's
fingers, passive joints), in one message (the sim_driver: the chain first, in the model's order,
then the others) or in several (a separate gripper driver), as robot_state_publisher reads them.
:class:`WholeJointStates` keeps the newest position of each off-chain joint and returns the
chain's q (and q̇) when a message carries every chain joint.
"""
import math

import numpy as np


class JointStatesError(ValueError):
    """A joint state that does not fit the robot; the message names the field and the joint."""


class WholeJointStates:
    def __init__(self, joint_names, off_chain_names):
        self.joint_names = list(joint_names)
        self.n = len(self.joint_names)
        self.index = {name: i for i, name in enumerate(self.joint_names)}
        self.off_chain = frozenset(off_chain_names)
        self.positions = {}      # newest position of every off-chain joint received
        self._in_order = list(range(self.n))

    def read(self, names, position, velocity=()):
        """(q, q̇) of the chain, each None when the message does not carry it; the off-chain
        positions are kept in .positions. JointStatesError for lengths, unknown or repeated
        names, non-finite values, or a chain carried in part: nothing is kept then."""
        names = list(names)
        if len(position) != len(names):
            raise JointStatesError(f"position has {len(position)} entries for {len(names)} names")
        if len(velocity) not in (0, len(names)):
            raise JointStatesError(f"velocity has {len(velocity)} entries for {len(names)} names")
        n = self.n
        if names[:n] == self.joint_names:       # the driver's message: the chain first, in order
            chain_at, rest = self._in_order, range(n, len(names))
        else:
            chain_at, rest = [None] * n, []
            for k, name in enumerate(names):
                if name in self.index:
                    if chain_at[self.index[name]] is not None:
                        raise JointStatesError(f"name: joint {name!r} appears twice")
                    chain_at[self.index[name]] = k
                else:
                    self._check_known(name)
                    rest.append(k)
            if any(k is None for k in chain_at) and any(k is not None for k in chain_at):
                missing = [self.joint_names[i] for i, k in enumerate(chain_at) if k is None]
                raise JointStatesError(f"missing joint(s) {', '.join(missing)} in position")
        off = {}
        for k in rest:
            name, value = names[k], position[k]
            self._check_known(name)
            if name in off or name in self.index:
                raise JointStatesError(f"name: joint {name!r} appears twice")
            if not math.isfinite(value):
                raise JointStatesError(f"position of {name!r} is not finite ({value})")
            off[name] = float(value)
        q = qd = None
        if chain_at[0] is not None:
            q = self._values(position, chain_at, names, "position")
            if len(velocity):
                qd = self._values(velocity, chain_at, names, "velocity")
        self.positions.update(off)
        return q, qd

    def _check_known(self, name):
        if name not in self.off_chain:
            off_chain = ", ".join(sorted(self.off_chain))
            off_chain = f"; off-chain joints: {off_chain}" if off_chain else ""
            raise JointStatesError(f"unknown joint {name!r} (model joints: "
                                   f"{', '.join(self.joint_names)}{off_chain})")

    def _values(self, values, at, names, field):
        out = np.array(values[:self.n] if at is self._in_order else [values[k] for k in at], dtype=float)
        if not np.isfinite(out).all():
            i = int(np.flatnonzero(~np.isfinite(out))[0])
            raise JointStatesError(f"{field} of {names[at[i]]!r} is not finite ({out[i]})")
        return out


def joint_states_callback(states, on_state, warn):
    """A /joint_states callback: on_state(msg, q, q̇) with q None when the message carries no
    chain (off-chain joints alone); warn(text) for a message `states` refuses (kept nothing)."""
    def callback(msg):
        try:
            q, qd = states.read(msg.name, msg.position, msg.velocity)
        except JointStatesError as e:
            warn(f"ignored /joint_states: {e}")
            return
        on_state(msg, q, qd)
    return callback
