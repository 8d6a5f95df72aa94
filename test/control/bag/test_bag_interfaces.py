"""What rosbag2 Jazzy records beside plain topics, recorded and played by real processes: action
feedback and status while a FollowJointTrajectory goal runs, service events of an introspected
service; and rosbag2's own bags played byte-identical and reliable (no QoS recorded)."""
import numpy as np
import pytest
from bag_helpers import (
    ROSBAG2_DATA,
    plain,
    read_mcap_files_with_rosbags,
    read_with_rosbags,
    reliable_qos,
    rosbag2_test_bags,
    same_cdr,
    start_recorder,
    stop,
)
from closed_loop_rig import Rig, duration
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import ReliabilityPolicy
from rclpy.service_introspection import ServiceIntrospectionState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.bag import BagReader
from arm_control.bag.cli import main
from arm_control.bag.decoding import decoder
from arm_control.bag.definitions import type_hash
from arm_ros.common import LATCHED

FEEDBACK = "/arm_controller/follow_joint_trajectory/_action/feedback"
STATUS = "/arm_controller/follow_joint_trajectory/_action/status"
FEEDBACK_TYPE = "control_msgs/action/FollowJointTrajectory_FeedbackMessage"
EVENTS = "/probe/_service_event"
RELIABLE = reliable_qos()


def _introspected_trigger(ros):
    calls = []

    def answer(request, response):
        calls.append(1)
        response.success, response.message = True, f"call {len(calls)}"
        return response
    service = ros.node.create_service(Trigger, "/probe", answer)
    service.configure_introspection(ros.node.get_clock(), RELIABLE, ServiceIntrospectionState.CONTENTS)
    return calls


def test_action_feedback_and_status_recorded_while_a_goal_runs_without_an_error(ros, tmp_path):
    rig = Rig(ros)
    recorder = start_recorder(ros, tmp_path / "bag")
    ros.spin_until(lambda: f"recording {STATUS}" in recorder.log(), 60.0,
                   "the recorder to subscribe the action status")
    target = (np.array(rig.states[-1][1]) + 0.05).tolist()
    handle = rig.send(JointTrajectory(joint_names=[f"joint_{i}" for i in range(1, 7)], points=[
        JointTrajectoryPoint(positions=target, time_from_start=duration(0.5))]))
    assert rig.result(handle).error_code == 0
    ros.spin_until(lambda: "recording " + FEEDBACK in recorder.log(), 30.0, "the feedback topic recorded")
    assert stop(recorder) == 0
    ros.processes.remove(recorder)
    log = recorder.log()
    assert "ERROR" not in log and "not recording" not in log, log
    with BagReader(str(tmp_path / "bag")) as r:
        channels = dict(r.channels)
        feedback = [d for t, d, _, _ in r.messages(topics=[FEEDBACK])]
    c = channels[FEEDBACK]
    assert c.type == FEEDBACK_TYPE and c.schema_text.strip()            # rosbag2 leaves it empty
    assert c.type_description_hash == type_hash(FEEDBACK_TYPE) != ""
    # every feedback message decodes from the bag's own schema, by this reader and by rosbags
    decode = decoder(FEEDBACK, c.type, c.message_encoding, c.schema_encoding, c.schema_text)
    theirs = read_mcap_files_with_rosbags(tmp_path / "bag")[FEEDBACK]
    assert sorted(feedback) == sorted(raw for _, raw, _ in theirs) and feedback
    by_bytes = {raw: value for _, raw, value in theirs}
    for raw in feedback:
        msg = decode(raw)
        assert list(msg.feedback.joint_names) == [f"joint_{i}" for i in range(1, 7)]
        assert plain(msg.feedback.actual.positions) == plain(by_bytes[raw].feedback.actual.positions)
    # rosbags' AnyReader hashes each schema (RIHS01) and checks it against the recorded hash: the
    # action schema is rosidl's type, to the hash
    messages, _ = read_with_rosbags(tmp_path / "bag")
    assert len(messages[FEEDBACK]) == len(feedback) and messages[STATUS]
    # exported by the CLI, one column per joint
    out = tmp_path / "feedback.csv"
    assert main(["export", str(tmp_path / "bag"), "--topic", FEEDBACK, "--fields",
                 "feedback.actual.positions", "--output", str(out)]) == 0
    rows = out.read_text().splitlines()
    assert rows[0] == "log_time_ns," + ",".join(f"feedback.actual.positions[{i}]" for i in range(6))
    assert len(rows) == len(feedback) + 1
    # and played back to a raw subscriber of the feedback type: the recorded bytes
    from control_msgs.action import FollowJointTrajectory
    got, player = _play_and_take(ros, tmp_path / "bag", [FEEDBACK],
                                 msg_type=FollowJointTrajectory.Impl.FeedbackMessage,
                                 params={"topics": [FEEDBACK]})
    ros.spin_until(lambda: len(got[FEEDBACK]) >= len(feedback), 60.0, "the played feedback")
    assert all(same_cdr(a, b) for a, b in zip(got[FEEDBACK], feedback, strict=True))
    assert player.popen.wait(timeout=60) == 0, player.log()


