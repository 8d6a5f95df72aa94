"""Hostile /joint_commands against a running sim_driver in each command interface (issue 22):
NaN, ±inf, 1e300 and positions outside the limits, unknown, repeated and missing names, lengths
that differ, empty messages, another interface's field, huge arrays, and resends of the command
just stepped for. Every hostile message is rejected whole (counted on ~/status as
`rejected_commands`, its reason in `last_rejection` and in the log, rate-limited): the driver does
not step for it, its state does not move, and the valid command sent right after it is obeyed.

The driver runs in lockstep, so each accepted command is exactly one step: "obeyed" and "not
moved" are checked against a twin, the same simulator (arm_control.simulation) in this process
fed only the valid commands, whose state the driver's next /joint_states must equal (an
accepted hostile command would have stepped, so the stamp would be one period ahead, and moved
the joints). Inputs are drawn by hypothesis, derandomized; counts go to docs/robustness.md.
"""
import math
import re
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from sensor_msgs.msg import JointState
from service_probes import Tally

from arm_control.nodes.sim_driver import OVERSPEED
from arm_control.simulation import DynamicJointSimulator, KinematicJointSimulator
from arm_dynamics import gravity_torques
from arm_kinematics import RobotModel
from arm_ros.common import LATCHED, RELIABLE

ROUNDS = 170                   # per interface: 1..4 hostile messages and one valid command each
PERIOD, PHYSICS_RATE = 0.002, 1000.0
PERIOD_NS = 2_000_000
BOUND = 10.0                   # s for the valid command's state, at load 4 on 2 cores
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]
HUGE = (1e300, -1e300, 1.7976931348623157e308)
NAMES = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), min_size=1, max_size=30)
TALLY = Tally("fuzz-joint-commands", "/joint_commands (sim_driver, lockstep), test_fuzz_commands.py")
REJECTED = "rejected whole: counted on ~/status, not stepped, state unchanged"


class Twin:
    """The driver's simulator in this process, fed what the driver should accept."""

    def __init__(self, model, interface):
        self.model, self.interface = model, interface
        self.sim = (DynamicJointSimulator(model, Q0, "effort") if interface == "effort"
                    else KinematicJointSimulator(model, Q0, interface))
        self.overspeed = OVERSPEED * model.velocity_limits

    def sync(self, msg):
        """The driver's state as published (a failing round replayed by hypothesis starts here)."""
        self.sim.state.position = np.array(msg.position)
        self.sim.state.velocity = np.array(msg.velocity)

    def step(self, values, mask):
        """sim_driver.on_command of an accepted command in lockstep, with its overspeed trip."""
        self.sim.command(values, mask)
        self.sim.run(PERIOD, 1.0 / PHYSICS_RATE)
        if self.interface == "effort" and not self.sim.braked and (
                np.abs(self.sim.state.velocity) > self.overspeed).any():
            self.sim.latch("overspeed")


def message(names, field, values, stamp_ns=0):
    msg = JointState(name=list(names))
    setattr(msg, field, [float(v) for v in values])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return msg


def valid_values(data, model, interface, twin):
    """A command the driver must obey: positions inside the limits, velocities within ±half the
    limit, efforts holding the arm near Q0 (gravity + PD: the fuzz runs for seconds)."""
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="seed"))
    if interface == "position":
        return rng.uniform(model.lower + 0.05, model.upper - 0.05)
    if interface == "velocity":
        return rng.uniform(-0.5, 0.5) * model.velocity_limits
    s = twin.sim.state
    return (gravity_torques(model, s.position) + 50.0 * (np.array(Q0) - s.position) - 5.0 * s.velocity
            + rng.uniform(-2.0, 2.0, model.n))


def valid_command(data, model, interface, twin, stamp_ns):
    """(input class, message, values in model order, mask) of a valid command: every joint in the
    model's order, a shuffled subset, or (velocity, effort) one value absurdly large, which the
    driver saturates at the limit as a drive does (positions outside the limits are refused)."""
    values = valid_values(data, model, interface, twin)
    kind = data.draw(st.sampled_from(("every joint", "every joint", "a subset, any order", "absurd")))
    names, mask = list(model.joint_names), np.ones(model.n, bool)
    if kind == "absurd" and interface != "position":
        values[data.draw(st.integers(0, model.n - 1))] = data.draw(st.sampled_from(HUGE))
        return ("valid, one value 1e300 / DBL_MAX (saturated at the limit)", message(names, interface, values,
                stamp_ns), values, mask)
    if kind == "a subset, any order":
        order = data.draw(st.permutations(range(model.n)))[:data.draw(st.integers(1, model.n))]
        mask = np.isin(np.arange(model.n), order)
        return ("valid, a subset of the joints in any order",
                message([names[i] for i in order], interface, values[order], stamp_ns), values, mask)
    return "valid, every joint", message(names, interface, values, stamp_ns), values, mask


