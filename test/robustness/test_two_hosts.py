"""Two hosts (issue 22): the suite split across two network namespaces joined by a veth pair
works over DDS; cutting the link brakes the driver on its command timeout and holds the arm;
healing it recovers without a restart. Skipped, with the reason, where `ip netns add` is not
allowed. Figures go to docs/robustness.md.

hostA: sim_driver (effort, real time: the timeout is about wall-clock silence) and a probe
(netns_probe.py: JSON lines of /sim_driver/status, /arm_controller/status, /joint_states and
/joint_commands, stamped with CLOCK_MONOTONIC, which this process shares). hostB: arm_controller
and a goal sender (netns_goal.py), so the arm moves when the link goes. Two cuts: `link` (hostA's
end down, a cable pulled) and `loss` (every packet dropped, carrier kept, a dead switch).
"""
import os
import sys
import time

import numpy as np
import pytest
from netns_rig import VENV_BIN, NsProcess, TwoHosts, dds_env, netns_unavailable, ros_arguments
from robot_samples import ROBOTS
from ros_harness import pick_domain_id
from service_probes import write_fault

HERE = os.path.dirname(os.path.abspath(__file__))
PUMA = str(ROBOTS / "puma560.yaml")
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]
FAR = [0.8, -0.9, 0.7, 0.5, 0.8, 0.6]     # a one-point goal over MOVE s: moving when the link is cut
MOVE = 6.0
# s. 0.3 s held at 100 Hz in 16 prototype runs at load 1-3; a loaded CI machine stalls the
# controller longer while it takes a goal (test_closed_loop_safety.py), so 0.5 s here.
COMMAND_TIMEOUT = 0.5
CUT = 3.0                                 # s the link stays cut
FIGURES = {}                              # cut -> rows of docs/robustness.md


@pytest.fixture(scope="module")
def namespaces_allowed():
    why = netns_unavailable()
    if why:
        pytest.skip(why)


def driver_status(probe, t0=-1e18):
    return [e for e in probe.select("status", t0=t0) if e["name"] == "sim_driver"]


