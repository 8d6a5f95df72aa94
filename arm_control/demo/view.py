"""`./arm demo --view`: the arm, the tool path, the contact plane and the contact force, live in
Foxglove (through the Foxglove SDK, an optional extra: requirements-view.txt) and in an MCAP file.

A thin adapter: the demo client hands over what it already receives (/joint_states, and
/ft_sensor/wrench: what the tool exerts on the plane, in {T}); the geometry comes from the
model's FK, drawn as robot_markers draws it (arm_kinematics.markers). Frames are logged at most
once per `period` of *simulated* time, so a recording depends on the data alone, not on the
machine's load. Everything is in the base frame {B}. No rclpy here.

Topics (the SDK's typed schemas, protobuf; log time = the stamp of the /joint_states message):
  /view/frames        foxglove.FrameTransforms  {B} → link_1 … link_n and the tool frame
  /view/arm           foxglove.SceneUpdate      joint spheres, link cylinders, tool triad
  /view/tool_path     foxglove.SceneUpdate      the tool origin so far (a new strip after a reset)
  /view/contact_plane foxglove.SceneUpdate      the plane as a thin slab under its surface
  /view/force         foxglove.SceneUpdate      the force of the tool on the plane, an arrow at
                                                the tool origin, FORCE_SCALE m per N, and a label
  /view/contact       JSON                      {"force_B": [fx, fy, fz] (N), "push": N} to plot
"""
import importlib
import json

import numpy as np

from arm_kinematics.markers import arm_primitives, rotation_z_onto
from arm_kinematics.quaternions import quaternion_wxyz_from_matrix
from arm_kinematics.rotations import rotation_y
from arm_kinematics.transforms import transform_from_rotation_translation

REQUIREMENTS = "requirements-view.txt"
FORCE_SCALE = 0.01       # m of arrow per N of force (10 N: 10 cm)
FORCE_SHOWN = 0.05       # N: below this there is no contact to show (the arrow is removed)
PLANE_SIZE = 0.6         # m, side of the drawn square of the (infinite) contact plane
PLANE_THICKNESS = 0.002  # m, drawn just under the surface
PATH_RGBA = (0.1, 0.7, 0.9, 1.0)
PLANE_RGBA = (0.55, 0.45, 0.35, 0.5)
FORCE_RGBA = (0.9, 0.1, 0.6, 1.0)
CONTACT_SCHEMA = {"type": "object", "properties": {
    "force_B": {"type": "array", "items": {"type": "number"}, "description": "N, tool on plane, in {B}"},
    "push": {"type": "number", "description": "N, into the plane (along −normal)"}}}
SCENE_TOPICS = ("/view/arm", "/view/tool_path", "/view/contact_plane", "/view/force")


class ViewUnavailable(RuntimeError):
    """--view cannot run (the SDK is not installed, the port is taken): a message, no traceback."""


def load_sdk():
    """The Foxglove SDK module, or ViewUnavailable saying how to install it."""
    try:
        return importlib.import_module("foxglove")
    except ImportError as e:
        raise ViewUnavailable(f"--view needs the Foxglove SDK, which is not installed ({e}). "
                              f"`./arm demo --view` installs it into .venv ({REQUIREMENTS}); "
                              f"by hand: .venv/bin/python -m pip install -r {REQUIREMENTS}") from None


