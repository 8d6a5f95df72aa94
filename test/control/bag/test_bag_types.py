"""Bags whose message types are not installed (9 of rosbag2's 14 test bags use test_msgs,
example_interfaces, rosbag2_interfaces): the player names them in one line and exits 2, plays
the rest when asked (skip_missing_types), and `arm-bag types` rebuilds them from the
definitions the bag carries, after which the player replays them byte-identical."""
import json
import os
import pathlib
import subprocess
import sys

from bag_helpers import read_mcap_files_with_rosbags, reliable_qos, rosbag2_test_bags, same_cdr
from std_srvs.srv import Trigger

from arm_control.bag import BagReader
from arm_control.bag.interface_packages import build_order, packages_for

LISTENER = str(pathlib.Path(__file__).resolve().parents[2] / "bag_listener.py")
ARM_BAG = os.path.join(os.path.dirname(sys.executable), "arm-bag")
RELIABLE = reliable_qos()
DATA = {b.name: b for b in rosbag2_test_bags()}


def test_the_packages_rebuilt_from_rosbag2s_bags_hold_their_definitions():
    channels = [c for bag in DATA.values() for c in BagReader(str(bag)).channels.values()]
    installed = {"builtin_interfaces", "service_msgs", "rcl_interfaces", "std_msgs"}
    missing = [c for c in channels if c.type.split("/")[0] not in installed]
    packages, refused = packages_for(missing, installed.__contains__)
    assert refused == {}
    assert {n: sorted(p.files) for n, p in packages.items()} == {
        "example_interfaces": ["srv/AddTwoInts.srv"],
        "rosbag2_interfaces": ["msg/WriteSplitEvent.msg"],
        "test_msgs": ["msg/Arrays.msg", "msg/BasicTypes.msg", "msg/Constants.msg", "msg/Defaults.msg",
                      "msg/Empty.msg", "msg/Strings.msg", "srv/BasicTypes.srv"]}
    test_msgs = packages["test_msgs"]
    assert test_msgs.files["msg/Empty.msg"] == "" and "---" in test_msgs.files["srv/BasicTypes.srv"]
    assert test_msgs.files["msg/Arrays.msg"].startswith("# Arrays of different types\nbool[3] bool_values\n")
    assert test_msgs.dependencies == {"builtin_interfaces", "service_msgs"}
    assert build_order(packages) == ["example_interfaces", "rosbag2_interfaces", "test_msgs"]


def test_player_names_missing_types_in_one_line_and_plays_the_rest_when_asked(ros, tmp_path):
    bag = DATA["topics_and_services.mcap"]
    no_types = str(tmp_path / "no_types")
    player = ros.start("bag_player", {"bag": str(bag), "type_prefix": no_types})
    assert player.popen.wait(timeout=60) == 2
    ros.processes.remove(player)
    lines = [line for line in player.log().splitlines() if "cannot start" in line]
    assert len(lines) == 1 and "Traceback" not in player.log(), player.log()
    assert ("example_interfaces/srv/AddTwoInts_Event is not installed (/add_two_ints/_service_event, "
            "/add_two_ints2/_service_event)") in lines[0]
    assert "rosbag2_interfaces/msg/WriteSplitEvent is not installed (/events/write_split)" in lines[0]
    assert f"arm-bag types {bag}" in lines[0] and "skip_missing_types:=true" in lines[0]

    from rcl_interfaces.msg import Log, ParameterEvent
    expected = read_mcap_files_with_rosbags(bag)
    got = {"/rosout": [], "/parameter_events": []}
    classes = {"/rosout": Log, "/parameter_events": ParameterEvent}
    subs = [ros.node.create_subscription(cls, "/replay" + t, lambda d, t=t: got[t].append(d), RELIABLE,
                                         raw=True) for t, cls in classes.items()]
    player = ros.start("bag_player", {"bag": str(bag), "type_prefix": no_types, "skip_missing_types": True,
                                      "start_paused": True,
                                      "remap": "['/rosout:=/replay/rosout', "
                                               "'/parameter_events:=/replay/parameter_events']"})
    ros.spin_until(lambda: all(s.get_publisher_count() for s in subs), 60.0, "the player's publishers")
    ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request())
    ros.processes.remove(player)
    want = {t: [raw for _, raw, _ in sorted(expected.get(t, []), key=lambda m: m[0])] for t in got}
    assert len(want["/parameter_events"]) == 7          # /rosout: a channel without messages
    ros.spin_until(lambda: all(len(got[t]) >= len(want[t]) for t in got), 60.0, "the playable messages")
    assert player.popen.wait(timeout=60) == 0, player.log()
    assert "skipping them: 3 topic(s) cannot be played" in player.log()
    for t in got:
        assert len(got[t]) == len(want[t]) and all(map(same_cdr, got[t], want[t])), t


def test_arm_bag_types_builds_them_and_the_player_replays_them_byte_identical(ros, tmp_path):
    bag = DATA["only_services.mcap"]        # example_interfaces/srv/AddTwoInts_Event: one package
    prefix = tmp_path / "types"
    built = subprocess.run([ARM_BAG, "types", str(bag), "--prefix", str(prefix)], capture_output=True,
                           text=True, timeout=600)
    assert built.returncode == 0, built.stdout + built.stderr
    assert ("built example_interfaces/srv/AddTwoInts_Event (example_interfaces): its type hash is the "
            "recorded one") in built.stdout
    again = subprocess.run([ARM_BAG, "types", str(bag), "--prefix", str(prefix)], capture_output=True,
                           text=True, timeout=600, env=dict(os.environ, ARM_BAG_TYPES=str(prefix)))
    assert again.returncode == 0 and "nothing to build" in again.stdout, again.stdout + again.stderr

    # the subscriber in a process of its own: this one must not load the rebuilt types
    topic = "/add_two_ints/_service_event"
    want = [raw for _, raw, _ in sorted(read_mcap_files_with_rosbags(bag)[topic], key=lambda m: m[0])]
    out = tmp_path / "got.json"
    listener = ros.start("python", args=[LISTENER, "--prefix", str(prefix), "--type",
                                         "example_interfaces/srv/AddTwoInts_Event", "--topic", topic,
                                         "--count", str(len(want)), "--out", str(out)])
    # Looping: the listener seeing the player's writer does not mean the writer has matched the
    # listener yet (discovery is one-sided), and what a writer sends before that is lost to the
    # reader; so the bag plays round and round and any len(want) messages in a row must be the
    # bag's, in its order, from some message on (a rotation of it), each byte-identical.
    player = ros.start("bag_player", {"bag": str(bag), "type_prefix": str(prefix), "topics": [topic],
                                      "start_paused": True, "loop": True})
    ros.spin_until(out.exists, 120.0, "the listener to match the player's publisher")
    ros.call(ros.node.create_client(Trigger, "/bag_player/resume"), Trigger.Request())
    ros.processes.remove(listener)
    assert listener.popen.wait(timeout=180) == 0, listener.log()
    assert player.stop() == 0, player.log()
    ros.processes.remove(player)
    got = [bytes.fromhex(h) for h in json.loads(out.read_text())["messages"]]
    assert len(want) > 0 and len(got) == len(want)
    assert any(all(map(same_cdr, got, want[k:] + want[:k])) for k in range(len(want))), \
        "the messages received are not the bag's, in its order"
