"""Bad input to the bag nodes: a clear error naming the path or topic, nothing overwritten, no
crash (exit code 2 at start-up; an unknown topic type is skipped with an error, the rest recorded)."""
import os
import shutil
import sys

from bag_helpers import joint_state_cdr, read_with_rosbags, run_traffic, start_recorder, stop

from arm_control.bag import BagWriter, OfferedQoS


def exit_code_and_log(proc, timeout=30):
    return proc.popen.wait(timeout=timeout), proc.log()


def test_recorder_refuses_an_existing_or_unwritable_output(ros, tmp_path):
    existing = tmp_path / "exists"
    existing.mkdir()
    (existing / "metadata.yaml").write_text("somebody else's bag")
    code, log = exit_code_and_log(start_recorder(ros, existing))
    assert code == 2 and f"parameter 'output': {existing} already exists (a directory)" in log
    assert "Traceback" not in log
    assert os.listdir(existing) == ["metadata.yaml"]
    assert (existing / "metadata.yaml").read_text() == "somebody else's bag"
    (tmp_path / "a_file").write_text("x")
    code, log = exit_code_and_log(start_recorder(ros, tmp_path / "a_file" / "bag"))
    assert code == 2 and "a_file/bag: cannot create the bag directory" in log and "Traceback" not in log


def test_player_refuses_truncated_foreign_and_missing_files(ros, tmp_path):
    with BagWriter(str(tmp_path / "good")) as w:
        w.add_topic("/joint_states", "sensor_msgs/msg/JointState", [OfferedQoS()])
        for i in range(2000):
            w.write("/joint_states", joint_state_cdr(i), 10**18 + i * 10**6)
    data = (tmp_path / "good" / "good_0.mcap").read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    (tmp_path / "foreign.mcap").write_bytes(b"\x7fELF" + bytes(300))
    cases = {tmp_path / "cut.mcap": "truncated MCAP file", tmp_path / "foreign.mcap": "not an MCAP file",
             tmp_path / "nothing": "no such bag"}
    for path, reason in cases.items():
        code, log = exit_code_and_log(ros.start("bag_player", {"bag": str(path)}))
        assert code == 2 and f"{path}: {reason}" in log and "Traceback" not in log, log
    code, log = exit_code_and_log(ros.start("bag_player", {"bag": str(tmp_path / "good"),
                                                           "topics": ["/not_there"]}))
    assert code == 2 and "/not_there not in the bag" in log and "Traceback" not in log


def test_recorder_skips_a_topic_of_unknown_type_and_records_the_rest(ros, tmp_path):
    # The recorder runs in a prefix without geometry_msgs' definitions: those topics have an
    # unknown type for it (as a custom type from another workspace would).
    prefix = tmp_path / "prefix"
    (prefix / "share").mkdir(parents=True)
    os.symlink(os.path.join(sys.prefix, "lib"), prefix / "lib")
    for name in os.listdir(os.path.join(sys.prefix, "share")):
        if name != "geometry_msgs":
            os.symlink(os.path.join(sys.prefix, "share", name), prefix / "share" / name)
    env = ros.env
    ros.env = dict(env, AMENT_PREFIX_PATH=str(prefix))
    rec = start_recorder(ros, tmp_path / "bag")
    ros.env = env
    sent = run_traffic(ros, tmp_path, duration=0.5, topics=["/joint_states", "/tool_pose"], wait=8.0)
    assert rec.alive()
    assert stop(rec) == 0
    log = rec.log()
    assert "not recording /tool_pose" in log and "geometry_msgs/msg/PoseStamped" in log
    messages, _ = read_with_rosbags(tmp_path / "bag")
    assert len(messages["/joint_states"]) == sent["/joint_states"] and "/tool_pose" not in messages
    shutil.rmtree(prefix)
