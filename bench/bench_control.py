"""The closed loop in real processes on DDS, side by side with a bare rclpy pair in the same run.

Columns (each a driver process and a loop process, PUMA 560, effort interface):
- suite: sim_driver (physics 1 kHz, /joint_states 1 kHz) + arm_controller (computed torque);
- bare pair, events / single: bench/bare_driver.py (a 6-joint JointState on a timer, or the next
  one as soon as the last is answered) + bench/echo_controller.py (answers with the stamp, no
  work), on the EventsExecutor and on rclpy's default executor: what rclpy and DDS cost alone;
- suite, single: the suite on the default executor (ARM_EXECUTOR=single);
- suite + all: the suite with fk_publisher, robot_markers, ik_server, dynamics_server and
  trajectory_server up.
Rows: lockstep simulated 1 ms steps per wall second, and the CPU the driver and loop processes
spent per step (the cycle's work with its transport: far steadier than the rate on a shared
machine); realtime 1 kHz: states/s, the share of
states answered later than 1 ms (or not at all), p50 / p99 of the answer (the command's arrival
minus the state's, both seen by this process), the loop process's CPU per cycle. Then one cycle
end to end in-process (bench/cycle_profile.py). Figures only, nothing passes or fails on time:
the machine is shared, so the load before and after is printed beside them.
Run: `python -m bench control` (ARM_BENCH_SECONDS per run, default 8; ARM_BENCH_ROUNDS, default 2).
Before/after in one run: ARM_BENCH_BASELINE=<a checkout of the older code> adds the columns
"suite, baseline" and "suite + all, baseline", whose nodes run that tree's code (PYTHONPATH):
on a shared machine only figures of the same run compare.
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
# The load of a shared machine changes within minutes: the columns run in turn, in the reverse
# order in every other round, and each round prints its own table with its load.
ROUNDS = int(os.environ.get("ARM_BENCH_ROUNDS", "2"))
RATE = 1000.0           # Hz
FULL_SUITE = ("fk_publisher", "robot_markers", "ik_server", "dynamics_server", "trajectory_server")
BASELINE = os.environ.get("ARM_BENCH_BASELINE", "")
# (column, which pair, ARM_EXECUTOR, other nodes up, code tree ("" = this one))
COLUMNS = (("suite", "suite", "events", (), ""), ("bare pair, events", "bare", "events", (), ""),
           ("bare pair, single", "bare", "single", (), ""), ("suite, single", "suite", "single", (), ""),
           ("suite + all", "suite", "events", FULL_SUITE, "")) + (
    (("suite, baseline", "suite", "events", (), BASELINE),
     ("suite + all, baseline", "suite", "events", FULL_SUITE, BASELINE)) if BASELINE else ())


def cpu_seconds(pid):
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def load_line():
    return "load averages " + " / ".join(f"{x:.2f}" for x in os.getloadavg()) + f" (nproc {os.cpu_count()})"


class Probe:
    """Arrival times of states and commands by stamp, on an EventsExecutor (the probe must not
    be what lags: it takes the messages serialized and reads the stamp alone)."""

    def __init__(self, graph):
        import struct

        from sensor_msgs.msg import JointState

        from arm_ros.common import RELIABLE
        stamp = struct.Struct("<iI")     # header.stamp, right after the CDR encapsulation header
        self.graph, self.states, self.commands = graph, {}, {}
        graph.node.create_subscription(JointState, "/joint_states", lambda m: self.states.setdefault(
            stamp.unpack_from(m, 4), time.perf_counter()), RELIABLE, raw=True)
        graph.node.create_subscription(JointState, "/joint_commands", lambda m: self.commands.setdefault(
            stamp.unpack_from(m, 4), time.perf_counter()), RELIABLE, raw=True)

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.graph.executor.spin_once(timeout_sec=0.01)


def start_pair(graph, pair, executor, others, time_mode, tree=""):
    """Start the nodes of one column; returns the loop process (whose CPU is measured)."""
    env = {"ARM_EXECUTOR": executor}
    if tree:
        env["PYTHONPATH"] = os.pathsep.join([tree] + [p for p in os.environ.get("PYTHONPATH", "").split(
            os.pathsep) if p and os.path.realpath(p) != str(ROOT)])
    for exe in others:
        graph.start(exe, {"robot": PUMA}, env=env)
    if pair == "bare":
        graph.start("python", {"time_mode": time_mode, "publish_rate": RATE},
                    args=["-m", "bench.bare_driver"], env=env)
        return graph.start("python", args=["-m", "bench.echo_controller"], env=env)
    graph.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "time_mode": time_mode,
                               "publish_rate": RATE, "lockstep_period": 0.001, "physics_rate": 1000.0,
                               "initial_positions": Q0}, env=env)
    return graph.start("arm_controller", {"robot": PUMA, "command_interface": "effort"}, env=env)


def measure(pair, executor, others, time_mode, tree=""):
    """Figures of one run: lockstep {'steps', 'step_cpu_us'}; realtime {'states', 'late', 'p50',
    'p99', 'cpu_us'}."""
    from ros_harness import RosGraph, pick_domain_id
    with tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(pick_domain_id(), logs, executor="events")
        try:
            loop = start_pair(graph, pair, executor, others, time_mode, tree)
            probe = Probe(graph)
            graph.spin_until(lambda: len(probe.commands) > 200, 90.0, "the loop to run")
            if time_mode == "lockstep":
                # CPU of the driver and the loop process per step: the work of a cycle, transport
                # included, which the other sessions' load on a shared machine changes far less
                # than the steps per wall second
                pair_pids = [p.popen.pid for p in graph.processes[-2:]]
                before, start = len(probe.states), time.perf_counter()
                cpu0 = sum(map(cpu_seconds, pair_pids))
                probe.spin_for(SECONDS)
                steps = len(probe.states) - before
                cpu = sum(map(cpu_seconds, pair_pids)) - cpu0
                return {"steps": steps / (time.perf_counter() - start),
                        "step_cpu_us": cpu / max(steps, 1) * 1e6}
            probe.states.clear()
            probe.commands.clear()
            cpu0 = cpu_seconds(loop.popen.pid)
            probe.spin_for(SECONDS)
            cpu = cpu_seconds(loop.popen.pid) - cpu0
            probe.spin_for(0.5)          # the answers to the last states
            stamps = sorted(probe.states)[:-10]      # the last ones may still be on their way
            latency = np.array([probe.commands[s] - probe.states[s] for s in stamps if s in probe.commands])
            late = (np.sum(latency > 1.0 / RATE) + len(stamps) - len(latency)) / max(len(stamps), 1)
            return {"states": len(stamps) / SECONDS, "late": 100.0 * late,
                    "p50": np.percentile(latency, 50) * 1e3, "p99": np.percentile(latency, 99) * 1e3,
                    "cpu_us": cpu / max(len(latency), 1) * 1e6}
        finally:
            graph.close()


ROWS = (("lockstep: simulated 1 ms steps / wall s", "steps", "{:.0f}"),
        ("lockstep: CPU of driver + loop per step", "step_cpu_us", "{:.0f} us"),
        ("realtime 1 kHz: states/s", "states", "{:.0f}"),
        ("realtime 1 kHz: answered > 1 ms late", "late", "{:.1f} %"),
        ("realtime 1 kHz: answer p50 / p99", ("p50", "p99"), "{:.2f} / {:.2f} ms"),
        ("realtime 1 kHz: loop CPU per cycle", "cpu_us", "{:.0f} us"))


def table(figures):
    width = max(len(r[0]) for r in ROWS)
    cols = [c[0] for c in COLUMNS]
    lines = [" | ".join([" " * width] + [f"{c:>21}" for c in cols])]
    for label, key, fmt in ROWS:
        cells = []
        for c in cols:
            f = figures[c]
            cells.append(fmt.format(*(f[k] for k in key)) if isinstance(key, tuple) else fmt.format(f[key]))
        lines.append(" | ".join([f"{label:<{width}}"] + [f"{x:>21}" for x in cells]))
    return "\n".join(lines)


def ratios(figures, suffix=""):
    suite, full = figures["suite" + suffix], figures["suite + all" + suffix]
    bare = figures["bare pair, events"]
    return (f"suite{suffix} / bare events: lockstep {suite['steps'] / bare['steps']:.2f} x (issue 19 asks "
            f">= 0.5 x), CPU per step {suite['step_cpu_us'] / bare['step_cpu_us']:.2f} x; "
            f"late {suite['late'] - bare['late']:+.1f} points (<= +1); p99 "
            f"{suite['p99'] / bare['p99']:.1f} x (<= max(1 ms, 2 x)); with all nodes up: lockstep "
            f"{full['steps'] / bare['steps']:.2f} x, late {full['late'] - bare['late']:+.1f} points")


def run():
    from bench.cycle_profile import profile_cycle
    print(f"PUMA 560, effort interface, {SECONDS:g} s per run, {ROUNDS} round(s); {load_line()} before")
    sys.stdout.flush()
    for round_ in range(ROUNDS):
        figures = {}
        for column, pair, executor, others, tree in (COLUMNS if round_ % 2 == 0 else COLUMNS[::-1]):
            figures[column] = dict(measure(pair, executor, others, "lockstep", tree),
                                   **measure(pair, executor, others, "realtime", tree))
        print(f"round {round_ + 1}, {load_line()} at its end:")
        print(table(figures))
        print(ratios(figures))
        if BASELINE:
            print(ratios(figures, ", baseline") + f" (baseline: {BASELINE})")
        sys.stdout.flush()
    print(f"after: {load_line()} (a shared machine: every figure is noisy and pessimistic at this load)")
    profile_cycle(PUMA, Q0)
