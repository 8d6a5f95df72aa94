"""`./arm demo --view`: the view module fed a synthetic stream into its MCAP file and its live
Foxglove WebSocket server, each read back by an independent reader (the mcap package and
Google's protobuf runtime with the schemas the file/server carries, a WebSocket client written
in test/view_reader.py); then one real demo run whose view file is checked against its bag.

The SDK (requirements-view.txt) is installed by `./arm test`; without it these tests skip,
saying so, and the one that needs no SDK checks the message a user gets."""
import base64
import importlib.util
import json
import pathlib
import socket
import struct
import subprocess
import sys
import time

import numpy as np
import pytest
from view_reader import WebSocketClient, protobuf_class, read_view

from arm_control.demo.script import script_for
from arm_kinematics.quaternions import matrix_from_quaternion_wxyz
from arm_kinematics.robot_files import load_robot_source

ROOT = pathlib.Path(__file__).resolve().parents[3]
PERIOD = 1 / 30           # s of simulated time between view frames (DemoView's default)
CYCLE = 0.002             # s between joint states (the demo's lockstep period)
RESET = 300               # the synthetic stream's reset: at state 300 (0.6 s)


def installed(module):
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:          # its parent package is missing
        return False


sdk = pytest.mark.skipif(
    not (installed("foxglove") and installed("google.protobuf")),
    reason="the view extra is not installed (.venv/bin/python -m pip install -r requirements-view.txt; "
           "./arm test installs it)")


def xyz(v):
    return np.array([v.x, v.y, v.z])


def matrix(pose_or_rotation):
    q = getattr(pose_or_rotation, "orientation", pose_or_rotation)
    return matrix_from_quaternion_wxyz([q.w, q.x, q.y, q.z])


@pytest.fixture(scope="module")
def puma():
    model = load_robot_source(str(ROOT / "config/robots/puma560.yaml")).model
    return model, script_for(model)


def synthetic_stream(script, seed=7):
    """(t, q, wrench_T) every 2 ms for 1.2 s: home → contact, then a jump to the goal pose (the
    demo's reset) and a slow drift; no contact for t < 0.3 s, a seeded random force after."""
    rng = np.random.default_rng(seed)
    for k in range(2 * RESET):
        t = k * CYCLE
        if k < RESET:
            q = script.home + (script.contact - script.home) * k / RESET
        else:
            q = script.goal + 0.05 * (t - RESET * CYCLE)
        f_T = np.zeros(3) if k < RESET // 2 else rng.uniform(-1.0, 1.0, 3) * [3.0, 3.0, 12.0]
        yield k, t, q, np.concatenate([f_T, rng.uniform(-0.1, 0.1, 3)])


