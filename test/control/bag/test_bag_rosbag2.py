"""rosbag2's own Jazzy test bags (written by real rosbag2, test/data/rosbag2) read as rosbags reads
them: the same messages per topic, the same nanosecond log times, the same bytes and values."""
import pytest
from bag_helpers import octets_alike, plain, read_mcap_files_with_rosbags, rosbag2_test_bags

from arm_control.bag import BagError, BagReader
from arm_control.bag.cli import main
from arm_control.bag.decoding import decoder

BAGS = rosbag2_test_bags()


def test_every_mcap_bag_of_rosbag2s_jazzy_test_resources_is_here():
    # 14 bag units: the 13 of the issue, and rosbag2_transport's copies of convert_a/b under
    # their other names (rewriter_a/b), whose metadata.yaml differ
    assert len(BAGS) == 14, BAGS


@pytest.mark.parametrize("bag", BAGS, ids=lambda p: p.name)
def test_rosbag2_bag_reads_as_rosbags_reads_it(bag):
    expected = read_mcap_files_with_rosbags(bag)
    with BagReader(str(bag)) as r:
        got = {}
        for topic, data, log_ns, _ in r.messages():
            got.setdefault(topic, []).append((log_ns, data))
        channels = dict(r.channels)
    assert {t: len(m) for t, m in got.items()} == {t: len(m) for t, m in expected.items()}
    assert sum(len(m) for m in got.values()) > 0
    decoded_topics = 0
    for topic, messages in expected.items():
        # the same order too: log time, equal times in file order (rosbag2 reads file by file)
        assert got[topic] == [(s, raw) for s, raw, _ in sorted(messages, key=lambda m: m[0])], topic
        c = channels[topic]
        if c.message_encoding != "cdr":
            continue
        decode = decoder(topic, c.type, c.message_encoding, c.schema_encoding, c.schema_text)
        by_bytes = {raw: value for _, raw, value in messages}
        for _, raw in got[topic]:
            assert octets_alike(plain(decode(raw)), plain(by_bytes[raw])), (topic, plain(decode(raw)))
        decoded_topics += 1
    assert decoded_topics or all(c.message_encoding != "cdr" for c in channels.values())


def test_a_bag_in_an_unknown_serialization_format_is_refused_in_one_line(tmp_path, capsys):
    bag = next(b for b in BAGS if b.name == "wrong_rmw_test")
    with BagReader(str(bag)) as r:
        c = r.channels["/test_topic"]
    with pytest.raises(BagError, match="serialization format 'wrong_format'"):
        decoder("/test_topic", c.type, c.message_encoding, c.schema_encoding, c.schema_text)
    assert main(["export", str(bag), "--topic", "/test_topic", "--fields", "int8_value",
                 "--output", str(tmp_path / "x.csv")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "wrong_format" in err and "Traceback" not in err
    assert not (tmp_path / "x.csv").exists()


def test_info_lists_services_apart_with_the_recorded_distro_and_times(capsys):
    bag = next(b for b in BAGS if b.name == "bag_with_topics_and_service_events")
    assert main(["info", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "Service:           2\n" in out
    assert ("Service information: Service: /test_service1 | Type: test_msgs/srv/BasicTypes | "
            "Event Count: 4 | Serialization Format: cdr") in out
    assert "Topic: /test_service" not in out and "Messages:          2\n" in out
    assert "Duration:          0.070653944s" in out        # metadata.yaml's, to the nanosecond
    assert "(1699345836.270074454)" in out
    assert main(["info", str(next(b for b in BAGS if b.name == "only_services.mcap"))]) == 0
    assert "ROS Distro:        rolling\n" in capsys.readouterr().out    # as that file records it


def test_service_event_export_has_integer_ns_and_full_sequences(tmp_path, capsys):
    bag = next(b for b in BAGS if b.name == "only_services.mcap")
    out = tmp_path / "events.csv"
    assert main(["export", str(bag), "--topic", "/add_two_ints/_service_event", "--fields",
                 "info.event_type,request[0].a,response[0].sum,request", "--output", str(out)]) == 1
    assert "is a message" in capsys.readouterr().err
    assert main(["export", str(bag), "--topic", "/add_two_ints/_service_event", "--fields",
                 "info.event_type,request[0].a,request[0].b,response[0].sum", "--output", str(out)]) == 0
    rows = [line.split(",") for line in out.read_text().splitlines()]
    expected = read_mcap_files_with_rosbags(bag)["/add_two_ints/_service_event"]
    assert rows[0] == ["log_time_ns", "info.event_type", "request[0].a", "request[0].b", "response[0].sum"]
    assert [int(r[0]) for r in rows[1:]] == [stamp for stamp, _, _ in expected]
    for row, (_, _, event) in zip(rows[1:], expected, strict=True):
        assert row[2:4] == ([str(event.request[0].a), str(event.request[0].b)] if event.request else ["", ""])
        assert row[4] == (str(event.response[0].sum) if event.response else "")


@pytest.mark.parametrize("bag", [b for b in BAGS if b.is_dir() and (b / "metadata.yaml").exists()],
                         ids=lambda p: p.name)
def test_recover_leaves_rosbag2s_complete_bags_byte_identical(bag, tmp_path, capsys):
    import shutil
    copy = tmp_path / bag.name
    shutil.copytree(bag, copy)
    before = {p.name: p.read_bytes() for p in copy.iterdir()}
    assert main(["recover", str(copy)]) == 0
    assert "nothing needs recovery" in capsys.readouterr().out
    assert {p.name: p.read_bytes() for p in copy.iterdir()} == before
