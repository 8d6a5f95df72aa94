"""The soak (issue 22): the demo's suite under a stream of goals for a given time, every node's
memory sampled, and what was late or lost counted from the bag.

What runs: the suite of `./arm demo` (arm_control.demo.suite: sim_driver in the effort interface
with the contact plane, fk_publisher, robot_markers, ik_server, dynamics_server,
trajectory_server, bag_recorder recording everything, arm_controller in its own arm_bringup),
lockstep (default) or realtime, with the demo's parameters. A client sends goals without a
pause: /compute_fk of the next pose, /compute_ik of it (seeded there), /plan_trajectory (ruckig
and lspb in turn) from the last goal, then the plan to ~/follow_joint_trajectory, waiting for its
result; the poses go round the demo's home, goal and via poses.

What it reports:
- memory: each node's resident set (VmRSS of /proc/<pid>/status) every `--sample-seconds`;
  growth after the warm-up (first `--warmup-minutes`) in MB and as a least-squares slope in
  MB/h, against the bound (GROWTH_BOUND_MB over the run and SLOPE_BOUND_MB_PER_H);
- late cycles: lockstep: states the driver repeated (no command for 0.5 s of wall time: the
  controller's answer was that late) and the wall time between consecutive states in the bag
  (p50 / p99 / max, count over LATE_WALL_S); realtime: the driver's skipped physics steps;
- messages lost: in lockstep every state stamp is one step of the driver, and /joint_states,
  /ft_sensor/wrench, /tool_pose, /joint_commands and ~/controller_state carry one message per
  stamp: what is published is every stamp between the first and the last one the bag has of
  the topic; a stamp missing in between is lost (the CDR header stamp is read without
  deserializing the message);
- goals sent, succeeded, failed (with their codes).
Figures only: the machine is shared, the load before and after is printed beside them.

    python -m bench.bench_soak --minutes 30                 # lockstep, the output in a temp folder
    python -m bench.bench_soak --minutes 5 --realtime --rate 100 --output /tmp/soak --keep-bag
    python -m bench soak                                    # ARM_SOAK_MINUTES (default 30)
"""
import argparse
import json
import os
import pathlib
import shutil
import struct
import sys
import tempfile
import time

import numpy as np
import yaml

from bench.marks import machine_line, mark

ROOT = pathlib.Path(__file__).resolve().parent.parent
PUMA = str(ROOT / "config" / "robots" / "puma560.yaml")
GROWTH_BOUND_MB = 20.0          # per node, from the end of the warm-up to the end of the run
SLOPE_BOUND_MB_PER_H = 10.0     # per node, least-squares slope after the warm-up
LATE_WALL_S = 0.1               # lockstep: a cycle longer than this on the wall clock is late
STAMPED = ("/joint_states", "/ft_sensor/wrench", "/tool_pose", "/joint_commands",
           "/arm_controller/controller_state")


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="bench_soak", description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=float(os.environ.get("ARM_SOAK_MINUTES", "30")))
    parser.add_argument("--warmup-minutes", type=float, default=None,
                        help="memory growth is measured after this (default: a sixth of the run, at most 5)")
    parser.add_argument("--sample-seconds", type=float, default=5.0)
    parser.add_argument("--realtime", action="store_true", help="the driver follows the wall clock")
    parser.add_argument("--rate", type=float, default=500.0, help="realtime: /joint_states rate (Hz)")
    parser.add_argument("--output", default=None, help="folder for the bag, logs and soak.json")
    parser.add_argument("--keep-bag", action="store_true", help="keep the bag (it is removed otherwise)")
    parser.add_argument("--write-docs", action="store_true",
                        help="rewrite the soak section of docs/robustness.md")
    parser.add_argument("--report", default=None, help="print (and --write-docs) a run's soak.json; no run")
    args = parser.parse_args(argv)
    if args.warmup_minutes is None:
        args.warmup_minutes = min(5.0, args.minutes / 6.0)
    return args


def load_line():
    return "load averages " + " / ".join(f"{x:.2f}" for x in os.getloadavg()) + f" (nproc {os.cpu_count()})"