@pytest.mark.parametrize("cut", ["link", "loss"])
def test_a_cut_link_brakes_the_driver_and_a_healed_one_recovers_without_restarts(namespaces_allowed, tmp_path,
                                                                                  cut):
    hosts, processes = TwoHosts(), []
    env = dds_env(pick_domain_id())
    try:
        def start(ns, name, argv, lines=False):
            processes.append(NsProcess(ns, name, argv, env, str(tmp_path), lines))
            return processes[-1]
        probe = start(hosts.a, "probe", [sys.executable, os.path.join(HERE, "netns_probe.py")], lines=True)
        driver = start(hosts.a, "sim_driver", [os.path.join(VENV_BIN, "sim_driver"), *ros_arguments(
            {"robot": PUMA, "command_interface": "effort", "time_mode": "realtime", "publish_rate": 100.0,
             "physics_rate": 1000.0, "command_timeout": COMMAND_TIMEOUT, "initial_positions": Q0})])
        arguments = ros_arguments({"robot": PUMA, "command_interface": "effort"})
        controller = start(hosts.b, "arm_controller", [os.path.join(VENV_BIN, "arm_controller"), *arguments])
        nodes = (driver, controller)
        t_start = time.monotonic()
        # Across the link: the controller answers the driver's states, its commands come back.
        probe.wait_for(lambda e: e["ev"] == "cmd", 120.0, "a /joint_commands from hostB in hostA", nodes)
        probe.wait_for(lambda e: e["ev"] == "status" and e["name"] == "arm_controller", 30.0,
                       "the controller's ~/status (from hostB) in hostA", nodes)
        up = probe.select("cmd")[0]["t"] - t_start
        rx0, tx0 = hosts.counters()
        goal = start(hosts.b, "goal", [sys.executable, os.path.join(HERE, "netns_goal.py"), "--positions",
                                       ",".join(map(str, FAR)), "--duration", str(MOVE)], lines=True)
        accepted = goal.wait_for(lambda e: e["ev"] in ("accepted", "error"), 60.0, "the goal", nodes)
        assert accepted.get("accepted"), accepted
        probe.wait_for(lambda e: e["ev"] == "state" and e["t"] > accepted["t"]
                       and max(map(abs, e["qd"])) > 0.1, 30.0, "the arm to move", nodes)
        rx1, tx1 = hosts.counters()
        assert rx1 - rx0 > 50 and tx1 - tx0 > 50, f"no traffic on the veth: rx {rx1 - rx0}, tx {tx1 - tx0}"

        # Cut: the driver brakes on its timeout; no command crosses; the arm stops and holds.
        t0 = time.monotonic()
        how = hosts.cut(cut)
        t_cut = time.monotonic()
        at_cut = probe.select("state", t1=t_cut)[-1]
        braked = probe.wait_for(lambda e: e["ev"] == "status" and e["name"] == "sim_driver" and e["t"] > t0
                                and e["brake"] == "command timeout", 10.0 + COMMAND_TIMEOUT,
                                "the driver to brake on its command timeout", nodes)
        last_command = max(e["t"] for e in probe.select("cmd", t1=braked["t"]))
        while time.monotonic() < t_cut + CUT:
            assert all(p.alive() for p in nodes), "a node died during the cut"
            time.sleep(0.1)
        during = probe.select("cmd", t0=braked["t"], t1=time.monotonic())
        assert not during, f"commands crossed the cut link ({how}): {during[:3]}"
        hold = probe.select("state", t0=braked["t"], t1=time.monotonic())
        stopped = next((e for e in hold if not any(e["qd"])), None)
        assert stopped is not None, "the arm did not stop while braked"
        held = [e for e in hold if e["t"] >= stopped["t"]]
        drift = max(np.abs(np.array(e["q"]) - stopped["q"]).max() for e in held)
        assert drift == 0.0 and all(not any(e["effort"]) for e in held), "the brakes hold exactly, no effort"

        # Heal: commands again from the same processes. A command is fresh when it answers a state
        # published after the heal (its stamp is that state's: the driver's wall clock); reliable
        # writers also resend what the cut held back, stale (counted, docs/robustness.md).
        pids = [p.popen.pid for p in nodes]
        t1, w1 = time.monotonic(), time.time()
        hosts.heal(cut)
        fresh = probe.wait_for(lambda e: e["ev"] == "cmd" and e["t"] > t1 and e["stamp"] >= w1, 60.0,
                               "a fresh command after the heal", nodes)
        running = probe.wait_for(lambda e: e["ev"] == "status" and e["name"] == "sim_driver"
                                 and e["t"] >= t1 and e["message"] == "running", 30.0,
                                 "the driver running after the heal", nodes)
        stale = probe.select("cmd", t0=t1, t1=fresh["t"] - 1e-9)
        before_fresh = probe.select("state", t0=t1, t1=fresh["t"])
        stale_motion = max((np.abs(np.array(e["q"]) - stopped["q"]).max() for e in before_fresh), default=0.0)
        result = goal.wait_for(lambda e: e["ev"] == "result", 30.0, "the goal's result", nodes)
        n = len(probe.select("cmd"))
        probe.wait_for(lambda e: e["ev"] == "cmd" and e["n"] > n + 100, 30.0, "100 commands more", nodes)
        assert driver_status(probe)[-1]["message"] == "running", driver_status(probe)[-1]
        assert [p.popen.pid for p in nodes] == pids and all(p.alive() for p in nodes), "a node restarted"
        controller_said = [e["message"] for e in probe.select("status", t0=t1)
                           if e["name"] == "arm_controller"]
    finally:
        codes = {p.name: p.stop() for p in reversed(processes)}
        hosts.close()
    assert codes["sim_driver"] == 0 and codes["arm_controller"] == 0, codes
    figures = [
        ("start-up to the first command across the link", "DDS over the veth", f"{up:.2f} s"),
        ("the cut", "", how),
        ("speed at the cut", "moving", f"{max(map(abs, at_cut['qd'])):.3f} rad/s"),
        ("last command to the braked status", f"the command timeout, {COMMAND_TIMEOUT:g} s",
         f"{braked['t'] - last_command:.3f} s"),
        ("cut to the braked status", "at most the timeout", f"{braked['t'] - t_cut:.3f} s"),
        ("braked to at rest", "the brakes stop it", f"{stopped['t'] - braked['t']:.3f} s"),
        ("drift while braked", "0, no effort", f"{drift:.1e} rad over {held[-1]['t'] - stopped['t']:.2f} s"),
        ("heal to the first fresh command", "recovers, same processes", f"{fresh['t'] - t1:.3f} s"),
        ("heal to the driver running", "brake released by the first command", f"{running['t'] - t1:.3f} s"),
        ("stale commands replayed before the fresh one", "none wanted: a known defect (below)",
         f"{len(stale)}, the arm moved {stale_motion:.3f} rad"),
        ("the goal running at the cut", "aborted by the controller's watchdog",
         f"error {result['error_code']}: {result['error_string']}"),
        ("arm_controller ~/status after the heal", "running again", " → ".join(controller_said[:4])),
    ]
    print("\n" + "\n".join(f"{what}: {value}" for what, _, value in figures))
    assert COMMAND_TIMEOUT <= braked["t"] - last_command < COMMAND_TIMEOUT + 1.0
    assert result["error_code"] == -4 and "no usable /joint_states" in result["error_string"], result
    FIGURES[cut] = figures
    rows = [(f"{what} ({c})", expected, value)
            for c in sorted(FIGURES) for what, expected, value in FIGURES[c]]
    write_fault("fault-two-hosts", "Two hosts: sim_driver in one network namespace, arm_controller in "
                "another, the veth between them cut for 3 s, test_two_hosts.py", rows, note=(
                    f"Effort interface, real time, /joint_states 100 Hz, command timeout "
                    f"{COMMAND_TIMEOUT:g} s; UDP only, reliable writers' heartbeat 0.1 s "
                    "(test/data/fastdds_two_hosts.xml), discovery over the subnet. Times are "
                    "this machine's CLOCK_MONOTONIC at the probe in hostA. "
                    "Stale commands: the reliable writer of /joint_commands resends what the cut held back "
                    "and the driver takes any command, so a replayed one can release the brake for up to "
                    "the timeout (a known defect, reported: the driver should ignore commands older than "
                    "its command timeout, or /joint_commands should carry a lifespan)."))
