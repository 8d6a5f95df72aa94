"""The closed loop in real processes on DDS: sim_driver (effort, PUMA 560) + arm_controller.

Figures, each next to the same run with the reference loop node (bench/echo_controller.py: the
cheapest rclpy node that answers a state with a command), so rclpy/DDS cost and ours can be
told apart:
- real time at 500 Hz and 1 kHz: commands per second, % late cycles (the command for a state
  arrived more than one period after the state), /joint_states → /joint_commands latency p50 /
  p99 (both received by this process), the controller's CPU time per cycle (from /proc), and
  the driver's skipped physics steps (~/status);
- the same 1 kHz loop with the rest of the suite up (fk_publisher, ik_server, dynamics_server,
  trajectory_server): skipped physics steps;
- lockstep: simulated steps per wall second (1 ms per command, 1 physics step each).
Targets: 1 kHz with < 1 % late and p99 < 1 ms; lockstep ≥ 1,000 steps/s; no skipped steps.
Figures only; nothing passes or fails on time. Run: `./arm bench control`.
"""
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "test"))
PUMA = str(ROOT / "config" / "robots" / "puma560.yaml")
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]
SECONDS = float(os.environ.get("ARM_BENCH_SECONDS", "8"))
SUITE = ("fk_publisher", "ik_server", "dynamics_server", "trajectory_server")


def mark(ok):
    return "meets target" if ok else "MISSES target"


def cpu_seconds(pid):
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Probe:
    """Receive times of states and commands by stamp, and the driver's status."""

    def __init__(self, graph):
        from diagnostic_msgs.msg import DiagnosticStatus
        from sensor_msgs.msg import JointState

        from arm_control.nodes.sim_driver import LATCHED
        from arm_kinematics.nodes.ros_common import RELIABLE
        self.graph, self.states, self.commands, self.status = graph, {}, {}, None
        node = graph.node
        node.create_subscription(JointState, "/joint_states", lambda m: self.states.setdefault(
            (m.header.stamp.sec, m.header.stamp.nanosec), time.perf_counter()), RELIABLE)
        node.create_subscription(JointState, "/joint_commands", lambda m: self.commands.setdefault(
            (m.header.stamp.sec, m.header.stamp.nanosec), time.perf_counter()), RELIABLE)
        node.create_subscription(DiagnosticStatus, "/sim_driver/status", self.on_status, LATCHED)

    def on_status(self, msg):
        self.status = {kv.key: kv.value for kv in msg.values}

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.graph.executor.spin_once(timeout_sec=0.01)


def realtime(rate, loop, extra_nodes=()):
    """One real-time run; `loop` is 'arm_controller' or 'echo'. Returns a dict of figures."""
    from ros_harness import RosGraph, pick_domain_id
    with tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(pick_domain_id(), logs)
        try:
            for exe in extra_nodes:
                graph.start(exe, {"robot": PUMA})
            graph.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "publish_rate": rate,
                                       "physics_rate": 1000.0, "initial_positions": Q0})
            proc = (graph.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
                    if loop == "arm_controller"
                    else graph.start("python", args=["-m", "bench.echo_controller"]))
            probe = Probe(graph)
            graph.spin_until(lambda: len(probe.commands) > 200, 60.0, "the loop to run")
            probe.states.clear()
            probe.commands.clear()
            skipped_before = int((probe.status or {}).get("skipped_steps", 0))
            cpu0 = cpu_seconds(proc.popen.pid)
            probe.spin_for(SECONDS)
            cpu = cpu_seconds(proc.popen.pid) - cpu0
            probe.spin_for(1.0)          # the last status and commands
            stamps = sorted(probe.states)
            latency = np.array([probe.commands[s] - probe.states[s] for s in stamps if s in probe.commands])
            answered = len(latency)
            late = (np.sum(latency > 1.0 / rate) + len(stamps) - answered) / max(len(stamps), 1)
            return {"states": len(stamps) / SECONDS,
                    "rate": answered / SECONDS, "late": 100.0 * late, "p50": np.percentile(latency, 50) * 1e3,
                    "p99": np.percentile(latency, 99) * 1e3, "cpu_us": cpu / max(answered, 1) * 1e6,
                    "skipped": int((probe.status or {}).get("skipped_steps", 0)) - skipped_before,
                    "missing": len(stamps) - answered}
        finally:
            graph.close()


