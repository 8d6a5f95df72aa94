"""A recording stopped at any moment of its start-up: SIGINT or SIGTERM to bag_recorder, or
`arm_bringup --record D --duration 1|2|3`, leaves either a complete, readable bag with its
metadata.yaml, or no bag and a non-zero exit with one line saying why; never exit 0 beside a
broken bag, never a Python traceback. Delays are wall-clock on purpose: the moment of the stop
is what is varied (on a loaded machine the same delay falls into an earlier phase)."""
import os
import signal
import time

import pytest
from bag_helpers import read_with_rosbags

from arm_control.bag import BagReader


def recorder_traceback(log):
    """A traceback of the recorder or its writer process (bringup's log holds every node's: a
    node other than the recorder stopped while Python imports its modules prints one, see
    the report of issue 21)."""
    blocks = log.split("Traceback (most recent call last):")[1:]
    return any(marker in block.split("\n\n")[0] for block in blocks
               for marker in ("bin/bag_recorder", "arm_control/bag/", "nodes/bag_recorder", "bag_writer"))


def judge(code, bag, log, own_log=True):
    """'complete' or 'no bag' when the outcome is one of the two allowed ones; fails otherwise."""
    assert not (("Traceback" in log) if own_log else recorder_traceback(log)), log
    assert code is not None, "the process did not end"
    if not bag.exists():
        assert code != 0, f"exit 0 and no bag:\n{log}"
        return "no bag"
    assert (bag / "metadata.yaml").exists(), f"a bag without metadata.yaml (exit {code}):\n{log}"
    with BagReader(str(bag)) as r:
        count = r.message_count
    assert sum(len(v) for v in read_with_rosbags(bag)[0].values()) == count
    return "complete"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
@pytest.mark.parametrize("delay", [0.3, 1.0, 2.0, 3.0])
def test_recorder_stopped_during_start_up(ros, tmp_path, sig, delay):
    bag = tmp_path / "bag"
    rec = ros.start("bag_recorder", {"output": str(bag)})
    time.sleep(delay)
    rec.popen.send_signal(sig)
    code = rec.popen.wait(timeout=60)
    ros.processes.remove(rec)
    log = rec.log()
    outcome = judge(code, bag, log)
    if outcome == "no bag":
        lines = [line for line in log.splitlines() if "bag_recorder" in line and "start-up" in line]
        assert len(lines) == 1 and sig.name in lines[0], log
        assert code == 128 + sig
    print(f"{sig.name} after {delay} s: exit {code}, {outcome}")


@pytest.mark.parametrize("duration", [1, 2, 3])
def test_bringup_record_with_a_short_duration_never_exits_0_beside_a_broken_bag(ros, tmp_path, robot_path,
                                                                              duration):
    bag = tmp_path / "run"
    proc = ros.start("arm_bringup", args=["--nodes", "sim_driver", "--robot", robot_path("planar_3r"),
                                          "--record", str(bag), "--duration", str(duration)])
    code = proc.popen.wait(timeout=90)
    ros.processes.remove(proc)
    log = proc.log()
    outcome = judge(code, bag, log, own_log=False)
    if code != 0:        # bringup says which node did not stop cleanly
        assert "stopped with code" in log and ("bag_recorder" in log or "sim_driver" in log), log
    print(f"--duration {duration}: exit {code}, {outcome}")
    assert os.path.exists(tmp_path)