@sdk
def test_view_file_holds_the_arm_its_path_the_plane_and_the_force(puma, tmp_path):
    from arm_control.demo.view import SCENE_TOPICS, DemoView
    model, script = puma
    view = DemoView(model, script, serve=False)
    view.record(tmp_path / "view.mcap")
    stream = {}
    for k, t, q, w in synthetic_stream(script):
        if k == RESET:
            view.break_path()               # as the demo does when it resets the driver
        view.on_wrench(t, w)
        view.on_state(t, q)
        stream[int(round(t * 1e9))] = (q, w)
    view.close()
    topics, schemas = read_view(tmp_path / "view.mcap")
    assert schemas == {"/view/frames": "foxglove.FrameTransforms", "/view/contact": "arm_suite.ContactForce",
                       **{topic: "foxglove.SceneUpdate" for topic in SCENE_TOPICS}}

    # One frame per PERIOD of simulated time, at the stamps of the states it was given.
    stamps = [s for s, _ in topics["/view/frames"]]
    assert stamps[0] == 0 and set(stamps) <= set(stream)
    gaps = np.diff(stamps) * 1e-9
    assert np.all(gaps >= PERIOD - 1e-9) and np.all(gaps <= PERIOD + CYCLE + 1e-9), gaps
    assert len(stamps) == pytest.approx(1.2 / PERIOD, abs=2)
    for topic in ("/view/arm", "/view/tool_path", "/view/contact_plane", "/view/force"):
        assert [s for s, _ in topics[topic]] == stamps, topic

    n_normal = script.plane_normal
    for (stamp, frames_msg), (_, arm), (_, force), (_, plane) in zip(
            topics["/view/frames"], topics["/view/arm"], topics["/view/force"], topics["/view/contact_plane"],
            strict=True):
        q, w = stream[stamp]
        frames, T_tool = model.link_frames(q), model.fk(q)
        # link frames {1} … {n} and the tool, each as ^B_child T
        by_child = {tf.child_frame_id: tf for tf in frames_msg.transforms}
        named = [(f"link_{i}", frames[i]) for i in range(1, model.n + 1)] + [(model.tool_frame, T_tool)]
        assert sorted(by_child) == sorted(name for name, _ in named)
        for child, T in named:
            tf = by_child[child]
            assert tf.parent_frame_id == model.base_frame
            assert np.allclose(xyz(tf.translation), T[:3, 3], atol=1e-12)
            assert np.allclose(matrix(tf.rotation), T[:3, :3], atol=1e-9)
        # the arm: a sphere at every frame origin and at the tool, the tool triad along its axes
        entity, = arm.entities
        origins = [T[:3, 3] for T in frames] + [T_tool[:3, 3]]
        assert np.allclose([xyz(s.pose.position) for s in entity.spheres], origins, atol=1e-12)
        # ...a cylinder along each segment between distinct consecutive origins
        pairs = zip(origins[:-1], origins[1:], strict=True)
        segments = [(a, b) for a, b in pairs if np.linalg.norm(b - a) > 1e-9]
        assert len(entity.cylinders) == len(segments) >= 2
        for cylinder, (a, b) in zip(entity.cylinders, segments, strict=True):
            assert np.allclose(xyz(cylinder.pose.position), 0.5 * (a + b), atol=1e-12)
            assert np.allclose(matrix(cylinder.pose)[:, 2] * np.linalg.norm(b - a), b - a, atol=1e-9)
            assert cylinder.size.z == pytest.approx(np.linalg.norm(b - a))
        assert len(entity.arrows) == 3
        for axis, arrow in enumerate(entity.arrows):
            assert np.allclose(matrix(arrow.pose)[:, 0], T_tool[:3, axis], atol=1e-9)
        # the plane: a thin slab just under the surface, its z along the normal
        cube = plane.entities[0].cubes[0]
        assert np.allclose(matrix(cube.pose)[:, 2], n_normal, atol=1e-12)
        assert np.allclose(xyz(cube.pose.position), script.plane_point - 0.5 * cube.size.z * n_normal)
        # the force of the tool on the plane, in {B}: an arrow at the tool, 1 cm per N
        f_B = T_tool[:3, :3] @ w[:3]
        if np.linalg.norm(f_B) < 0.05:
            assert not force.entities and [d.id for d in force.deletions] == ["force"]
            continue
        arrow, = force.entities[0].arrows
        assert np.allclose(xyz(arrow.pose.position), T_tool[:3, 3], atol=1e-12)
        assert np.allclose(matrix(arrow.pose)[:, 0], f_B / np.linalg.norm(f_B), atol=1e-9)
        assert arrow.shaft_length + arrow.head_length == pytest.approx(0.01 * np.linalg.norm(f_B))
        assert force.entities[0].texts[0].text == f"{np.linalg.norm(f_B):.1f} N"

    # the contact numbers, to plot: f in {B} and the push into the plane
    for (stamp, contact) in topics["/view/contact"]:
        q, w = stream[stamp]
        f_B = model.fk(q)[:3, :3] @ w[:3]
        assert np.allclose(contact["force_B"], f_B, atol=1e-12)
        assert contact["push"] == pytest.approx(-n_normal @ f_B, abs=1e-12)
    assert len(topics["/view/contact"]) == len(stamps)

    # the tool path so far: the tool origins of every frame, in two strips (the reset at 0.6 s)
    _, last = topics["/view/tool_path"][-1]
    strips = [[xyz(p) for p in line.points] for line in last.entities[0].lines]
    expected = [model.fk(stream[s][0])[:3, 3] for s in stamps]
    split = sum(s < RESET * CYCLE * 1e9 - 1 for s in stamps)
    assert [len(s) for s in strips] == [split, len(stamps) - split]
    assert np.allclose(np.concatenate(strips), expected, atol=1e-12)
    _, first = topics["/view/tool_path"][0]
    assert len(first.entities[0].lines[0].points) == 1