def hostile(data, model, interface, twin):
    """(input class, message, pattern its rejection reason must match)."""
    f, names = interface, list(model.joint_names)
    values = valid_values(data, model, interface, twin).tolist()
    kind = data.draw(st.sampled_from(("non-finite", "outside", "unknown", "twice", "lengths", "empty",
                                      "other field", "huge")))
    j = data.draw(st.integers(0, model.n - 1))
    if kind == "outside" and interface != "position":
        kind = "non-finite"
    if kind == "non-finite":
        values[j] = data.draw(st.sampled_from((math.nan, math.inf, -math.inf)))
        if data.draw(st.booleans()):         # the same, by name in another order (the slow path)
            order = data.draw(st.permutations(range(model.n)))
            names, values = [names[i] for i in order], [values[i] for i in order]
        return "NaN / ±inf in one joint", message(names, f, values), rf"{f} of 'joint_\d' is not finite"
    if kind == "outside":
        values[j] = data.draw(st.sampled_from(HUGE + (model.upper[j] + 1e-3, model.lower[j] - 1e-3)))
        return ("position 1e300 / DBL_MAX / just outside the limits", message(names, f, values),
                rf"position command: joint joint_{j + 1} = .* is outside")
    if kind == "unknown":
        bad = data.draw(NAMES.filter(lambda s: s not in names))
        names[j] = bad
        return "unknown joint name", message(names, f, values), "unknown joint"
    if kind == "twice":
        k = data.draw(st.integers(0, model.n - 1).filter(lambda k: k != j))
        names[k] = names[j]
        if data.draw(st.booleans()):         # the case: the first of the two out of range
            values[min(j, k)] = 1e300
        return ("a joint named twice (e.g. [1e300, 0.5] for joint_1)", message(names, f, values),
                "appears twice")
    if kind == "lengths":
        n = data.draw(st.integers(0, 2 * model.n).filter(lambda n: n != model.n))
        msg = message(names, f, (values * 3)[:n])
        return "lengths differ (names vs values, also no names)", msg, rf"{f} has {n} entries for \d+ names"
    if kind == "empty":
        return "empty message", JointState(), f"no {f} values"
    if kind == "other field":
        other = data.draw(st.sampled_from([k for k in ("position", "velocity", "effort") if k != f]))
        return ("the interface's field empty, another one filled", message(names, other, values),
                rf"{f} has 0 entries for {model.n} names")
    n = data.draw(st.sampled_from((1_000, 5_000, 20_000)))
    how = data.draw(st.sampled_from(("repeated", "unknown", "lengths")))
    big = (names * n)[:n] if how == "repeated" else [f"joint_{i}" for i in range(100, 100 + n)]
    msg = message(big, f, ([0.1] * n)[:n if how != "lengths" else n - 1])
    pattern = {"repeated": "appears twice", "unknown": "unknown joint",
               "lengths": rf"{f} has \d+ entries"}[how]
    return "huge arrays (1,000 to 20,000 names)", msg, pattern


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def status_values(status):
    return {kv.key: kv.value for kv in status[-1].values} if status else {}