# ---- processes and memory -----------------------------------------------------------------
def descendants(pid):
    """Every process below `pid`, from /proc: {pid: name} (a console script by its script's name)."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parents[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError):
                continue
    found, frontier = {}, [pid]
    while frontier:
        parent = frontier.pop()
        for child, p in parents.items():
            if p == parent and child not in found:
                found[child] = process_name(child)
                frontier.append(child)
    return found


def process_name(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            argv = [a.decode(errors="replace") for a in f.read().split(b"\0") if a]
    except OSError:
        return "?"
    text = " ".join(argv)
    if "multiprocessing" in text:          # bag_recorder's writer process and its resource tracker
        return "bag_recorder's " + ("resource tracker" if "resource_tracker" in text else "writer process")
    names = [os.path.basename(a) for a in argv[:2]]
    return names[1] if names[0].startswith("python") and len(names) > 1 else names[0]


def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


class MemorySampler:
    """RSS per node over time: samples[name] = [(t s since start, MB)]; a pid that changes
    (the controller restarted) is a new series named with its pid."""

    def __init__(self, roots):
        self.roots, self.samples, self.started = roots, {}, time.monotonic()

    def sample(self):
        t = time.monotonic() - self.started
        for root in self.roots():
            for pid, name in descendants(root).items():
                mb = rss_mb(pid)
                if mb is not None:
                    self.samples.setdefault(f"{name} (pid {pid})", []).append((t, mb))

    def growth(self, warmup_s):
        """{node: figures} of the samples after the warm-up."""
        out = {}
        for name, series in sorted(self.samples.items()):
            after = [(t, mb) for t, mb in series if t >= warmup_s]
            if len(after) < 3:
                continue
            t, mb = np.array(after).T
            slope = float(np.polyfit(t / 3600.0, mb, 1)[0]) if np.ptp(t) > 0 else 0.0
            out[name] = {"first MB": series[0][1], "warm MB": float(mb[0]), "end MB": float(mb[-1]),
                         "max MB": float(max(m for _, m in series)), "growth MB": float(mb[-1] - mb[0]),
                         "slope MB/h": slope, "hours": float(np.ptp(t) / 3600.0)}
        return out


# ---- the bag --------------------------------------------------------------------------------
def header_stamp_ns(data):
    """The std_msgs/Header stamp of a CDR message that starts with a header (after the 4-byte
    encapsulation): int32 sec, uint32 nanosec."""
    sec, nanosec = struct.unpack_from("<iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def bag_figures(bag, period_ns, lockstep):
    """Counts per topic, lost stamps (lockstep) and the wall time between states."""
    from arm_control.bag.reader import BagReader
    stamps = {t: [] for t in STAMPED}
    state_log_times = []
    with BagReader(bag) as reader:
        counts = {topic: ch.message_count for topic, ch in reader.channels.items()}
        size = reader.size_bytes()
        for topic, data, log_time, _ in reader.messages(topics=list(STAMPED)):
            stamps[topic].append(header_stamp_ns(data))
            if topic == "/joint_states":
                state_log_times.append(log_time)
    figures = {"messages": sum(counts.values()), "topics": len(counts), "bag MB": size / 1e6,
               "per topic": {}}
    for topic, values in stamps.items():
        distinct = set(values)
        row = {"recorded": len(values), "distinct stamps": len(distinct),
               "repeated": len(values) - len(distinct)}
        if lockstep and distinct:
            first, last = min(distinct), max(distinct)
            published = round((last - first) / period_ns) + 1      # stamps carry the clock's float error
            row.update(published=int(published), lost=int(published - len(distinct)))
        figures["per topic"][topic] = row
    gaps = np.diff(np.array(state_log_times, dtype=np.int64)) * 1e-9
    if gaps.size:
        figures["state wall gap"] = {"p50 ms": float(np.median(gaps) * 1e3),
                                     "p99 ms": float(np.percentile(gaps, 99) * 1e3),
                                     "max ms": float(gaps.max() * 1e3),
                                     f"over {LATE_WALL_S * 1e3:g} ms": int((gaps > LATE_WALL_S).sum())}
    return figures


# ---- the run ------------------------------------------------------------------------------
def start_suite(args, out, domain):
    from arm_control.demo.script import LOCKSTEP_PERIOD, script_for, suite_parameters
    from arm_control.demo.suite import Suite
    from arm_kinematics.robot_files import load_robot_source
    model = load_robot_source(PUMA).model
    script = script_for(model)
    params = suite_parameters(model, script, "realtime" if args.realtime else "lockstep")
    period = 1.0 / args.rate if args.realtime else LOCKSTEP_PERIOD
    params["sim_driver"]["ros__parameters"]["publish_rate"] = 1.0 / period
    params_file = os.path.join(out, "params.yaml")
    os.makedirs(os.path.join(out, "logs"), exist_ok=True)
    with open(params_file, "w", encoding="utf-8") as f:
        yaml.safe_dump(params, f, sort_keys=False)
    suite = Suite(PUMA, params_file, out, domain)
    suite.start(os.path.join(out, "bag"))
    return suite, model, script, period


def soak(args):
    from bench.soak_client import GoalStream, SoakClient, SoakError
    domain = int(os.environ.get("ROS_DOMAIN_ID") or os.environ.get("ARM_TEST_DOMAIN_ID") or 60)
    out = args.output or tempfile.mkdtemp(prefix="arm_soak_")
    os.makedirs(out, exist_ok=True)
    print(f"# soak: {args.minutes:g} min, {'realtime %g Hz' % args.rate if args.realtime else 'lockstep'}, "
          f"warm-up {args.warmup_minutes:g} min, ROS_DOMAIN_ID={domain}, output {out}")
    load_before = load_line()
    print(f"# {machine_line()}\n# before: {load_before}", flush=True)
    suite, model, script, period = start_suite(args, out, domain)
    client, problem = None, ""
    sampler = MemorySampler(lambda: [p.pid for p in (suite.main, suite.controller) if p is not None])
    try:
        client = SoakClient(domain, suite.problem)
        client.spin_until(lambda: all(int(client.values("/bag_recorder/status").get(t, 0)) > 0
                                      for t in STAMPED), 180.0, "bag_recorder to record every stamped topic")
        stream = GoalStream(client, model, [script.home, script.goal, script.via], period)
        started = time.monotonic()
        end, next_sample, next_line = started + args.minutes * 60.0, started, started + 60.0
        while time.monotonic() < end:
            if time.monotonic() >= next_sample:
                sampler.sample()
                next_sample += args.sample_seconds
            stream.one()
            if time.monotonic() >= next_line:
                next_line += 60.0
                minutes = (time.monotonic() - started) / 60
                print(f"  {minutes:5.1f} min: {stream.sent} goals {stream.outcomes}; "
                      f"driver t = {client.values('/sim_driver/status').get('simulated_time', '?')} s; "
                      f"{load_line()}", flush=True)
        sampler.sample()
        driver = client.values("/sim_driver/status")
        wall = time.monotonic() - started
    except (SoakError, KeyboardInterrupt) as e:
        problem, driver, wall, stream = f"stopped early: {e!r}", {}, 0.0, locals().get("stream")
    finally:
        if client is not None:
            client.pause(1.5)     # lockstep: the loop stops with the controller; the recorder catches up
            client.close()
        codes = suite.stop()
    print(f"# after: {load_line()}")
    report = {"minutes": args.minutes, "loads": (load_before, load_line()), "machine": machine_line(),
              "wall s": wall, "mode": "realtime" if args.realtime else "lockstep",
              "period s": period, "exit codes": codes, "problem": problem,
              "goals": {"sent": stream.sent if stream else 0, "outcomes": stream.outcomes if stream else {},
                        "mean s": float(np.mean(stream.seconds)) if stream and stream.seconds else None},
              "driver": {k: driver.get(k) for k in ("simulated_time", "skipped_steps")},
              "memory": sampler.growth(args.warmup_minutes * 60.0), "samples": sampler.samples}
    report["bag"] = bag_figures(os.path.join(out, "bag"), int(round(period * 1e9)), not args.realtime)
    with open(os.path.join(out, "soak.json"), "w") as f:
        json.dump(report, f, indent=1)
    print_report(report)
    if args.write_docs:
        write_docs(report)
    if not args.keep_bag:
        shutil.rmtree(os.path.join(out, "bag"), ignore_errors=True)
    return report


def print_report(r):
    print(f"\ngoals: {r['goals']['sent']} sent in {r['wall s'] / 60:.1f} min ({r['goals']['outcomes']}), "
          f"mean {r['goals']['mean s'] or float('nan'):.2f} s each; simulated "
          f"{r['driver']['simulated_time']} s; exit codes {r['exit codes']}"
          + (f"; {r['problem']}" if r['problem'] else ""))
    print(f"\nmemory after the warm-up (bounds: growth <= {GROWTH_BOUND_MB:g} MB, slope <= "
          f"{SLOPE_BOUND_MB_PER_H:g} MB/h per node)")
    print(f"{'node':<44s} {'start':>7s} {'warm':>7s} {'end':>7s} {'growth':>8s} {'MB/h':>7s}")
    for name, m in r["memory"].items():
        print(f"{name:<44s} {m['first MB']:7.1f} {m['warm MB']:7.1f} {m['end MB']:7.1f} "
              f"{m['growth MB']:+8.2f} "
              f"{m['slope MB/h']:+7.2f}  {mark(m['growth MB'], GROWTH_BOUND_MB, 'MB')} "
              f"{mark(m['slope MB/h'], SLOPE_BOUND_MB_PER_H, 'MB/h')}")
    b = r["bag"]
    print(f"\nbag: {b['messages']} messages on {b['topics']} topics, {b['bag MB']:.0f} MB")
    for topic, row in b["per topic"].items():
        print(f"  {topic:<36s} " + ", ".join(f"{k} {v}" for k, v in row.items()))
    lost = sum(row.get("lost", 0) for topic, row in b["per topic"].items() if topic != "/tool_pose")
    if r["mode"] == "lockstep":
        print(f"  lost (stamps missing between a topic's first and last, but /tool_pose): {lost} "
              f"{mark(lost, 0, 'messages')}")
        print("  (/tool_pose: fk_publisher publishes a pose per state it takes, and its reader keeps the "
              "newest 10 states: a gap there is a state it skipped, the recorder's reader keeps 100,000)")
    gap = b.get("state wall gap", {})
    repeated = b["per topic"]["/joint_states"]["repeated"]
    print(f"late cycles: wall time between states {', '.join(f'{k} {v:.4g}' for k, v in gap.items())}; "
          f"states repeated by the driver (no command for 0.5 s) {repeated}; driver skipped steps "
          f"{r['driver']['skipped_steps']}")


def markdown(r, machine):
    """The soak section of docs/robustness.md."""
    b, gap = r["bag"], r["bag"].get("state wall gap", {})
    lines = [f"## Soak: bench/bench_soak.py --minutes {r['minutes']:g} ({r['mode']})", "",
             f"{r['goals']['sent']} goals in {r['wall s'] / 60:.1f} min ({r['goals']['outcomes']}), "
             f"{r['driver']['simulated_time']} s simulated; exit codes {r['exit codes']}. {machine}; "
             f"{r['loads'][0]} before, {r['loads'][1]} after: a machine shared with other jobs, the "
             "figures are a loaded machine's." + (f" {r['problem']}" if r["problem"] else ""), "",
             f"Memory (VmRSS) after the warm-up; bound per node: growth <= {GROWTH_BOUND_MB:g} MB over "
             f"the run and slope <= {SLOPE_BOUND_MB_PER_H:g} MB/h.", "",
             "| node | start MB | after warm-up MB | end MB | growth MB | slope MB/h | within the bound |",
             "|---|---|---|---|---|---|---|"]
    for name, m in r["memory"].items():
        ok = m["growth MB"] <= GROWTH_BOUND_MB and m["slope MB/h"] <= SLOPE_BOUND_MB_PER_H
        lines.append(f"| {name.split(' (pid')[0]} | {m['first MB']:.1f} | {m['warm MB']:.1f} | "
                     f"{m['end MB']:.1f} | {m['growth MB']:+.2f} | {m['slope MB/h']:+.2f} | "
                     f"{'yes' if ok else '**no**'} |")
    lines += ["", f"Bag: {b['messages']} messages on {b['topics']} topics, {b['bag MB']:.0f} MB.", "",
              "| topic | recorded | distinct stamps | stamps in the span (published) | missing |",
              "|---|---|---|---|---|"]
    for topic, row in b["per topic"].items():
        lines.append(f"| {topic} | {row['recorded']} | {row['distinct stamps']} | "
                     f"{row.get('published', '-')} | {row.get('lost', '-')}"
                     f"{' (fk_publisher skipped)' if topic == '/tool_pose' else ''} |")
    lines += ["", "Late cycles: wall time between states " + ", ".join(f"{k} {v:.4g}" for k, v in gap.items())
              + "; states the driver repeated (no command for 0.5 s) "
              f"{b['per topic']['/joint_states']['repeated']}; driver skipped steps "
              f"{r['driver']['skipped_steps']}."]
    return "\n".join(lines) + "\n"


def run():
    soak(parse_args([]))


def main(args):
    if args.report is None:
        return soak(args)
    with open(args.report) as f:
        report = json.load(f)
    print_report(report)
    if args.write_docs:
        write_docs(report)
    return report


def write_docs(report):
    sys.path.insert(0, str(ROOT / "test"))
    from service_probes import write_section
    write_section("soak", markdown(report, report.get("machine") or machine_line()))


if __name__ == "__main__":
    report = main(parse_args(sys.argv[1:]))
    sys.exit(1 if report["problem"] or any(report["exit codes"].values()) else 0)