@sdk
def test_view_serves_the_frames_to_a_foxglove_websocket_client(puma):
    from arm_control.demo.view import SCENE_TOPICS, DemoView
    model, script = puma
    view = DemoView(model, script, port=0)
    client = WebSocketClient(view.server.port)
    try:
        channels = {}
        while len(channels) < 2 + len(SCENE_TOPICS):     # serverInfo, then the channels advertised
            opcode, payload = client.receive()
            if opcode == 1 and json.loads(payload)["op"] == "advertise":
                channels.update({c["topic"]: c for c in json.loads(payload)["channels"]})
        assert set(channels) == {"/view/frames", "/view/contact", *SCENE_TOPICS}
        frames = channels["/view/frames"]
        assert frames["encoding"] == "protobuf" and frames["schemaName"] == "foxglove.FrameTransforms"
        client.send_text(json.dumps({"op": "subscribe",
                                     "subscriptions": [{"id": 1, "channelId": frames["id"]}]}))
        cls = protobuf_class(frames["schemaName"], base64.b64decode(frames["schema"]))
        deadline, received, t = time.monotonic() + 10.0, None, 0.0
        while received is None:        # log until the server has taken the subscription
            assert time.monotonic() < deadline, "no message data from the server"
            q = script.home + 0.01 * t
            view.on_state(t, q)
            client.sock.settimeout(0.2)
            try:
                opcode, payload = client.receive()
            except TimeoutError:
                t += PERIOD
                continue
            if opcode == 2 and payload[0] == 0x01:     # binary "message data"
                subscription, = struct.unpack("<I", payload[1:5])
                assert subscription == 1
                received = cls.FromString(payload[13:])
        tool, = [tf for tf in received.transforms if tf.child_frame_id == model.tool_frame]
        stamp = tool.timestamp.seconds + tool.timestamp.nanos * 1e-9
        q = script.home + 0.01 * round(stamp / PERIOD) * PERIOD
        assert np.allclose(xyz(tool.translation), model.fk(q)[:3, 3], atol=1e-9)
    finally:
        client.close()
        view.close()


@sdk
def test_view_on_a_taken_port_says_so(puma):
    from arm_control.demo.view import DemoView, ViewUnavailable
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ViewUnavailable, match=f"could not listen on 127.0.0.1:{port}.*--view-port 0"):
            DemoView(*puma, port=port)