@pytest.mark.parametrize("interface", ["position", "velocity", "effort"])
def test_hostile_commands_are_rejected_whole_and_the_next_valid_one_is_obeyed(ros, robot_path, interface):
    path = robot_path("puma560")
    model = RobotModel.from_yaml(path)
    proc = ros.start("sim_driver", {"robot": path, "command_interface": interface, "time_mode": "lockstep",
                                    "lockstep_period": PERIOD, "physics_rate": PHYSICS_RATE,
                                    "initial_positions": Q0})
    states, status = [], []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: states and status, 30.0, "the initial state and ~/status")
    ros.wait_for_subscriber(commands)
    twin = Twin(model, interface)
    sent = {"rejected": 0, "patterns": set(), "last": None, "stepped": 0, "inputs": 0}
    where = f"/joint_commands ({interface})"
    started = time.monotonic()

    @settings(derandomize=True, database=None, max_examples=ROUNDS, deadline=None,
              phases=(Phase.explicit, Phase.generate), suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one_round(data):
        t = stamp_ns(states[-1])
        twin.sync(states[-1])
        cases = [hostile(data, model, interface, twin) for _ in range(data.draw(st.integers(1, 4)))]
        # Drawn whatever the state: hypothesis wants the same draws for the same choices.
        resend, values = data.draw(st.integers(0, 5)) == 0, valid_values(data, model, interface, twin)
        if resend and sent["stepped"]:
            cases.append(("a resend: the stamp just stepped for, other values", message(
                model.joint_names, interface, values, sent["stepped"]), None))
        for _, msg, pattern in cases:
            commands.publish(msg)
            if pattern is not None:
                sent["rejected"] += 1
                sent["patterns"].add(pattern)
                sent["last"] = pattern
        input_class, msg, values, mask = valid_command(data, model, interface, twin, t)
        start = time.monotonic()
        commands.publish(msg)
        twin.step(values, mask)
        sent["stepped"] = t
        ros.spin_until(lambda: stamp_ns(states[-1]) >= t + PERIOD_NS, BOUND,
                       f"the state after a valid {where}")
        elapsed = time.monotonic() - start
        got = states[-1]
        steps = (stamp_ns(got) - t) / PERIOD_NS
        equal = bool(np.allclose(got.position, twin.sim.state.position, rtol=0, atol=1e-9)
                     and np.allclose(got.velocity, twin.sim.state.velocity, rtol=0, atol=1e-9))
        ok = steps == 1 and equal
        observed = "not stepped, state unchanged" if ok else f"{steps:g} steps, equal {equal}"
        for hostile_class, _, pattern in cases:
            TALLY.record(where, hostile_class, REJECTED if pattern else "dropped: not stepped, not counted",
                         observed, elapsed)
        TALLY.record(where, input_class, "obeyed: one step, the state = the twin's",
                     "obeyed, = twin" if ok else observed, elapsed)
        sent["inputs"] += len(cases) + 1
        if not ok:
            failures.append(f"{observed} for one valid command ({input_class}) after "
                            f"{[c[0] for c in cases]}: driver {list(got.position)}, "
                            f"twin {twin.sim.state.position.tolist()}")

    # Failures are collected, not raised in the round: the driver's state goes on from round to
    # round, so hypothesis replaying a failed round would not see the same driver.
    failures = []
    one_round()
    fuzz_seconds = time.monotonic() - started
    assert not failures, f"{len(failures)} of {ROUNDS} rounds failed, the first: " + "\n".join(failures[:3])

    ros.spin_until(lambda: int(status_values(status).get("rejected_commands", -1)) >= sent["rejected"], 10.0,
                   f"~/status to count {sent['rejected']} rejected commands")
    values = status_values(status)
    assert int(values["rejected_commands"]) == sent["rejected"], values
    assert re.search(sent["last"], values["last_rejection"]), values
    assert status[-1].message == "running", status[-1].message      # no overspeed trip, no brake
    assert proc.alive()
    logged = [line for line in proc.log().splitlines() if "rejected /joint_commands" in line]
    unexpected = [line for line in logged if not any(re.search(p, line) for p in sent["patterns"])]
    assert logged and not unexpected, unexpected
    assert len(logged) <= fuzz_seconds + 2, f"{len(logged)} warnings in {fuzz_seconds:.1f} s: not throttled"
    print(f"\n{interface}: {sent['inputs']} inputs ({sent['rejected']} rejected) in {fuzz_seconds:.1f} s; "
          f"{len(logged)} warnings logged; last: {values['last_rejection']}")
    TALLY.notes[interface] = (
        f"- {interface}: {sent['inputs']} inputs in {fuzz_seconds:.1f} s; `~/status` counted "
        f"`rejected_commands` = {sent['rejected']} (every hostile message sent but the resends, which "
        f"are dropped by design: one step per stamp), `last_rejection` \"{values['last_rejection'][:80]}\"; "
        f"{len(logged)} warnings logged (at most one a second), each naming the field.")
    TALLY.write()