class DemoView:
    """Logs the demo's live data to a Foxglove WebSocket server (serve=True) and, once record()
    has opened it, an MCAP file: the server first, so a taken port is known before anything is
    written."""

    def __init__(self, model, script, port=8765, host="127.0.0.1", serve=True, period=1 / 30):
        fg = load_sdk()
        from foxglove import channels, messages
        self.fg, self.m, self.model, self.period, self.host = fg, messages, model, period, host
        self.context = fg.Context()
        self.server = None
        if serve:
            try:
                self.server = fg.start_server(name="arm_suite demo", host=host, port=port,
                                              context=self.context)
            except RuntimeError as e:       # FoxgloveError: Failed to bind port: Address already in use
                raise ViewUnavailable(f"--view: the Foxglove WebSocket server could not listen on "
                                      f"{host}:{port} ({e}); --view-port 0 picks a free port") from None
        self.writer = None
        c = self.context
        self.frames = channels.FrameTransformsChannel("/view/frames", context=c)
        self.scenes = {topic: channels.SceneUpdateChannel(topic, context=c) for topic in SCENE_TOPICS}
        self.contact = fg.Channel("/view/contact", message_encoding="json", context=c, schema=fg.Schema(
            name="arm_suite.ContactForce", encoding="jsonschema", data=json.dumps(CONTACT_SCHEMA).encode()))
        self.plane = (np.asarray(script.plane_point, float), np.asarray(script.plane_normal, float))
        self.strips = [[]]          # tool origins in {B}, one list per stretch between resets
        self.wrench_T = None        # the latest [f; n] of the tool on the plane, in {T}
        self.next_t = -np.inf
        self.frames_logged = 0

    def record(self, mcap_path):
        self.writer = self.fg.open_mcap(str(mcap_path), allow_overwrite=True, context=self.context)

    def layout_json(self):
        """A Foxglove layout (the SDK's layout types): a 3D panel in {B} showing every /view topic,
        beside a plot of the push into the plane."""
        import foxglove.layouts as fl
        base = self.model.base_frame
        scene = fl.ThreeDeePanel(title="arm_suite demo", config=fl.ThreeDeeConfig(
            follow_tf=base, fixed_frame=base,
            topics={t: fl.BaseRendererSceneUpdateTopicSettings(visible=True) for t in SCENE_TOPICS}))
        plot = fl.PlotPanel(title="push into the plane (N)", config=fl.PlotConfig(
            paths=[fl.PlotSeries(value="/view/contact.push")]))
        return fl.Layout(content=fl.SplitContainer(direction="row", items=[
            fl.SplitItem(proportion=2, content=scene), fl.SplitItem(proportion=1, content=plot)])).to_json()

    @property
    def url(self):
        return None if self.server is None else f"ws://{self.host}:{self.server.port}"

    # ---- fed by the demo client -----------------------------------------------------------
    def on_wrench(self, t, wrench_T):
        self.wrench_T = np.asarray(wrench_T, float)

    def break_path(self):
        """The joints were reset: the tool path goes on in a new strip (no line across the jump)."""
        if self.strips[-1]:
            self.strips.append([])

    def on_state(self, t, q):
        """A /joint_states message at simulated time t (s): one frame per `period`."""
        if self.next_t - self.period - 1e-9 <= t < self.next_t - 1e-9:
            return
        self.next_t = t + self.period     # (a clock that went back starts a new schedule)
        stamp = int(round(t * 1e9))
        frames = self.model.link_frames(q)
        B_T_T = self.model.frame_transform(frames, "tool")
        self.log_frames(stamp, frames, B_T_T)
        self.log_arm(stamp, q)
        self.log_path(stamp, B_T_T[:3, 3])
        self.log_plane(stamp)
        self.log_force(stamp, B_T_T)
        self.frames_logged += 1

    def close(self):
        if self.writer is not None:
            self.writer.close()
            self.writer = None
        if self.server is not None:
            self.server.stop()
            self.server = None

    # ---- messages ---------------------------------------------------------------------------
    def timestamp(self, stamp):
        return self.m.Timestamp(sec=stamp // 1_000_000_000, nsec=stamp % 1_000_000_000)

    def vector3(self, p):
        return self.m.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))

    def quaternion(self, R):
        w, x, y, z = (float(v) for v in quaternion_wxyz_from_matrix(R))
        return self.m.Quaternion(x=x, y=y, z=z, w=w)

    def pose(self, T):
        return self.m.Pose(position=self.vector3(T[:3, 3]), orientation=self.quaternion(T[:3, :3]))

    def color(self, rgba):
        return self.m.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])

    def entity(self, stamp, name, **primitives):
        return self.m.SceneEntity(timestamp=self.timestamp(stamp), frame_id=self.model.base_frame, id=name,
                                  **primitives)

    def log_scene(self, topic, stamp, entities=(), deleted=()):
        deletions = [self.m.SceneEntityDeletion(timestamp=self.timestamp(stamp),
                                                type=self.m.SceneEntityDeletionType.MatchingId, id=name)
                     for name in deleted]
        update = self.m.SceneUpdate(entities=list(entities), deletions=deletions)
        self.scenes[topic].log(update, log_time=stamp)

    def log_frames(self, stamp, frames, B_T_T):
        named = [(f"link_{i}", frames[i]) for i in range(1, len(frames))] + [(self.model.tool_frame, B_T_T)]
        transforms = [self.m.FrameTransform(
            timestamp=self.timestamp(stamp), parent_frame_id=self.model.base_frame, child_frame_id=child,
            translation=self.vector3(T[:3, 3]), rotation=self.quaternion(T[:3, :3])) for child, T in named]
        self.frames.log(self.m.FrameTransforms(transforms=transforms), log_time=stamp)

    def log_arm(self, stamp, q):
        kinds = {"sphere": [], "cylinder": [], "arrow": []}
        for prim in arm_primitives(self.model, q):
            pose, color, s = self.pose(prim.B_P_T), self.color(prim.rgba), prim.scale_xyz
            if prim.kind == "arrow":      # (length, shaft diameter, head diameter), along local x
                kinds["arrow"].append(self.m.ArrowPrimitive(
                    pose=pose, shaft_length=0.8 * s[0], shaft_diameter=s[1], head_length=0.2 * s[0],
                    head_diameter=s[2], color=color))
            else:
                size = self.vector3(s)
                cls = self.m.SpherePrimitive if prim.kind == "sphere" else self.m.CylinderPrimitive
                kinds[prim.kind].append(cls(pose=pose, size=size, color=color))
        self.log_scene("/view/arm", stamp, [self.entity(stamp, "arm", spheres=kinds["sphere"],
                                                         cylinders=kinds["cylinder"], arrows=kinds["arrow"])])

    def log_path(self, stamp, p_B):
        self.strips[-1].append(np.array(p_B, float))
        lines = [self.m.LinePrimitive(
            type=self.m.LinePrimitiveLineType.LineStrip, pose=self.pose(np.eye(4)), thickness=0.004,
            scale_invariant=False, color=self.color(PATH_RGBA),
            points=[self.m.Point3(x=float(x), y=float(y), z=float(z)) for x, y, z in s]) for s in self.strips]
        self.log_scene("/view/tool_path", stamp, [self.entity(stamp, "tool_path", lines=lines)])

    def log_plane(self, stamp):
        """Logged with every frame: a Foxglove client that connects late sees it too."""
        point, normal = self.plane
        centre = point - 0.5 * PLANE_THICKNESS * normal
        T = transform_from_rotation_translation(rotation_z_onto(normal), centre)
        cube = self.m.CubePrimitive(pose=self.pose(T), color=self.color(PLANE_RGBA),
                                    size=self.vector3((PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS)))
        self.log_scene("/view/contact_plane", stamp, [self.entity(stamp, "contact_plane", cubes=[cube])])

    def log_force(self, stamp, B_T_T):
        if self.wrench_T is None:
            return
        f_B = B_T_T[:3, :3] @ self.wrench_T[:3]
        push = -float(self.plane[1] @ f_B)            # into the material, as the demo's plots
        self.contact.log(json.dumps({"force_B": [float(v) for v in f_B], "push": push}), log_time=stamp)
        size = float(np.linalg.norm(f_B))
        if size < FORCE_SHOWN:
            self.log_scene("/view/force", stamp, deleted=["force"])
            return
        tip = B_T_T[:3, 3]
        # An arrow points along its local x: Ry(−90°) takes x̂ to ẑ, then ẑ onto f.
        R = rotation_z_onto(f_B / size) @ rotation_y(-np.pi / 2)
        length = FORCE_SCALE * size
        color = self.color(FORCE_RGBA)
        arrow = self.m.ArrowPrimitive(pose=self.pose(transform_from_rotation_translation(R, tip)),
                                      shaft_length=0.8 * length, shaft_diameter=0.008,
                                      head_length=0.2 * length, head_diameter=0.02, color=color)
        label_at = transform_from_rotation_translation(np.eye(3), tip + 0.03)
        label = self.m.TextPrimitive(pose=self.pose(label_at), billboard=True, font_size=14.0,
                                     scale_invariant=True, color=color, text=f"{size:.1f} N")
        self.log_scene("/view/force", stamp, [self.entity(stamp, "force", arrows=[arrow], texts=[label])])


