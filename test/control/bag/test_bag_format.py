"""The bag format without ROS: BagWriter -> files that rosbags and mcap_ros2 read on their own.

rosbags (a second, independent implementation of rosbag2's layout) opens every directory;
each channel's schema text alone decodes its messages; metadata.yaml follows rosbag2 Jazzy.
"""
import os

import pytest
import yaml
from bag_helpers import JOINT_STATE, decode_each_channel_alone, joint_state_cdr, read_with_rosbags, seqs
from mcap.reader import make_reader

from arm_control.bag import BagError, BagReader, BagWriter, OfferedQoS
from arm_control.bag.definitions import DELIMITER, UnknownTypeError, full_definition, msg_text, type_hash
from arm_control.bag.playback import PlaybackClock
from arm_control.bag.qos import profiles_from_yaml, qos_yaml
from arm_control.bag.recover import recover

LATCHED = OfferedQoS(history="keep_last", depth=1, reliability="reliable", durability="transient_local")


def write_bag(path, n=500, dt_ns=1_000_000, **options):
    with BagWriter(str(path), **options) as w:
        w.add_topic("/joint_states", JOINT_STATE, [OfferedQoS()])
        w.add_topic("/robot_description", "std_msgs/msg/String", [LATCHED])
        w.write("/robot_description", b"\x00\x01\x00\x00\x05\x00\x00\x00<r/>\x00\x00\x00\x00", 10**18)
        for i in range(n):
            w.write("/joint_states", joint_state_cdr(i), 10**18 + (i + 1) * dt_ns, 10**18 + i * dt_ns)
    return path


def test_every_message_decodes_with_rosbags_and_counts_match(tmp_path):
    bag = write_bag(tmp_path / "run")
    messages, connections = read_with_rosbags(bag)
    assert len(messages["/joint_states"]) == 500
    assert seqs(messages["/joint_states"]) == list(range(500))
    assert messages["/robot_description"][0][1].data == "<r/>"
    assert connections["/joint_states"].msgtype == JOINT_STATE
    assert decode_each_channel_alone(bag / "run_0.mcap") == {"/joint_states": 500, "/robot_description": 1}


