"""Bags: recording throughput, loss and CPU of bag_recorder; timing error of bag_player.

Real processes on an isolated localhost domain (test/ros_harness.py); traffic from
test/bag_traffic.py (numbered messages, counts reported); bags read back with rosbags to count.
Reference in the same run: the pure BagWriter in this process (the ceiling of the recording
path: the mcap library's Python writer) and the pure scheduling loop without publishing (the
ceiling of the player's timing). Figures are marked against the targets of issues 10 and 21:
>= 20,000 small messages/s from one publisher with zero loss, without realtime priority (the
first two ramps); player p99 timing error <= 1 ms.

Durations: ARM_BENCH_BAG_SECONDS (default 60: the 1 kHz + six topics run),
ARM_BENCH_FLOOD_SECONDS (default 5 per rate step), ARM_BENCH_PLAY_SECONDS (default 10),
ARM_BENCH_PLAY_RUNS (default 3 per case: the machine is shared, one run says little).

The player's figure: lateness of a message = the monotonic time at which its publish() returned
minus the time it was due (bag start + (log time - first log time) / rate, from the moment the
playing starts); p50 / p99 over every message of the run. "wake" is the same taken just before
publish() (what the schedule alone achieved). Each figure has the 1-minute load average of the
machine beside it.
"""
import json
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "test"))

BAG_SECONDS = float(os.environ.get("ARM_BENCH_BAG_SECONDS", "60"))
FLOOD_SECONDS = float(os.environ.get("ARM_BENCH_FLOOD_SECONDS", "5"))
PLAY_SECONDS = float(os.environ.get("ARM_BENCH_PLAY_SECONDS", "10"))
PLAY_RUNS = int(os.environ.get("ARM_BENCH_PLAY_RUNS", "3"))
FLOOD_RATES = (10_000, 20_000, 30_000, 40_000, 60_000)
TARGET_RATE = 20_000
TARGET_P99_S = 1e-3
TICKS = os.sysconf("SC_CLK_TCK")


def mark(ok):
    return "meets target" if ok else "MISSES target"


def cpu_seconds(pid):
    """CPU time (user + system) of a process and its children (the writer process)."""
    pids = [pid] + [int(p) for p in os.listdir("/proc") if p.isdigit() and _ppid(p) == pid]
    return {p: _cpu(p) for p in pids}


def _ppid(p):
    try:
        return int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return -1


def _cpu(p):
    try:
        fields = open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICKS
    except (OSError, IndexError, ValueError):
        return 0.0


def pure_writer_reference(tmp):
    from bag_helpers import joint_state_cdr
    from bag_traffic import flood_cdr

    from arm_control.bag import BagWriter, OfferedQoS
    cases = (("small (20 B Header)", "std_msgs/msg/Header", flood_cdr(1)),
             ("JointState, 6 joints", "sensor_msgs/msg/JointState", joint_state_cdr(1)))
    for label, type_name, data in cases:
        with BagWriter(os.path.join(tmp, f"pure-{len(data)}")) as w:
            w.add_topic("/t", type_name, [OfferedQoS()])
            n = 100_000
            start, cpu_start = time.perf_counter(), time.process_time()
            for i in range(n):
                w.write("/t", data, 10**18 + i * 1000)
            dt, cpu = time.perf_counter() - start, time.process_time() - cpu_start
        print(f"reference: pure BagWriter in-process, {label}: {n / dt:,.0f} msg/s, "
              f"{n * len(data) / dt / 1e6:.1f} MB/s, {dt / n * 1e6:.1f} us/msg wall, "
              f"{cpu / n * 1e6:.1f} us/msg CPU")


def record(graph, tmp, name, duration, joint_rate, topics=None, **params):
    """Recorder + traffic; returns sent, recorded counts, seconds, CPU s of parent and child."""
    from bag_helpers import read_with_rosbags, run_traffic, start_recorder, stop
    out = pathlib.Path(tmp) / name
    rec = start_recorder(graph, out, progress_period=5.0, **params)
    graph.spin_until(lambda: "recording to" in rec.log(), 30, "the recorder to start")
    time.sleep(1.0)
    before, t0 = cpu_seconds(rec.popen.pid), time.monotonic()
    traffic = run_traffic(graph, pathlib.Path(tmp), duration, joint_rate, topics, timeout=duration * 4 + 120,
                          full_report=True)
    sent, sending_s = traffic["sent"], traffic["elapsed_s"]
    after, wall = cpu_seconds(rec.popen.pid), time.monotonic() - t0
    assert stop(rec, timeout=120) == 0, rec.log()
    graph.processes.remove(rec)
    messages, _ = read_with_rosbags(out)
    recorded = {t: len(v) for t, v in messages.items()}
    cpu = {"recorder": after[rec.popen.pid] - before[rec.popen.pid],
           "writer": sum(v - before.get(p, 0.0) for p, v in after.items() if p != rec.popen.pid)}
    size = sum(f.stat().st_size for f in out.glob("*.mcap"))
    return sent, recorded, wall, cpu, size, sending_s


def report_recording(label, sent, recorded, wall, cpu, size, duration):
    """duration: the seconds the publisher took to send (its achieved rate, not the asked one)."""
    n_sent, n_rec = sum(sent.values()), sum(recorded.get(t, 0) for t in sent)
    lost = n_sent - n_rec
    per_msg = {k: v / max(n_rec, 1) * 1e6 for k, v in cpu.items()}
    print(f"{label} ({load()}): sent {n_sent}, recorded {n_rec}, lost {lost}; {n_rec / duration:,.0f} msg/s, "
          f"{size / duration / 1e6:.2f} MB/s of bag; CPU per message: recorder (rclpy take + callback + "
          f"pipe) {per_msg['recorder']:.1f} us, writer process (mcap) {per_msg['writer']:.1f} us; "
          f"CPU over the run ({wall:.0f} s incl. matching and tail): recorder "
          f"{cpu['recorder'] / wall * 100:.0f} %, writer {cpu['writer'] / wall * 100:.0f} % of a core")
    return lost


