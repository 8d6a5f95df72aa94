"""bag_recorder and bag_player as real processes on real DDS; bags read back with rosbags.

Traffic comes from test/bag_traffic.py (its own process; every message numbered; the counts it
sent written to a file), so "no loss" is a count and an order check, not a guess.
"""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import yaml
from bag_helpers import (
    TRAFFIC,
    TYPESTORE,
    decode_each_channel_alone,
    joint_state_cdr,
    read_with_rosbags,
    run_traffic,
    seqs,
    start_recorder,
    stop,
)
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from arm_control.bag import BagWriter, OfferedQoS
from arm_ros.common import LATCHED

ARM_BAG = os.path.join(os.path.dirname(sys.executable), "arm-bag")


# Published best effort by bag_traffic.py: DDS may drop those before the recorder sees them (it
# does on a loaded machine), so for them "no loss" cannot be promised, only order and no duplicate.
BEST_EFFORT_TOPICS = {"/tool_twist"}


def assert_every_message_recorded(bag, sent):
    messages, connections = read_with_rosbags(bag)
    assert set(messages) == set(sent)
    counts = {t: len(v) for t, v in messages.items()}
    reliable = {t for t in sent if t not in BEST_EFFORT_TOPICS}
    assert {t: counts[t] for t in reliable} == {t: sent[t] for t in reliable}
    for topic, items in messages.items():
        if topic == "/robot_description":
            continue
        numbers = seqs(items)
        if topic in reliable:
            assert numbers == list(range(sent[topic])), f"{topic}: order or duplicates"
        else:
            assert numbers == sorted(set(numbers)) and set(numbers) <= set(range(sent[topic])), topic
            print(f"{topic} (best effort): {len(numbers)} of {sent[topic]} recorded")
    return messages, connections