def test_service_events_recorded_exported_and_played(ros, tmp_path):
    calls = _introspected_trigger(ros)
    recorder = start_recorder(ros, tmp_path / "bag")
    ros.spin_until(lambda: f"recording {EVENTS}" in recorder.log(), 60.0, "the recorder to subscribe")
    client = ros.node.create_client(Trigger, "/probe")
    for _ in range(3):
        assert ros.call(client, Trigger.Request()).success
    events = []
    ros.node.create_subscription(DiagnosticStatus, "/bag_recorder/status", events.append, LATCHED)
    ros.spin_until(lambda: events and any(kv.key == EVENTS and int(kv.value) >= 6
                                          for kv in events[-1].values),
                   30.0, "6 service events recorded (request received and response sent, 3 calls)")
    assert stop(recorder) == 0
    ros.processes.remove(recorder)
    assert "ERROR" not in recorder.log() and len(calls) == 3
    bag = tmp_path / "bag"
    with BagReader(str(bag)) as r:
        assert r.channels[EVENTS].type == "std_srvs/srv/Trigger_Event"
        assert r.channels[EVENTS].schema_text.decode().startswith("=" * 80 + "\nSRV: std_srvs/srv/Trigger\n")
    recorded = read_mcap_files_with_rosbags(bag)[EVENTS]        # rosbags, from the .srv schema
    assert [e.response[0].message for _, _, e in recorded if e.response] == ["call 1", "call 2", "call 3"]
    # exported by the CLI (exit 0), integer nanoseconds, a blank cell where an event has no response
    out = tmp_path / "events.csv"
    assert main(["export", str(bag), "--topic", EVENTS, "--fields", "info.event_type,response[0].message",
                 "--output", str(out)]) == 0
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    assert [int(r[0]) for r in rows] == [stamp for stamp, _, _ in recorded]
    assert [r[2] for r in rows if r[2]] == ["call 1", "call 2", "call 3"]
    # and played back: a raw subscriber gets the recorded bytes
    got, player = _play_and_take(ros, bag, [EVENTS], msg_type=Trigger.Event)
    ros.spin_until(lambda: len(got[EVENTS]) >= len(recorded), 60.0, "the played service events")
    assert all(same_cdr(a, raw) for a, (_, raw, _) in zip(got[EVENTS], recorded, strict=True))
    assert player.popen.wait(timeout=60) == 0, player.log()


def _play_and_take(ros, bag, topics, msg_type=String, params=None):
    """Play `bag` paused, resume once every topic's reliable raw subscriber has matched the
    player's publisher; {topic: [bytes]} of what arrived."""
    got = {t: [] for t in topics}
    subs = [ros.node.create_subscription(msg_type, t, lambda data, t=t: got[t].append(data), RELIABLE,
                                         raw=True) for t in topics]
    player = ros.start("bag_player", {"bag": str(bag), "start_paused": True, **(params or {})})
    ros.spin_until(lambda: all(s.get_publisher_count() for s in subs), 60.0, "the player's publishers")
    ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request())
    ros.processes.remove(player)      # it ends when the bag is done: its exit code is checked
    return got, player


def test_a_rosbag2_bag_without_qos_is_played_reliable_byte_identical(ros):
    bag = ROSBAG2_DATA / "wbag"                      # 6,074 messages on 8 topics, no QoS recorded
    expected = read_mcap_files_with_rosbags(bag)
    got, player = _play_and_take(ros, bag, sorted(expected))
    total = sum(len(v) for v in expected.values())
    ros.spin_until(lambda: sum(len(v) for v in got.values()) >= total, 120.0, f"all {total} messages")
    assert player.popen.wait(timeout=30) == 0, player.log()
    for topic, messages in expected.items():
        recorded = [raw for _, raw, _ in sorted(messages, key=lambda m: m[0])]
        assert len(got[topic]) == len(recorded), topic
        assert all(same_cdr(a, b) for a, b in zip(got[topic], recorded, strict=True)), topic


def _playable(bag):
    """{topic: message class} of the bag's topics whose type is installed here (CDR ones)."""
    from arm_control.bag.definitions import UnknownTypeError
    from arm_control.ros.bag_qos import message_class
    out = {}
    with BagReader(str(bag)) as r:
        for topic, c in r.channels.items():
            try:
                if c.message_encoding == "cdr":
                    out[topic] = message_class(c.type)
            except UnknownTypeError:
                pass
    return out