def test_metadata_yaml_is_rosbag2_jazzy_version_9(tmp_path):
    bag = write_bag(tmp_path / "run")
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap" and info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == ["run_0.mcap"] and info["message_count"] == 501
    assert info["starting_time"]["nanoseconds_since_epoch"] == 10**18
    assert info["duration"]["nanoseconds"] == 500 * 1_000_000
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    latched = topics["/robot_description"]["topic_metadata"]
    assert latched["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert latched["offered_qos_profiles"][0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert latched["type_description_hash"] == type_hash("std_msgs/msg/String")
    assert topics["/joint_states"]["message_count"] == 500
    assert set(info) == {"version", "storage_identifier", "duration", "starting_time", "message_count",
                         "topics_with_message_count", "compression_format", "compression_mode",
                         "relative_file_paths", "files", "custom_data", "ros_distro"}


def test_mcap_file_has_ros2_profile_schemas_channels_and_rosbag2_record(tmp_path):
    bag = write_bag(tmp_path / "run")
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        schema = next(s for s in summary.schemas.values() if s.name == JOINT_STATE)
        channel = next(c for c in summary.channels.values() if c.topic == "/robot_description")
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert schema.encoding == "ros2msg"
    text = schema.data.decode()
    assert text.startswith(msg_text(JOINT_STATE))
    assert "\n" + DELIMITER + "MSG: std_msgs/Header\n" in text
    assert "\n" + DELIMITER + "MSG: builtin_interfaces/Time\n" in text
    assert channel.message_encoding == "cdr"
    assert profiles_from_yaml(channel.metadata["offered_qos_profiles"]) == [LATCHED]
    assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    serialized = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert serialized["version"] == 9 and serialized["message_count"] == 501


def test_schema_text_matches_rosbag2_layout_for_nested_types():
    # PoseStamped -> Header -> Time, Pose -> Point, Quaternion: each dependency once, depth first
    text = full_definition("geometry_msgs/msg/PoseStamped")
    names = [line[5:] for line in text.split("\n") if line.startswith("MSG: ")]
    assert names == ["geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
                     "std_msgs/Header", "builtin_interfaces/Time"]
    assert text.count(DELIMITER) == len(names)


def test_qos_yaml_round_trip_in_rosbag2_key_order():
    text = qos_yaml([LATCHED, OfferedQoS(reliability="best_effort")])
    assert text.splitlines()[0] == "- history: keep_last"
    keys = [line.strip().split(":")[0] for line in text.splitlines()[:12] if not line.startswith("    ")]
    assert keys[:5] == ["- history", "depth", "reliability", "durability", "deadline"]
    assert profiles_from_yaml(text) == [LATCHED, OfferedQoS(reliability="best_effort")]
    # version-8 bags wrote integer policies: still read
    assert profiles_from_yaml([{"history": 1, "depth": 5, "reliability": 1, "durability": 1}])[0] == \
        OfferedQoS(history="keep_last", depth=5, reliability="reliable", durability="transient_local")


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
def test_chunk_compression(tmp_path, compression):
    bag = write_bag(tmp_path / "c", n=2000, compression=compression)
    with BagReader(str(bag)) as r:
        assert r.compression == {compression}
    assert len(read_with_rosbags(bag)[0]["/joint_states"]) == 2000
    assert (bag / "c_0.mcap").stat().st_size < (write_bag(tmp_path / "n", n=2000) / "n_0.mcap").stat().st_size


@pytest.mark.parametrize("option", [{"max_bag_size": 60_000}, {"max_bag_duration": 0.1}])
def test_split_by_size_or_duration(tmp_path, option):
    bag = write_bag(tmp_path / "s", n=1000, chunk_size=8_000, **option)
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(info["files"]) >= 3
    assert info["relative_file_paths"] == [f"s_{i}.mcap" for i in range(len(info["files"]))]
    assert sum(f["message_count"] for f in info["files"]) == 1001
    messages, _ = read_with_rosbags(bag)
    assert seqs(messages["/joint_states"]) == list(range(1000))
    if "max_bag_duration" in option:
        assert all(f["duration"]["nanoseconds"] < 100_000_000 for f in info["files"])


def test_recover_keeps_every_complete_chunk(tmp_path):
    # A file cut anywhere inside chunk k keeps exactly the messages of chunks 0..k-1.
    bag = write_bag(tmp_path / "k", n=3000, chunk_size=20_000)
    path = bag / "k_0.mcap"
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    data = path.read_bytes()
    cut_chunk = chunks[len(chunks) // 2]
    cut = cut_chunk.chunk_start_offset + cut_chunk.chunk_length // 2
    with open(path, "rb") as f:
        reader = make_reader(f)
        expected = sum(1 for _, _, m in reader.iter_messages() if any(
            c.message_start_time <= m.log_time <= c.message_end_time
            and c.chunk_start_offset + c.chunk_length <= cut for c in chunks))
    path.write_bytes(data[:cut])
    (bag / "metadata.yaml").unlink()
    with pytest.raises(BagError, match="truncated.*recover"):
        BagReader(str(bag))
    [result], backup = recover(str(bag))
    assert backup == ""                              # there was no metadata.yaml to keep
    assert result.repaired and result.messages_kept == expected and result.bytes_dropped > 0
    messages, _ = read_with_rosbags(bag)
    assert sum(len(v) for v in messages.values()) == expected
    assert (bag / "k_0.mcap.damaged").read_bytes() == data[:cut]


def test_bad_input_clear_errors_nothing_overwritten(tmp_path):
    existing = tmp_path / "exists"
    existing.mkdir()
    (existing / "keep.txt").write_text("mine")
    with pytest.raises(BagError, match=str(existing) + ".*already exists"):
        BagWriter(str(existing))
    assert os.listdir(existing) == ["keep.txt"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(BagError, match="cannot create"):
        BagWriter(str(tmp_path / "file" / "bag"))
    foreign = tmp_path / "foreign.mcap"
    foreign.write_bytes(b"PK\x03\x04 definitely a zip file" * 10)
    with pytest.raises(BagError, match="foreign.mcap: not an MCAP file"):
        BagReader(str(foreign))
    with pytest.raises(BagError, match="no such bag"):
        BagReader(str(tmp_path / "missing"))
    w = BagWriter(str(tmp_path / "u"))
    with pytest.raises(UnknownTypeError, match="topic /mystery.*nonexistent_msgs/msg/Thing"):
        w.add_topic("/mystery", "nonexistent_msgs/msg/Thing")
    w.close()
    with pytest.raises(BagError, match="compression 'gzip'"):
        BagWriter(str(tmp_path / "g"), compression="gzip")


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_playback_schedule_rate_offset_pause_step():
    clock = FakeClock()
    s = PlaybackClock(bag_start_ns=5_000_000_000, rate=2.0, start_offset=1.0, now=clock)
    assert s.due(6_000_000_000) == pytest.approx(100.0)            # the offset point plays first
    assert s.due(8_000_000_000) == pytest.approx(101.0)            # 2 s of bag at rate 2
    clock.t = 100.5
    s.pause()
    clock.t = 110.0                                                # 9.5 s paused
    assert not s.take_step(7_000_000_000)                          # no step requested
    s.step()
    assert s.take_step(7_200_000_000)                              # schedule moves to the stepped one:
    assert s.due(7_200_000_000) == pytest.approx(100.5)            # it is the paused position now
    s.resume()
    assert s.due(8_000_000_000) == pytest.approx(110.4)
    with pytest.raises(ValueError, match="rate"):
        PlaybackClock(0, rate=0.0)


def test_cli_info_export_recover_and_errors(tmp_path, capsys):
    from arm_control.bag.cli import main
    bag = write_bag(tmp_path / "cli", n=100)
    assert main(["info", str(bag)]) == 0
    out = capsys.readouterr().out
    assert ("Topic: /joint_states | Type: sensor_msgs/msg/JointState | Count: 100 | "
            "Serialization Format: cdr") in out
    assert "Messages:          101" in out and "Duration:          0.100000000s" in out
    assert main(["info", str(bag), "--json"]) == 0
    import json
    assert json.loads(capsys.readouterr().out)["message_count"] == 101
    csv_path = tmp_path / "q.csv"
    assert main(["export", str(bag), "--topic", "/joint_states", "--fields",
                 "position[1],header.stamp.nanosec", "--output", str(csv_path)]) == 0
    rows = csv_path.read_text().splitlines()
    assert rows[0] == "log_time_ns,position[1],header.stamp.nanosec" and len(rows) == 101
    assert rows[5].split(",")[1:] == ["5.0", "4"]
    assert main(["export", str(bag), "--topic", "/joint_states", "--fields", "position", "--output",
                 str(csv_path)]) == 1                               # exists: not overwritten
    assert "already exists" in capsys.readouterr().err
    assert main(["export", str(bag), "--topic", "/nope", "--fields", "x",
                 "--output", str(tmp_path / "n.csv")]) == 1
    assert "no topic '/nope'" in capsys.readouterr().err and not (tmp_path / "n.csv").exists()
    assert main(["recover", str(bag)]) == 0
    assert "nothing needs recovery" in capsys.readouterr().out
    assert main(["info", str(tmp_path / "missing")]) == 1
    err = capsys.readouterr().err
    assert "missing" in err and "Traceback" not in err
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0 and "arm-bag export" in capsys.readouterr().out


def test_recover_leaves_a_complete_bag_untouched_and_backs_up_what_it_rewrites(tmp_path):
    import shutil
    bag = write_bag(tmp_path / "ok", n=200)
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    results, backup = recover(str(bag))
    assert backup is None and not any(r.repaired for r in results)
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before       # byte for byte, no new file
    # a stale metadata.yaml (one file more than it lists) is rewritten, the old one kept
    stale = (bag / "metadata.yaml").read_text()
    shutil.copy(bag / "ok_0.mcap", bag / "ok_1.mcap")
    results, backup = recover(str(bag))
    assert backup == str(bag / "metadata.yaml.bak") and (bag / "metadata.yaml.bak").read_text() == stale
    assert "ok_1.mcap" in (bag / "metadata.yaml").read_text()


def test_idl_only_type_gets_rosbag2s_ros2idl_schema(tmp_path, monkeypatch):
    from arm_control.bag import definitions
    share = tmp_path / "share"
    (share / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (share / "ament_index" / "resource_index" / "packages" / "idl_pkg").write_text("")
    (share / "idl_pkg" / "msg").mkdir(parents=True)
    outer = ('#include "idl_pkg/msg/Inner.idl"\n'
             "module idl_pkg { module msg { struct Outer { idl_pkg::msg::Inner a; }; }; };\n")
    inner = "module idl_pkg { module msg { struct Inner { double x; }; }; };\n"
    (share / "idl_pkg" / "msg" / "Outer.idl").write_text(outer)
    (share / "idl_pkg" / "msg" / "Inner.idl").write_text(inner)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    definitions.schema.cache_clear()
    try:
        encoding, text = definitions.schema("idl_pkg/msg/Outer")
    finally:
        definitions.schema.cache_clear()
    assert encoding == "ros2idl"
    assert text == (DELIMITER + "IDL: idl_pkg/msg/Outer\n" + outer
                    + "\n" + DELIMITER + "IDL: idl_pkg/msg/Inner\n" + inner)
