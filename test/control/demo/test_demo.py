"""`./arm demo` end to end: the demo as a subprocess (headless, lockstep, its own domain), then
its summary, plots, report and bag checked from the outside; the bag is read with rosbags."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from ros_harness import pick_domain_id
from rosbags.highlevel import AnyReader

LOCKSTEP = 0.002    # s per cycle, as arm_control.demo.script.LOCKSTEP_PERIOD
STEPS = {           # step title -> figures that must be there (each step judged itself)
    "FK: /tool_pose vs /compute_fk": ("position difference", "orientation difference"),
    "IK: all solutions (pieper)": ("solutions", "solve time", "worst solution error"),
    "Ruckig move, computed torque": ("tracking RMS", "tracking max"),
    "LSPB via-point path, computed torque": ("tracking RMS", "tracking max"),
    "Cartesian straight line (~/cartesian_target)": ("max deviation", "final error"),
    "compliance against the plane": ("expected force", "steady force", "force error"),
    "force regulation (~/wrench_target)": ("steady force", "force error"),
    "hybrid slide along the plane": ("force RMS error", "final error"),
    "Ruckig move, model masses +10 %": ("tracking RMS", "tracking max"),
    "bag (bag_recorder)": ("messages recorded", "lost"),
}
PLOTS = ("joint_tracking.png", "tool_path.png", "contact_force.png", "ct_error_comparison.png")


def run_demo(out, *args, timeout=600):
    env = dict(os.environ, ROS_DOMAIN_ID=str(pick_domain_id()), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("PYTHONWARNINGS", None)      # as a user runs it: Python's default warning filters
    return subprocess.run([sys.executable, "-m", "arm_control.demo.main", "--output", str(out), *args],
                          env=env, capture_output=True, text=True, timeout=timeout)


# The rerun stays (issue 22) while the demo itself (arm_control/demo, not this test) waits on the
# wall clock: main.py gives bag_recorder 1.5 s to take what is queued before it is stopped,
# client.last_controller_stamp_after_stop takes a stopped controller's last state after 0.5 s of
# quiet, suite.wait_until_recording pauses 0.5 s, and arm_bringup gives a node 10 s from SIGINT
# (STOP_GRACE) before it kills it. Seen at load 26 (2026-12-25 09:20 UTC): every step passed and
# the run failed "clean shutdown" (the suite's arm_bringup exit 1); the next run passed. Those waits
# made event-based (the recorder's ~/status counts, its writer's own end), the mark can go.
@pytest.mark.flaky(reruns=1)
def test_demo_runs_every_step_and_its_bag_reads_back_complete(tmp_path):
    out = tmp_path / "demo"
    done = run_demo(out, "--headless", "--lockstep")
    print(done.stdout)
    assert done.returncode == 0, done.stdout + done.stderr
    # no warning at all (today's demo ended with a RuntimeWarning from rclpy's executor)
    assert done.stderr.strip() == "", done.stderr
    assert "Warning" not in done.stdout and "WARN" not in done.stdout

    summary = json.loads((out / "summary.json").read_text())
    steps = {s["title"]: s for s in summary["steps"]}
    assert summary["passed"] and summary["time_mode"] == "lockstep"
    for title, figures in STEPS.items():
        assert steps[title]["passed"], steps[title]
        for name in figures:
            assert name in steps[title]["figures"], (title, name)
    assert steps["Ruckig move, computed torque"]["figures"]["tracking RMS"][0] < 1e-3
    assert steps["force regulation (~/wrench_target)"]["figures"]["force error"][0] <= 1.0
    assert steps["IK: all solutions (pieper)"]["figures"]["solutions"][0] >= 1

    for name in PLOTS:
        data = (out / name).read_bytes()
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10_000, name
    report = (out / "report.md").read_text()
    for title in STEPS:
        assert f"| {title} | pass |" in report, title
    for name in PLOTS:
        assert f"]({name})" in report
    assert (out / "summary.txt").read_text().splitlines()[0].startswith("step")

    # The bag, read by rosbags: the counts the demo reported, and /joint_states without a gap.
    bag = steps["bag (bag_recorder)"]["figures"]
    assert bag["lost"][0] == 0
    with AnyReader([pathlib.Path(out / "bag")]) as reader:
        counts = {}
        for c in reader.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        assert sum(counts.values()) == bag["messages recorded"][0]
        for topic in ("/joint_states", "/ft_sensor/wrench", "/tool_pose", "/arm_controller/controller_state"):
            assert counts[topic] == bag[f"recorded {topic}"][0], topic
        states = [c for c in reader.connections if c.topic == "/joint_states"]
        stamps = sorted({(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)
                         for c, _, raw in reader.messages(connections=states)
                         for m in [reader.deserialize(raw, c.msgtype)]})
    # lockstep: one state per cycle, every 2 ms of simulated time, none missing in the bag
    steps_ns = np.diff(stamps)
    assert len(stamps) > 1000 and np.all(np.abs(steps_ns - LOCKSTEP * 1e9) < 1e3), np.unique(steps_ns)


def test_demo_refuses_a_non_empty_output_folder(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    done = run_demo(tmp_path, "--headless", timeout=60)
    assert done.returncode != 0
    assert "is not empty" in done.stderr and "--force" in done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "keep.txt").read_text() == "mine"


def test_launch_file_starts_what_arm_bringup_starts():
    """launch_ros is not on PyPI: read the launch file's node table and compare it with
    arm_bringup's (its start order and the nodes installed; the recorder as --record adds it)."""
    import ast

    from arm_control.bringup import START_ORDER, installed_nodes
    tree = ast.parse((pathlib.Path(__file__).parents[3] / "launch" / "arm_suite.launch.py").read_text())
    table = {t.id: ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.Assign)
             for t in n.targets if isinstance(t, ast.Name) and t.id in ("NODES", "RECORDER")}
    assert list(table["NODES"]) == installed_nodes()
    assert list(table["NODES"]) + [table["RECORDER"]] == list(START_ORDER)