# Every node publishes on these two: played under other names, so only the bag's messages count.
GRAPH_TOPICS = ("/rosout", "/parameter_events")


@pytest.mark.parametrize("bag", [b for b in rosbag2_test_bags() if b.name != "wbag"], ids=lambda p: p.name)
def test_each_rosbag2_bag_played_byte_identical_or_refused_in_one_line(ros, bag, tmp_path):
    expected = read_mcap_files_with_rosbags(bag)
    playable = _playable(bag)
    no_built_types = str(tmp_path / "no_types")      # not the user's `arm-bag types` prefix
    if not playable:            # test_msgs, example_interfaces: not installed on this machine
        player = ros.start("bag_player", {"bag": str(bag), "type_prefix": no_built_types})
        assert player.popen.wait(timeout=60) == 2
        ros.processes.remove(player)
        lines = [line for line in player.log().splitlines() if "cannot start" in line]
        assert "Traceback" not in player.log() and len(lines) == 1, player.log()
        assert f"nothing of {bag} can be played" in lines[0] and all(t in lines[0] for t in expected), lines
        return
    names = {t: "/replay" + t if t in GRAPH_TOPICS else t for t in playable}
    remap = [f"{t}:={names[t]}" for t in playable if names[t] != t]
    got = {t: [] for t in playable}
    subs = [ros.node.create_subscription(cls, names[t], lambda data, t=t: got[t].append(data), RELIABLE,
                                         raw=True) for t, cls in playable.items()]
    params = {"bag": str(bag), "start_paused": True, "rate": 5.0, "topics": sorted(playable),
              "type_prefix": no_built_types}
    if remap:
        params["remap"] = "[" + ", ".join(f"'{r}'" for r in remap) + "]"
    player = ros.start("bag_player", params)
    ros.spin_until(lambda: all(s.get_publisher_count() for s in subs), 60.0, "the player's publishers")
    ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request())
    ros.processes.remove(player)
    want = {t: [raw for _, raw, _ in sorted(expected.get(t, []), key=lambda m: m[0])] for t in playable}
    ros.spin_until(lambda: all(len(got[t]) >= len(want[t]) for t in playable), 120.0, "every played message")
    assert player.popen.wait(timeout=60) == 0, player.log()
    for t in playable:
        assert len(got[t]) == len(want[t]), t
        assert all(same_cdr(a, b) for a, b in zip(got[t], want[t], strict=True)), t


def test_player_offers_the_recorded_qos_in_full_and_reliable_for_mixed_offers(ros, tmp_path):
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, LivelinessPolicy

    from arm_control.bag import BagWriter, OfferedQoS
    from arm_control.ros.bag_qos import playback_qos
    kept = OfferedQoS(history="keep_last", depth=5, reliability="best_effort", durability="transient_local",
                      deadline={"sec": 1, "nsec": 500}, lifespan={"sec": 2, "nsec": 0},
                      liveliness="manual_by_topic", liveliness_lease_duration={"sec": 3, "nsec": 0})
    mixed = [OfferedQoS(history="keep_last", depth=10, reliability="best_effort"),
             OfferedQoS(history="keep_last", depth=10, reliability="reliable")]
    bag = tmp_path / "qos"
    with BagWriter(str(bag)) as w:
        w.add_topic("/kept", "std_msgs/msg/String", [kept])
        w.add_topic("/mixed", "std_msgs/msg/String", mixed)
        w.add_topic("/none", "std_msgs/msg/String", [])
        for i, topic in enumerate(("/kept", "/mixed", "/none")):
            w.write(topic, b"\x00\x01\x00\x00\x02\x00\x00\x00x\x00\x00\x00", 10**18 + i)
    assert playback_qos(mixed).reliability == ReliabilityPolicy.RELIABLE
    ros.start("bag_player", {"bag": str(bag), "start_paused": True})
    offered = {}

    def seen():
        for topic in ("/kept", "/mixed", "/none"):
            infos = ros.node.get_publishers_info_by_topic(topic)
            if infos:
                offered[topic] = infos[0].qos_profile
        return len(offered) == 3
    ros.spin_until(seen, 60.0, "the player's three publishers")
    q = offered["/kept"]
    assert q.reliability == ReliabilityPolicy.BEST_EFFORT and q.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert q.deadline == Duration(seconds=1, nanoseconds=500) and q.lifespan == Duration(seconds=2)
    assert q.liveliness == LivelinessPolicy.MANUAL_BY_TOPIC
    assert q.liveliness_lease_duration == Duration(seconds=3)
    for topic in ("/mixed", "/none"):           # rosbag2's default: reliable, volatile
        assert offered[topic].reliability == ReliabilityPolicy.RELIABLE, topic
        assert offered[topic].durability == DurabilityPolicy.VOLATILE, topic