def flood_ramp(graph, tmp, label, **params):
    best = 0
    for rate in FLOOD_RATES:
        sent, recorded, wall, cpu, size, sending_s = record(
            graph, tmp, f"flood-{rate}-{len(os.listdir(tmp))}", FLOOD_SECONDS, rate, ["/flood"], **params)
        achieved = sent["/flood"] / sending_s
        lost = report_recording(f"  /flood asked {rate:,} msg/s, sent {achieved:,.0f} msg/s ({label})", sent,
                                recorded, wall, cpu, size, sending_s)
        if lost:
            break
        best = max(best, achieved)
        if achieved < 0.9 * rate:
            print(f"  (the publisher reached only {achieved:,.0f} msg/s: the ramp ends here)")
            break
    return best


def scheduling_reference(n=2000, period=1e-3):
    from arm_control.bag.playback import PlaybackClock
    clock = PlaybackClock(0, 1.0)
    errors = []
    for i in range(n):
        due = clock.due(int(i * period * 1e9))
        clock.wait_until(due)
        errors.append(time.monotonic() - due)
    return np.percentile(errors, [50, 99])


def play_bag(tmp):
    """1 kHz JointState for PLAY_SECONDS, written by the pure writer."""
    from bag_helpers import joint_state_cdr

    from arm_control.bag import BagWriter, OfferedQoS
    bag = pathlib.Path(tmp) / "to_play"
    with BagWriter(str(bag)) as w:
        w.add_topic("/joint_states", "sensor_msgs/msg/JointState", [OfferedQoS(reliability="reliable")])
        for i in range(int(PLAY_SECONDS * 1000)):
            w.write("/joint_states", joint_state_cdr(i), 10**18 + i * 1_000_000)
    return bag


def play(graph, tmp, bag, **params):
    from sensor_msgs.msg import JointState
    report = pathlib.Path(tmp) / f"timing-{len(os.listdir(tmp))}.json"
    sub = graph.node.create_subscription(JointState, "/joint_states", lambda m: None, 1000)
    player = graph.start("bag_player", {"bag": str(bag), "delay": 2.0, "timing_report": str(report),
                                        "progress_period": 0.0, **params})
    deadline = time.monotonic() + PLAY_SECONDS * 4 + 60
    while player.popen.poll() is None and time.monotonic() < deadline:
        graph.executor.spin_once(timeout_sec=0.01)
    graph.processes.remove(player)
    graph.node.destroy_subscription(sub)
    result = json.loads(report.read_text())
    wake = np.percentile(result["wake_errors_s"], [50, 99]) if result.get("wake_errors_s") else (0.0, 0.0)
    return result["sent"], result["p50_s"], result["p99_s"], wake


def load():
    return f"load {os.getloadavg()[0]:.1f}"


def run():
    from ros_harness import RosGraph, pick_domain_id
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (shared machine)")
    with tempfile.TemporaryDirectory() as tmp:
        pure_writer_reference(tmp)
        graph = RosGraph(pick_domain_id(), tmp)
        try:
            sent, recorded, wall, cpu, size, sending_s = record(graph, tmp, "suite", BAG_SECONDS, 1000.0)
            lost = report_recording(f"1 kHz /joint_states + 6 topics for {BAG_SECONDS:g} s", sent, recorded,
                                    wall, cpu, size, sending_s)
            print(f"  per topic lost: {json.dumps({t: sent[t] - recorded.get(t, 0) for t in sent})} "
                  f"-> {mark(lost == 0)} (zero loss)")
            print("small messages, rate ramp (stops at the first loss):")
            ramps = (("writer process", {}), ("writer in the recorder", {"writer_process": False}),
                     ("writer process, realtime_priority 10", {"realtime_priority": 10}))
            for label, params in ramps:
                best = flood_ramp(graph, tmp, label, **params)
                # the publisher paces itself to within ~1 % of the asked rate
                print(f"max sustained with zero loss ({label}): {best:,.0f} msg/s "
                      f"-> {mark(best >= 0.98 * TARGET_RATE)} (>= {TARGET_RATE:,}; pacing within 2 %)")
            from arm_control.bag.playback import SPIN_WINDOW
            ref50, ref99 = scheduling_reference()
            print(f"reference: scheduling loop alone (sleep + {SPIN_WINDOW * 1e3:g} ms spin), 1 kHz "
                  f"({load()}): p50 {ref50 * 1e3:.3f} ms, p99 {ref99 * 1e3:.3f} ms")
            bag = play_bag(tmp)
            for label, params in (("normal scheduling", {}),
                                  ("realtime_priority 10", {"realtime_priority": 10})):
                for run_number in range(1, PLAY_RUNS + 1):
                    n, p50, p99, wake = play(graph, tmp, bag, **params)
                    print(f"bag_player, {label}, run {run_number}/{PLAY_RUNS}, 1 kHz JointState for "
                          f"{PLAY_SECONDS:g} s ({n} messages, one subscriber; {load()}): lateness p50 "
                          f"{p50 * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms (wake p50 {wake[0] * 1e3:.3f}, "
                          f"p99 {wake[1] * 1e3:.3f} ms) -> {mark(p99 <= TARGET_P99_S)} (p99 <= 1 ms)")
        finally:
            graph.close()
    print(f"load average at end: {os.getloadavg()[0]:.1f}")