def test_record_all_topics_no_loss_then_sigint(ros, tmp_path):
    # /joint_states at 1 kHz plus six other suite topics, discovered after the recorder started;
    # /robot_description (reliable, transient local) was published before the subscription.
    rec = start_recorder(ros, tmp_path / "bag")
    sent = run_traffic(ros, tmp_path, duration=3.0)
    time.sleep(1.0)
    assert stop(rec) == 0, rec.log()
    messages, connections = assert_every_message_recorded(tmp_path / "bag", sent)
    assert messages["/robot_description"][0][1].data == "<robot name='test'/>"
    counts = decode_each_channel_alone(tmp_path / "bag" / "bag_0.mcap")
    assert counts == {t: len(v) for t, v in messages.items()}
    info = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    topics = {t["topic_metadata"]["name"]: t["topic_metadata"] for t in info["topics_with_message_count"]}
    assert topics["/robot_description"]["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert topics["/tool_twist"]["offered_qos_profiles"][0]["reliability"] == "best_effort"
    assert topics["/joint_states"]["offered_qos_profiles"][0]["reliability"] == "reliable"
    for name, t in topics.items():     # the publisher's hash = the hash rosbags computes itself
        assert t["type_description_hash"] == TYPESTORE.hash_rihs01(t["type"]), name
    # receive time is the log time, the source timestamp the publish time (<= receive time)
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as f:
        from mcap.reader import make_reader
        lags = [m.log_time - m.publish_time for _, _, m in make_reader(f).iter_messages()]
    assert min(lags) >= 0 and np.median(lags) < 50e6
    assert "msg/s" in rec.log() and "bag complete" in rec.log()


def test_sigterm_leaves_a_complete_bag(ros, tmp_path):
    # also the in-process writer (writer_process false), the other recording path
    rec = start_recorder(ros, tmp_path / "bag", compression="zstd", writer_process=False)
    sent = run_traffic(ros, tmp_path, duration=1.0, topics=["/joint_states", "/tool_pose"])
    assert stop(rec, signal.SIGTERM) == 0, rec.log()
    assert_every_message_recorded(tmp_path / "bag", sent)


def test_sigkill_then_recover_keeps_every_complete_chunk(ros, tmp_path):
    rec = start_recorder(ros, tmp_path / "bag")
    sent = run_traffic(ros, tmp_path, duration=2.0, topics=["/joint_states", "/ft_sensor/wrench"])
    time.sleep(1.5)              # > the writer's flush period: every message is in a complete chunk
    os.killpg(rec.popen.pid, signal.SIGKILL)
    rec.popen.wait()
    bag = tmp_path / "bag"
    assert not (bag / "metadata.yaml").exists()
    probe = subprocess.run([ARM_BAG, "info", str(bag)], capture_output=True, text=True)
    assert probe.returncode == 1 and "truncated" in probe.stderr and "recover" in probe.stderr
    result = subprocess.run([ARM_BAG, "recover", str(bag), "--json"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    [report] = json.loads(result.stdout)["files"]
    assert report["repaired"] and report["messages_kept"] == sum(sent.values())   # lost: 0
    assert_every_message_recorded(bag, sent)
    assert (bag / "bag_0.mcap.damaged").exists()


def test_stop_service_ends_with_a_complete_bag(ros, tmp_path):
    rec = start_recorder(ros, tmp_path / "bag")
    sent = run_traffic(ros, tmp_path, duration=0.5, topics=["/joint_states"])
    response = ros.call(ros.node.create_client(Trigger, "/bag_recorder/stop"), Trigger.Request())
    assert response.success and str(sent["/joint_states"] + 1) in response.message
    assert rec.popen.wait(timeout=20) == 0
    assert_every_message_recorded(tmp_path / "bag", sent)


def test_status_counts_what_was_recorded_per_topic_and_is_not_recorded_itself(ros, tmp_path):
    statuses = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", statuses.append, LATCHED)
    rec = start_recorder(ros, tmp_path / "bag")
    sent = run_traffic(ros, tmp_path, duration=0.5, topics=["/joint_states", "/tool_pose"])

    def counts():
        return {v.key: int(v.value) for v in statuses[-1].values} if statuses else {}
    ros.spin_until(lambda: all(counts().get(t) == n for t, n in sent.items()), 20.0,
                   f"~/status to count {sent}")
    assert statuses[-1].level == DiagnosticStatus.OK and statuses[-1].name == "bag_recorder"
    recorded = {k: n for k, n in counts().items() if not k.endswith(" writers")}
    assert f"recording {len(recorded)} topics, {sum(recorded.values())} messages" == statuses[-1].message
    ros.spin_until(lambda: all(counts()[f"{t} writers"] == 0 for t in sent), 20.0,
                   "~/status to see bag_traffic's writers gone")
    # A writer of the test's own: matched while it lives, then gone.
    probe = ros.node.create_publisher(JointState, "/status_probe", 10)
    ros.spin_until(lambda: counts().get("/status_probe writers") == 1, 20.0, "~/status to match the probe")
    probe.publish(JointState(name=["a"], position=[1.0]))
    ros.spin_until(lambda: counts().get("/status_probe") == 1, 20.0, "~/status to count the probe's message")
    ros.node.destroy_publisher(probe)
    ros.spin_until(lambda: counts().get("/status_probe writers") == 0, 20.0, "~/status to see the probe gone")
    assert stop(rec) == 0
    messages, _ = read_with_rosbags(tmp_path / "bag")
    assert "/bag_recorder/status" not in messages
    assert {t: len(messages[t]) for t in sent} == sent


def test_record_play_record_same_messages_order_and_timing(ros, tmp_path):
    rec1 = start_recorder(ros, tmp_path / "first")
    run_traffic(ros, tmp_path, duration=2.0, joint_rate=200.0)
    assert stop(rec1) == 0
    ros.processes.remove(rec1)      # stopped here: its exit code is checked above
    statuses = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", statuses.append, LATCHED)
    rec2 = start_recorder(ros, tmp_path / "second")
    player = ros.start("bag_player", {"bag": str(tmp_path / "first"), "start_paused": True})
    # played once the second recorder has matched every one of the player's writers (what a
    # writer sends before that is lost to a volatile reader; a fixed delay was too short at load 30)
    topics = set(read_with_rosbags(tmp_path / "first")[0])

    def matched():
        values = {v.key: v.value for v in statuses[-1].values} if statuses else {}
        return all(int(values.get(f"{t} writers", 0)) >= 1 for t in topics)
    ros.spin_until(matched, 60.0, f"the second recorder to match the player's writers of {sorted(topics)}")
    ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request())
    ros.processes.remove(player)      # it ends with the bag: its exit code is checked here
    assert player.popen.wait(timeout=60) == 0, player.log()
    time.sleep(0.5)
    assert stop(rec2) == 0
    first, _ = read_with_rosbags(tmp_path / "first")
    second, _ = read_with_rosbags(tmp_path / "second")
    assert set(first) == set(second)
    for topic in first:       # same bytes, same order, on every topic
        assert [raw for _, _, raw in second[topic]] == [raw for _, _, raw in first[topic]], topic
    # relative timing: the second recording's log times against the first's, all topics merged
    timed = sorted(set(first) - {"/robot_description"})
    t1 = np.array([t for topic in timed for t, _, _ in first[topic]])
    t2 = np.array([t for topic in timed for t, _, _ in second[topic]])
    error_ms = np.abs((t2 - t1) - np.median(t2 - t1)) / 1e6
    p50, p99 = np.percentile(error_ms, [50, 99])
    print(f"record-play-record timing error: p50 {p50:.3f} ms, p99 {p99:.3f} ms, "
          f"max {error_ms.max():.3f} ms")
    # Stated tolerance: p50 <= 5 ms (a player that ignored the timing would be off by up to the
    # 2 s of the recording), p99 <= 200 ms (what a 2-core machine at a load of 10 still gives:
    # 113 ms measured there; 5.5 ms on a quiet machine).
    assert p50 <= 5.0 and p99 <= 200.0


def spin_for(ros, seconds, until=lambda: False):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not until():
        ros.executor.spin_once(timeout_sec=0.01)


def timed_bag(path, n=100, dt_ns=10_000_000):
    with BagWriter(str(path)) as w:
        w.add_topic("/joint_states", "sensor_msgs/msg/JointState", [OfferedQoS(reliability="reliable")])
        w.add_topic("/other", "sensor_msgs/msg/JointState", [OfferedQoS(reliability="reliable")])
        for i in range(n):
            w.write("/joint_states", joint_state_cdr(i), 10**18 + i * dt_ns)
            w.write("/other", joint_state_cdr(i), 10**18 + i * dt_ns + 1)
    return path


def test_player_rate_offset_selection_remap_and_clock(ros, tmp_path):
    from rosgraph_msgs.msg import Clock
    bag = timed_bag(tmp_path / "b")
    got, clocks = [], []
    # The player's own publish time (DDS source timestamp, ns), not when this process got to the
    # message: under load the test's executor takes queued messages in bursts.
    ros.node.create_subscription(JointState, "/replay/joint_states",
                                 lambda m, info: got.append((info["source_timestamp"] * 1e-9,
                                                             m.header.stamp.nanosec)), 1000)
    ros.node.create_subscription(JointState, "/other", lambda m: got.append((0.0, -1)), 1000)
    ros.node.create_subscription(Clock, "/clock",
                                 lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 10)
    player = ros.start("bag_player", {"bag": str(bag / "b_0.mcap"), "rate": 2.0, "start_offset": 0.5,
                                      "topics": ["/joint_states"], "clock": True, "delay": 3.0,
                                      "remap": "['/joint_states:=/replay/joint_states']"})   # quoted YAML
    spin_for(ros, 40, until=lambda: player.popen.poll() is not None and len(got) >= 50)
    spin_for(ros, 0.5)
    assert player.popen.wait(timeout=10) == 0, player.log()
    assert [s for _, s in got] == list(range(50, 100))       # offset 0.5 s = 50 messages skipped
    # 10 ms of bag at rate 2: a median gap of 5 ms, unless the machine starved the player (it
    # then publishes what is overdue at once), which its own timing line shows
    times = [t for t, _ in got]
    spacing_ms = np.median(np.diff(times)) * 1e3
    late_p50_ms = float(player.log().rsplit("timing error p50 ", 1)[1].split(" ms")[0])
    assert 3.0 < spacing_ms < 7.0 or late_p50_ms > 1.0, (spacing_ms, late_p50_ms)
    assert clocks and 10**18 + 4 * 10**8 <= min(clocks) and max(clocks) <= 10**18 + 11 * 10**8


def test_player_pause_step_resume(ros, tmp_path):
    bag = timed_bag(tmp_path / "b", n=20)
    got = []
    ros.node.create_subscription(JointState, "/joint_states",
                                 lambda m: got.append(m.header.stamp.nanosec), 1000)
    player = ros.start("bag_player", {"bag": str(bag), "start_paused": True, "topics": ["/joint_states"]})
    ros.spin_until(lambda: ros.node.count_publishers("/joint_states") > 0, 30, "the player's publisher")
    step = ros.node.create_client(Trigger, "/bag_player/step")
    # ~/step is not idempotent (no resend), and rmw_fastrtps may drop a response sent before the
    # client's reader matched: an idempotent call first (pause while paused), re-sent until
    # answered, proves the answer path before the steps.
    assert ros.call(ros.node.create_client(Trigger, "/bag_player/pause"), Trigger.Request()).success
    for _ in range(3):
        assert ros.call(step, Trigger.Request(), timeout=30, resend_after=30).success
    spin_for(ros, 1.0)
    assert got == [0, 1, 2]
    assert ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request(),
                    timeout=30, resend_after=30).success
    spin_for(ros, 20, until=lambda: len(got) == 20)
    assert got == list(range(20))
    assert player.popen.wait(timeout=10) == 0


def test_sigkill_mid_traffic_recover_keeps_99_percent_of_what_was_published(ros, tmp_path):
    # Killed while messages flow: the open chunk (at most FLUSH_PERIOD old) and the batch not yet
    # handed to the writer are lost, every completed chunk is kept, so each topic keeps messages
    # 0..k-1 with no gap: at least 99 % of what the publisher had sent when the kill came.
    rec = start_recorder(ros, tmp_path / "bag")
    report = tmp_path / "sent.json"
    traffic = ros.start("python", args=[TRAFFIC, "--duration", "14", "--topics", "/joint_states",
                                        "--wait", "30", "--report", str(report), "--times"])
    counts = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", counts.append, LATCHED)

    def recorded():
        values = {kv.key: kv.value for kv in counts[-1].values} if counts else {}
        return int(values.get("/joint_states", 0))
    # the kill comes once the recorder has 10,000 messages (10 s at 1 kHz), however slow the start;
    # what is lost is time-bound (~40-60 ms of traffic at load 14), so the share kept grows with it
    ros.spin_until(lambda: recorded() >= 10000, 120, "the recorder to record 10,000 messages")
    killed_ns = time.time_ns()
    os.killpg(rec.popen.pid, signal.SIGKILL)
    rec.popen.wait()
    assert traffic.popen.wait(timeout=60) == 0
    ros.processes.remove(traffic)
    sent_at = json.loads(report.read_text())["sent_at"]["/joint_states"]
    published = sum(1 for t in sent_at if t <= killed_ns)
    result = subprocess.run([ARM_BAG, "recover", str(tmp_path / "bag")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "recovered" in result.stdout and "kept" in result.stdout
    messages, _ = read_with_rosbags(tmp_path / "bag")
    kept = seqs(messages["/joint_states"])
    assert kept == list(range(len(kept)))
    print(f"SIGKILL mid-traffic: kept {len(kept)} of {published} published up to the kill "
          f"({100 * len(kept) / published:.2f} %)")
    assert len(kept) >= 0.99 * published


def test_bringup_record_starts_a_recorder(ros, tmp_path):
    bringup = ros.start("arm_bringup", args=["--nodes", "sim_driver", "--record", str(tmp_path / "run")])
    # Stop on an event, not after a fixed time: a loaded machine may take seconds to start both.
    ros.spin_until(lambda: "recording /joint_states" in bringup.log(), 60, "the recorder to subscribe")
    time.sleep(1.0)                                 # sim_driver publishes at 100 Hz meanwhile
    assert stop(bringup) == 0, bringup.log()
    ros.processes.remove(bringup)
    messages, _ = read_with_rosbags(tmp_path / "run")
    assert len(messages["/joint_states"]) > 10      # sim_driver's states, recorded by the recorder