def lockstep(loop):
    from ros_harness import RosGraph, pick_domain_id
    with tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(pick_domain_id(), logs)
        try:
            graph.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "time_mode": "lockstep",
                                       "lockstep_period": 0.001, "physics_rate": 1000.0,
                                       "initial_positions": Q0})
            if loop == "arm_controller":
                graph.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
            else:
                graph.start("python", args=["-m", "bench.echo_controller"])
            probe = Probe(graph)
            graph.spin_until(lambda: len(probe.states) > 200, 60.0, "the lockstep loop to run")
            before, start = len(probe.states), time.perf_counter()
            probe.spin_for(SECONDS)
            return (len(probe.states) - before) / (time.perf_counter() - start)
        finally:
            graph.close()


def in_process_costs():
    """Where a cycle's time goes inside arm_controller, without DDS: the control law + loop
    bookkeeping, and building the two messages it publishes."""
    from arm_interfaces.msg import ControllerState
    from sensor_msgs.msg import JointState

    from arm_control.control_loop import ControlLoop
    from arm_control.controllers import CONTROLLERS, ComputedTorqueGains
    from arm_control.nodes.controller_messages import fill_controller_state
    from arm_kinematics import RobotModel
    model = RobotModel.from_yaml(PUMA)
    gains = ComputedTorqueGains.from_bandwidth(30.0, integral=True)     # the node's defaults
    controller = CONTROLLERS["computed_torque"](model, gains)
    loop = ControlLoop(model, {"computed_torque": controller}, "computed_torque")
    q, qd = np.array(Q0), np.zeros(6)
    n = 2000
    start = time.perf_counter()
    for k in range(n):
        result = loop.cycle(1e-3 * (k + 1), q, qd)
    cycle_us = (time.perf_counter() - start) / n * 1e6
    names = list(model.joint_names)
    command, state = JointState(name=names), ControllerState(joint_names=names)
    stamp = state.header.stamp
    start = time.perf_counter()
    for _ in range(n):
        command.effort = result.command.tolist()
        fill_controller_state(state, stamp, "computed_torque", q, qd, result, None)
    return cycle_us, (time.perf_counter() - start) / n * 1e6


def run():
    print(f"PUMA 560, effort interface, {SECONDS:g} s per run; reference = bench/echo_controller.py")
    cycle_us, messages_us = in_process_costs()
    print(f"in-process, no DDS: loop.cycle (computed torque + bookkeeping) {cycle_us:.1f} us, "
          f"building /joint_commands + ~/controller_state {messages_us:.1f} us per cycle")
    for rate in (500.0, 1000.0):
        for loop in ("echo", "arm_controller"):
            f = realtime(rate, loop)
            target = "" if rate != 1000.0 or loop != "arm_controller" else (
                f" [late {mark(f['late'] < 1.0)} (< 1 %), p99 {mark(f['p99'] < 1.0)} (< 1 ms)]")
            print(f"realtime {rate:g} Hz, {loop:>14}: {f['states']:.0f} states/s, "
                  f"{f['rate']:.0f} commands/s, late {f['late']:.2f} %, "
                  f"latency p50 {f['p50']:.3f} ms p99 {f['p99']:.3f} ms, CPU {f['cpu_us']:.0f} us/cycle, "
                  f"unanswered {f['missing']}, driver skipped {f['skipped']} steps{target}")
            sys.stdout.flush()
    f = realtime(1000.0, "arm_controller", SUITE)
    print(f"realtime 1 kHz with {', '.join(SUITE)} up: {f['rate']:.0f} commands/s, late {f['late']:.2f} %, "
          f"p99 {f['p99']:.3f} ms, driver skipped {f['skipped']} physics steps "
          f"[{mark(f['skipped'] == 0)} (0)]")
    for loop in ("echo", "arm_controller"):
        steps = lockstep(loop)
        target = f" [{mark(steps >= 1000.0)} (>= 1,000)]" if loop == "arm_controller" else ""
        print(f"lockstep, {loop:>14}: {steps:.0f} steps/s (1 ms of simulated time per step){target}")