def test_view_without_the_sdk_says_how_to_install_it(tmp_path):
    """The SDK made unimportable (None in sys.modules, Python's own way to block an import)."""
    out = tmp_path / "out"
    code = ("import sys; sys.modules['foxglove'] = None; from arm_control.demo.main import main; "
            f"sys.exit(main(['--view', '--headless', '--output', {str(out)!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 2, done.stdout + done.stderr
    assert "--view needs the Foxglove SDK" in done.stderr and "requirements-view.txt" in done.stderr
    assert "Traceback" not in done.stderr
    assert not out.exists()          # refused before anything was written
    bad = subprocess.run([sys.executable, "-m", "arm_control.demo.main", "--view", "--view-port", "70000",
                          "--output", str(out)], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert bad.returncode == 2 and "--view-port must be 0..65535" in bad.stderr, bad.stderr
    assert "Traceback" not in bad.stderr and not out.exists()


def check_view_against_bag(out, model):
    """view.mcap against the bag of the same run, read by rosbags (see the test below)."""
    from rosbags.highlevel import AnyReader

    from arm_control.demo.script import FORCE_SETPOINT
    topics, _ = read_view(out / "view.mcap")

    def stamp(header):
        return header.stamp.sec * 10**9 + header.stamp.nanosec
    with AnyReader([out / "bag"]) as reader:
        recorded = {}
        for c, _, raw in reader.messages([c for c in reader.connections if c.topic in (
                "/joint_states", "/tool_pose", "/ft_sensor/wrench")]):
            m = reader.deserialize(raw, c.msgtype)
            recorded.setdefault(c.topic, {})[stamp(m.header)] = m
    states, poses, wrenches = (recorded[t] for t in ("/joint_states", "/tool_pose", "/ft_sensor/wrench"))
    # the frames after bag_recorder had subscribed (the demo's client starts before it)
    frames = [(s, msg) for s, msg in topics["/view/frames"] if s >= min(states)]
    assert len(frames) > 100, len(frames)
    R_B_T, compared = {}, 0
    for s, msg in frames:
        tool, = [tf for tf in msg.transforms if tf.child_frame_id == model.tool_frame]
        T = model.fk(np.array(states[s].position))   # a view frame is at a recorded state's stamp
        R_B_T[s] = matrix(tool.rotation)
        assert np.allclose(xyz(tool.translation), T[:3, 3], atol=1e-9)
        assert np.allclose(R_B_T[s], T[:3, :3], atol=1e-9)
        if s in poses:                                 # fk_publisher's /tool_pose of that state
            assert np.allclose(xyz(tool.translation), xyz(poses[s].pose.position), atol=1e-9)
            assert np.allclose(R_B_T[s], matrix(poses[s].pose), atol=1e-9)
            compared += 1
    assert compared >= 0.5 * len(frames), (compared, len(frames))   # fk_publisher drops some under load
    wrench_stamps = np.array(sorted(wrenches))
    for s, contact in topics["/view/contact"]:
        if s not in R_B_T:
            continue
        # the latest wrench the client had received: the client misses stretches under load
        near = wrench_stamps[(wrench_stamps >= s - 2_000_000_000) & (wrench_stamps <= s + 100_000_000)]
        candidates = [R_B_T[s] @ xyz(wrenches[w].wrench.force) for w in near]
        assert min(np.linalg.norm(f - contact["force_B"]) for f in candidates) < 1e-9, s
    pushes = [c["push"] for _, c in topics["/view/contact"]]
    assert max(pushes) > FORCE_SETPOINT - 1.0                 # the force steps are in the view
    assert any(u.entities and u.entities[0].arrows for _, u in topics["/view/force"])
    _, last = topics["/view/tool_path"][-1]
    assert [len(line.points) > 0 for line in last.entities[0].lines] == [True, True]
    assert sum(len(line.points) for line in last.entities[0].lines) == len(topics["/view/frames"])


# No rerun mark (issue 22): what the demo's wall-clock waits can break under load (the bag step,
# the clean shutdown: test_demo.py) is not judged here (exit 0 or 1, every step but the bag's);
# 3 of 3 runs passed at load 9-17, two of them with three busy loops beside them.
@sdk
def test_demo_with_view_records_what_its_bag_holds(tmp_path):
    """`./arm demo --view` for real: its view.mcap against its bag (rosbags): the tool frame of
    every view frame is the FK of the recorded /joint_states of its stamp and /tool_pose of that
    stamp (fk_publisher), each force a recorded /ft_sensor/wrench turned into {B}, and the tool
    path breaks once, at the reset."""
    from test_demo import run_demo
    out = tmp_path / "demo"
    done = run_demo(out, "--headless", "--lockstep", "--view", "--view-port", "0")
    # Every step with the view on passes. The bag step is test_demo's: a recorder that falls
    # behind on a loaded machine loses messages (docs/demo.md, known problems), view or not.
    steps = json.loads((out / "summary.json").read_text())["steps"]
    assert len(steps) == 10 and all(s["passed"] for s in steps if s["title"] != "bag (bag_recorder)"), \
        done.stdout + done.stderr
    assert done.returncode in (0, 1), done.stdout + done.stderr
    assert "Traceback" not in done.stderr and "live view: ws://127.0.0.1:" in done.stdout
    layout = json.loads((out / "view_layout.json").read_text())      # the SDK's own layout types
    three_d, plot = (item["content"] for item in layout["content"]["items"])
    assert three_d["panelType"] == "ThreeDee" and three_d["config"]["followTf"] == "base_link"
    assert set(three_d["config"]["topics"]) == {"/view/arm", "/view/tool_path", "/view/contact_plane",
                                                 "/view/force"}
    assert plot["config"]["paths"] == [{"value": "/view/contact.push"}]
    check_view_against_bag(out, load_robot_source(str(ROOT / "config/robots/puma560.yaml")).model)