# ---- the demo's side: its arguments, and the view it starts -------------------------------------
def add_arguments(parser):
    parser.add_argument("--view", action="store_true", help="live 3-D view of the arm, the tool path, the "
                        "contact plane and the force: a Foxglove WebSocket server (connect the Foxglove app "
                        "to the printed ws:// address) and <output>/view.mcap; needs " + REQUIREMENTS)
    parser.add_argument("--view-port", type=int, default=8765, metavar="PORT",
                        help="port of the view's WebSocket server on 127.0.0.1 (0: any free port; "
                        "default 8765)")


def start_view(args, model, script):
    """The DemoView of --view, serving (None without --view); ViewUnavailable if it cannot."""
    if not args.view:
        return None
    if not 0 <= args.view_port <= 65535:
        raise ViewUnavailable(f"--view-port must be 0..65535, got {args.view_port}")
    return DemoView(model, script, port=args.view_port)


def record_view(view, out):
    """Start the recording into <out>/view.mcap, write <out>/view_layout.json; the line that
    says where to look."""
    view.record(f"{out}/view.mcap")
    with open(f"{out}/view_layout.json", "w", encoding="utf-8") as f:
        f.write(view.layout_json())
    return (f"live view: {view.url} (in the Foxglove app: Open connection, Foxglove WebSocket; "
            f"layout {out}/view_layout.json), recording {out}/view.mcap")