def test_the_bag_check_explains_only_the_gaps_at_a_writer_change():
    """explained_gaps (pure): missing stamps in the 0.25 s before a stop, and between a writer's
    start and the first stamp the bag has after it, are explained; a gap after that first stamp,
    or a writer the recorder never had, is not."""
    from arm_control.demo.output import explained_gaps

    ms = 1_000_000
    recorded = {k * 2 * ms for k in (*range(20, 300), *range(301, 500), *range(700, 950), *range(951, 999))}
    stop = 1_100 * ms                           # the demo's last stamp when it stopped the controller
    missing = ({k * 2 * ms for k in range(0, 20)}          # 0-0.04 s: before the recorder matched
               | {k * 2 * ms for k in range(500, 560)}     # 1.00-1.12 s: a stop's unacknowledged tail
               | {k * 2 * ms for k in range(560, 700)}     # 1.12-1.40 s: before it matched the next one
               | {300 * 2 * ms, 950 * 2 * ms})             # after a first recorded stamp: lost
    at_stop, before_match = explained_gaps(missing, recorded, [stop], (-1, stop))
    assert at_stop == {m for m in missing if stop - 250 * ms < m <= stop}
    assert before_match == {m for m in missing if m < 40 * ms or stop < m < 1_400 * ms}
    assert missing - at_stop - before_match == {600 * ms, 1_900 * ms}
    # Without the stops, the restart gap is lost; the start's gap is still explained.
    at_stop, before_match = explained_gaps(missing, recorded)
    assert at_stop == set() and before_match == {m for m in missing if m < 40 * ms}
    # The recorder never had the next controller: nothing after the stop is explained.
    at_stop, before_match = explained_gaps(missing, set(range(0, 1000 * ms, 2 * ms)), [stop], (-1, stop))
    assert before_match == set()
