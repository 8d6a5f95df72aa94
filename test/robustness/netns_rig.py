"""Two "hosts" on one machine for test_two_hosts.py: two network namespaces joined by a veth
pair, processes started inside them, and the cuts of the link between them.

Needs root (CAP_NET_ADMIN + CAP_SYS_ADMIN for `ip netns add`); `netns_unavailable()` says why
not, for the skip. The test process joins no namespace: it drives `ip`/`tc` and reads the JSON
lines of a probe (netns_probe.py) running inside hostA, stamped with CLOCK_MONOTONIC, which the
namespaces share. Findings behind the choices (Fast DDS 2.14 over a veth: discovery, shared
memory, heartbeats, a link that comes up after a participant): docs/robustness.md.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

VENV_BIN = os.path.dirname(sys.executable)
HERE = os.path.dirname(os.path.abspath(__file__))
# UDPv4 only (no shared memory: two namespaces of one machine must talk over their link alone,
# whatever Fast DDS takes for the host's identity) and a reliable writers' heartbeat of 0.1 s
# (default 3 s: after a cut a reader waits that long to give up what it missed).
UDP_ONLY_PROFILE = os.path.join(os.path.dirname(HERE), "data", "fastdds_two_hosts.xml")
STOP_GRACE = 10.0


def sh(*cmd, check=True):
    return subprocess.run(cmd, check=check, capture_output=True, text=True)


def netns_unavailable():
    """None if namespaces and a veth pair can be made here, else why not (the skip reason)."""
    if shutil.which("ip") is None:
        return "iproute2 (`ip`) is not installed"
    name = f"armprobe_{os.getpid()}"
    made = sh("ip", "netns", "add", name, check=False)
    if made.returncode != 0:
        return (f"cannot create a network namespace (`ip netns add` failed: {made.stderr.strip()}); "
                f"needs root or CAP_NET_ADMIN + CAP_SYS_ADMIN (euid {os.geteuid()})")
    try:
        veth = sh("ip", "-n", name, "link", "add", "vp0", "type", "veth", "peer", "name", "vp1", check=False)
        if veth.returncode != 0:
            return f"network namespaces work but a veth pair cannot be made: {veth.stderr.strip()}"
    finally:
        sh("ip", "netns", "del", name, check=False)
    return None


def dds_env(domain_id):
    """The environment of every process on the two hosts: discovery over the subnet (the test
    harness's LOCALHOST would see nothing across the link), UDP only."""
    return {"ROS_DOMAIN_ID": str(domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
            "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp", "PYTHONUNBUFFERED": "1",
            "RCUTILS_COLORIZED_OUTPUT": "0", "FASTRTPS_DEFAULT_PROFILES_FILE": UDP_ONLY_PROFILE,
            "FASTDDS_DEFAULT_PROFILES_FILE": UDP_ONLY_PROFILE}


class TwoHosts:
    """hostA (10.222.x.1) and hostB (10.222.x.2), `lo` up in each; names carry the pid."""

    def __init__(self):
        tag = str(os.getpid())
        self.a, self.b = f"armA_{tag}", f"armB_{tag}"
        self.va, self.vb = f"vA_{tag}", f"vB_{tag}"          # interface names: at most 15 characters
        octet = os.getpid() % 250 + 1
        self.blocked = False
        self.created = []
        for ns in (self.a, self.b):
            sh("ip", "netns", "add", ns)
            self.created.append(ns)
        sh("ip", "link", "add", self.va, "type", "veth", "peer", "name", self.vb)
        sh("ip", "link", "set", self.va, "netns", self.a)
        sh("ip", "link", "set", self.vb, "netns", self.b)
        for ns, dev, host in ((self.a, self.va, 1), (self.b, self.vb, 2)):
            sh("ip", "-n", ns, "addr", "add", f"10.222.{octet}.{host}/24", "dev", dev)
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "link", "set", dev, "up")
        # Carrier on both ends before any node starts: Fast DDS 2.x takes the interfaces once, when
        # a participant is made (a driver started on a link still down never discovered anyone).
        deadline = time.monotonic() + 10.0
        while not all("LOWER_UP" in sh("ip", "-n", ns, "link", "show", dev).stdout
                      for ns, dev in ((self.a, self.va), (self.b, self.vb))):
            assert time.monotonic() < deadline, "the veth pair has no carrier after 10 s"
            time.sleep(0.05)

    def cut(self, mode):
        """link: hostA's end down (both ends lose carrier: a cable pulled); loss: every packet
        dropped on both ends, the carrier kept (a dead switch: nothing local says so), by netem
        or, on a kernel without it, a pfifo of limit 0. Returns how."""
        if mode == "link":
            sh("ip", "-n", self.a, "link", "set", self.va, "down")
            return "ip link set down (hostA's end)"
        how = "netem loss 100%"
        for ns, dev in ((self.a, self.va), (self.b, self.vb)):
            if sh("tc", "-n", ns, "qdisc", "add", "dev", dev, "root", "netem", "loss", "100%",
                  check=False).returncode:
                sh("tc", "-n", ns, "qdisc", "add", "dev", dev, "root", "pfifo", "limit", "0")
                how = "pfifo limit 0"
            self.blocked = True
        return f"tc qdisc {how} (both ends)"

    def heal(self, mode):
        if mode == "link":
            sh("ip", "-n", self.a, "link", "set", self.va, "up")
            return
        for ns, dev in ((self.a, self.va), (self.b, self.vb)):
            sh("tc", "-n", ns, "qdisc", "del", "dev", dev, "root", check=False)
        self.blocked = False

    def counters(self):
        """(rx, tx) packets of hostA's end."""
        stats = json.loads(sh("ip", "-j", "-s", "-n", self.a, "link", "show", self.va).stdout)[0]["stats64"]
        return stats["rx"]["packets"], stats["tx"]["packets"]

    def close(self):
        """Kill what still runs in the namespaces, delete them (the veth goes with them)."""
        if self.blocked:
            self.heal("loss")
        for ns in self.created:
            for pid in sh("ip", "netns", "pids", ns, check=False).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except ProcessLookupError:
                    pass
        for ns in self.created:
            deadline = time.monotonic() + 5.0
            while sh("ip", "netns", "pids", ns, check=False).stdout.split() and time.monotonic() < deadline:
                time.sleep(0.05)
            sh("ip", "netns", "del", ns, check=False)
        self.created = []


class NsProcess:
    """A process in a namespace (`ip netns exec` and `env` both exec: the pid is the node's, and
    SIGINT reaches it); with lines=True its stdout is read as JSON events."""

    def __init__(self, ns, name, argv, env, log_dir, lines=False):
        self.name, self.log_path = name, os.path.join(log_dir, f"{name}.log")
        self.events, self.cond = [], threading.Condition()
        cmd = ["ip", "netns", "exec", ns, "env", *[f"{k}={v}" for k, v in env.items()], *argv]
        out = subprocess.PIPE if lines else open(self.log_path, "w")
        self.popen = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True,
                                      start_new_session=True)
        if lines:
            threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        with open(self.log_path, "w") as log:
            for line in self.popen.stdout:
                log.write(line)
                log.flush()
                try:
                    event = json.loads(line)
                except ValueError:
                    continue
                with self.cond:
                    self.events.append(event)
                    self.cond.notify_all()

    def alive(self):
        return self.popen.poll() is None

    def wait_for(self, predicate, timeout, what, others=()):
        """The first event (from the start) for which predicate(event) holds; AssertionError
        naming `what` after `timeout` s, or at once when this process or one of `others` died."""
        deadline, seen = time.monotonic() + timeout, 0
        with self.cond:
            while True:
                for event in self.events[seen:]:
                    if predicate(event):
                        return event
                seen = len(self.events)
                for p in (self, *others):
                    if not p.alive():
                        raise AssertionError(f"{p.name} died (exit {p.popen.returncode}) waiting for {what}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
                self.cond.wait(min(left, 0.2))

    def select(self, kind, t0=-1e18, t1=1e18):
        with self.cond:
            return [e for e in self.events if e["ev"] == kind and t0 <= e["t"] <= t1]

    def stop(self):
        """SIGINT, SIGKILL after STOP_GRACE s; the exit code."""
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=STOP_GRACE)
            except subprocess.TimeoutExpired:
                os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait()
        return self.popen.returncode

    def log_tail(self, lines=20):
        try:
            with open(self.log_path, errors="replace") as f:
                return "".join(f.readlines()[-lines:])
        except OSError:
            return ""


def ros_arguments(values):
    out = ["--ros-args"]
    for k, v in values.items():
        v = "[" + ",".join(repr(float(x)) for x in v) + "]" if isinstance(v, (list, tuple)) else v
        out += ["-p", f"{k}:={v}"]
    return out
