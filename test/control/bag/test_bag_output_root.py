"""The recorder writes where it was told and nowhere else (issue 22, exposure): `output` under
`output_root`, no '..', no symlink out of the root, nothing existing overwritten; each refusal
is exit 2 with one line naming the parameter, and nothing is created. On real bag_recorder
processes; the rule itself also as a pure function (arm_control.bag.output_path)."""
import os

import pytest
from bag_helpers import read_with_rosbags, run_traffic, start_recorder, stop
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

from arm_control.bag.output_path import bag_output_path


def refusal(ros, output, output_root):
    """Exit code and log of a recorder that is expected to refuse its output and end."""
    rec = start_recorder(ros, output, output_root=output_root)
    code, log = rec.popen.wait(timeout=30), rec.log()
    ros.processes.remove(rec)       # it ended as expected: not a process that died meanwhile
    return code, log


def tree(path):
    return sorted(os.path.relpath(os.path.join(d, n), path) for d, dirs, files in os.walk(path)
                  for n in dirs + files)


@pytest.fixture
def places(tmp_path):
    """root/ (the recorder's bound) with a symlink out of it, outside/ beside it."""
    root, outside = tmp_path / "root", tmp_path / "outside"
    root.mkdir()
    outside.mkdir()
    (root / "escape").symlink_to(outside)                 # a directory link out of the root
    (root / "dangling").symlink_to(outside / "not_yet")   # a link whose target does not exist
    (root / "old_bag").mkdir()
    (root / "old_bag" / "metadata.yaml").write_text("an earlier recording")
    return root, outside


def test_the_rule_as_a_pure_function(places, tmp_path):
    root, outside = places
    assert bag_output_path("run1", str(root)) == str(root / "run1")
    assert bag_output_path(str(root / "a" / "run2"), str(root)) == str(root / "a" / "run2")
    assert bag_output_path("run3", "", cwd=str(outside)) == str(outside / "run3")
    assert bag_output_path("", str(root)).startswith(str(root / "bag_"))
    refusals = {
        "../outside/run": "contains '..'",
        "a/../../outside/run": "contains '..'",
        str(outside / "run"): "outside output_root",
        "escape/run": "through a symlink",
        "dangling": "already exists (a symlink)",
        "old_bag": "already exists (a directory)",
        ".": "already exists (a directory)",
    }
    for output, reason in refusals.items():
        with pytest.raises(ValueError, match=r"parameter 'output': .*" + reason.replace("(", r"\(")
                           .replace(")", r"\)")):
            bag_output_path(output, str(root))
    with pytest.raises(ValueError, match="parameter 'output_root': .* is not an existing directory"):
        bag_output_path("run", str(tmp_path / "no_such_root"))
    assert tree(outside) == [] and (root / "old_bag" / "metadata.yaml").read_text() == "an earlier recording"


def test_recorder_records_inside_its_root_and_refuses_every_way_out(ros, places, tmp_path):
    root, outside = places
    before = tree(root), tree(outside)
    cases = {"../outside/run": "contains '..'", str(outside / "run"): "is outside output_root",
             "escape/run": f"is outside output_root {root} (through a symlink it is {outside / 'run'})",
             "dangling": "already exists (a symlink)", "old_bag": "already exists (a directory)"}
    for output, reason in cases.items():
        code, log = refusal(ros, output, str(root))
        assert code == 2, log
        lines = [line for line in log.splitlines() if "cannot start" in line]
        assert len(lines) == 1 and "parameter 'output'" in lines[0] and reason in lines[0], log
        assert "Traceback" not in log
    code, log = refusal(ros, "run", str(tmp_path / "missing"))
    assert code == 2 and "parameter 'output_root'" in log, log
    assert (tree(root), tree(outside)) == before, "a refused recording created something"
    assert (root / "old_bag" / "metadata.yaml").read_text() == "an earlier recording"

    rec = start_recorder(ros, "runs/inside", output_root=str(root))
    sent = run_traffic(ros, tmp_path, duration=0.3, topics=["/joint_states"], wait=8.0)
    # output and output_root are read-only: a SetParameters call cannot move the recording
    client = ros.node.create_client(SetParameters, "/bag_recorder/set_parameters")
    ros.wait_for_service(client)
    text = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=str(outside / "moved"))
    results = ros.call(client, SetParameters.Request(parameters=[
        ParameterMsg(name="output", value=text), ParameterMsg(name="output_root", value=text)])).results
    assert [r.successful for r in results] == [False, False] and all("read-only" in r.reason for r in results)
    assert stop(rec) == 0, rec.log()
    messages, _ = read_with_rosbags(root / "runs" / "inside")
    assert len(messages["/joint_states"]) == sent["/joint_states"]
    assert tree(outside) == []
