"""Shared pytest fixtures: `ros` starts real node processes on an isolated DDS domain."""
import os
import sys

import pytest
from robot_samples import ROBOTS, write_station_robot

# ament_index_python needs the venv prefix to find interface packages; ./arm sets it, and this
# makes a bare `python -m pytest` from the venv work too.
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    report = yield
    setattr(item, "rep_" + report.when, report)
    return report


@pytest.fixture
def ros(request, tmp_path):
    """A RosGraph: start node processes, wait for their interfaces, always stop them.

    At teardown every node still running gets SIGINT and must exit with code 0 (a node that
    crashes or hangs while stopping fails the test); a node that died during the test fails it
    too, unless the test waited for that exit itself (``proc.popen.wait()``) and judged the code.
    """
    from ros_harness import RosGraph, pick_domain_id

    graph = RosGraph(pick_domain_id(), str(tmp_path))
    try:
        yield graph
    finally:
        failed = any(getattr(request.node, "rep_" + w, None) is not None
                     and getattr(request.node, "rep_" + w).failed for w in ("setup", "call"))
        unclean = graph.close()
        if failed:
            print("\n===== node logs =====\n" + graph.logs())
    if unclean:
        pytest.fail("unclean node exit at shutdown:\n" + "\n\n".join(unclean), pytrace=False)


@pytest.fixture
def robot_path():
    return lambda name: str(ROBOTS / f"{name}.yaml")


@pytest.fixture
def station_robot_path(tmp_path):
    """The PUMA 560 with a non-identity station and tool rotation (robot_samples.S_B_T, N_T_T)."""
    return write_station_robot(tmp_path)


@pytest.fixture(params=["modified", "standard", "urdf"])
def odd(request):
    """Each made-up chain of odd_chains.py in turn: modified DH, standard DH, URDF."""
    from odd_chains import odd_dh, odd_urdf
    return odd_urdf() if request.param == "urdf" else odd_dh(request.param)
