"""FK and Jacobians against Pinocchio, the independent referee (F12, F13, F22, F23, F59).

10,000 seeded configurations per robot: every config/robots/*.yaml (globbed, so new robots are
included) through ``build_pinocchio_model``, and one URDF robot (config/robots/ur5.urdf, else a
URDF exported by to_urdf) through Pinocchio's own URDF parser. Our side runs vectorised
(fk_batch, link_frames_batch, jacobian_batch); Pinocchio's side loops over C++ calls.
Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian is [v; ω] of the frame origin in base axes, its
LOCAL one the same in the frame's own axes. Tolerance 1e-12 (m, rad).
"""
import glob
import pathlib
import threading

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import pinocchio_q, sample

from arm_kinematics import RobotModel
from arm_kinematics.model import UnknownFrameError
from arm_kinematics.pinocchio_model import KinematicsBackend, build_pinocchio_model

ROBOTS = pathlib.Path(__file__).resolve().parents[2] / "config" / "robots"
YAML_FILES = sorted(glob.glob(str(ROBOTS / "*.yaml")))
URDF_FILE = ROBOTS / "ur5.urdf"
N_CONFIGS = 10_000
TOL = 1e-12


def matrix_from_xyzw(quaternion_xyzw):
    """Unit quaternion (x, y, z, w) → rotation matrix (Craig's Euler-parameter form, F9)."""
    x, y, z, w = quaternion_xyzw
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def pinocchio_reference(pin_model, Qpin, frame_names, tip):
    """Poses of `frame_names` (N, F, 4, 4), Jacobians of `tip` (LWA, LOCAL) and of every frame (LWA)."""
    data = pin_model.createData()
    ids = [pin_model.getFrameId(f) for f in frame_names]
    tip_id = pin_model.getFrameId(tip)
    N, nv = Qpin.shape[0], pin_model.nv
    poses = np.empty((N, len(ids), 4, 4))
    J_base, J_local = np.empty((N, 6, nv)), np.empty((N, 6, nv))
    J_frames = np.empty((N, len(ids), 6, nv))
    lwa, local = pin.LOCAL_WORLD_ALIGNED, pin.LOCAL
    for k, q in enumerate(Qpin):
        pin.computeJointJacobians(pin_model, data, q)         # also runs forward kinematics
        pin.updateFramePlacements(pin_model, data)
        for j, fid in enumerate(ids):
            poses[k, j] = data.oMf[fid].homogeneous
            J_frames[k, j] = pin.getFrameJacobian(pin_model, data, fid, lwa)
        J_base[k] = pin.getFrameJacobian(pin_model, data, tip_id, lwa)
        J_local[k] = pin.getFrameJacobian(pin_model, data, tip_id, local)
    return poses, J_base, J_local, J_frames


def velocity_columns(pin_model, joint_names):
    """Pinocchio's velocity index of each of our joints (its columns in J)."""
    return [pin_model.idx_vs[pin_model.getJointId(name)] for name in joint_names]


def check_against(model, pin_model, pairs, tip, rng):
    """pairs: (our frame name, Pinocchio's frame name); tip: (ours, Pinocchio's)."""
    Q = sample(model, rng, N_CONFIGS)
    poses, J_base, J_local, J_frames = pinocchio_reference(
        pin_model, pinocchio_q(pin_model, model.joint_names, Q), [p for _, p in pairs], tip[1])
    cols = velocity_columns(pin_model, model.joint_names)
    frame_names = [f for f, _ in pairs]
    tip = tip[0]
    for j, frame in enumerate(frame_names):
        err = np.abs(model.fk_batch(Q, frame) - poses[:, j]).max()
        assert err < TOL, f"{model.name}: FK of {frame} differs from Pinocchio by {err:.2e}"
        err = np.abs(model.jacobian_batch(Q, tip=frame) - J_frames[:, j][:, :, cols]).max()
        assert err < TOL, f"{model.name}: Jacobian of {frame} (base axes) differs by {err:.2e}"
    err = np.abs(model.jacobian_batch(Q, frame="base", tip=tip) - J_base[:, :, cols]).max()
    assert err < TOL, f"{model.name}: base-frame tool Jacobian differs by {err:.2e}"
    err = np.abs(model.jacobian_batch(Q, frame=tip, tip=tip) - J_local[:, :, cols]).max()
    assert err < TOL, f"{model.name}: tool-frame tool Jacobian differs by {err:.2e}"
    # the public single-call path and the textbook one (~50 µs per call) on a subset
    for q, P, Jb, Jl in zip(Q[:300], poses[:300], J_base[:300], J_local[:300], strict=True):
        for fk, jacobian in ((model.fk, model.jacobian), (model.fk_dh_product, model.jacobian_from_axes)):
            for j, frame in enumerate(frame_names):
                assert np.abs(fk(q, frame) - P[j]).max() < TOL
            assert np.abs(jacobian(q, "base", tip) - Jb[:, cols]).max() < TOL
            assert np.abs(jacobian(q, tip, tip) - Jl[:, cols]).max() < TOL
    return Q


@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: pathlib.Path(p).stem)
def test_yaml_robot_fk_and_jacobians_match_pinocchio(path):
    model = RobotModel.from_yaml(path)
    frames = [f"link_{i}" for i in range(model.n + 1)] + ["tool"]
    check_against(model, build_pinocchio_model(model), [(f, f) for f in frames], ("tool", "tool"),
                  np.random.default_rng(12))


def urdf_robot():
    """(model, URDF text) of config/robots/ur5.urdf, chain from its root to tool0."""
    text = URDF_FILE.read_text()
    return RobotModel.from_urdf(str(URDF_FILE), None, "tool0"), text


def test_urdf_robot_fk_and_jacobians_match_pinocchio_urdf_parser():
    model, text = urdf_robot()
    pin_model = pin.buildModelFromXML(text)          # Pinocchio's own parser: an independent reading
    # every URDF link we expose as a frame; ours "urdf:base" is the URDF link "base" ("base" is {B})
    pairs = [(f, f[5:] if f.startswith("urdf:") else f) for f in model.frame_names
             if f not in ("base", "wrist", "tool", "station")]
    pairs = [(ours, theirs) for ours, theirs in pairs if pin_model.existFrame(theirs, pin.FrameType.BODY)]
    chain_links = [model.base_frame] + [j.child_link for j in model.joints] + [model.tool_frame]
    assert set(chain_links) <= {theirs for _, theirs in pairs}
    pairs += [("base", model.base_frame), ("tool", model.tool_frame)]
    check_against(model, pin_model, pairs, (model.tool_frame, model.tool_frame), np.random.default_rng(13))


@pytest.mark.parametrize("path", YAML_FILES + ([str(URDF_FILE)] if URDF_FILE.exists() else []),
                         ids=lambda p: pathlib.Path(p).name)
def test_backend_matches_the_model(path):
    if path.endswith(".yaml"):
        model = RobotModel.from_yaml(path)
    else:
        model = RobotModel.from_urdf(path, None, "tool0")
    backend = KinematicsBackend(model)
    rng = np.random.default_rng(14)
    for q in sample(model, rng, 300):
        assert np.abs(backend.tool_pose(q) - model.fk_dh_product(q)).max() < TOL
        assert np.abs(backend.link_poses(q) - model.link_frames_dh_product(q)).max() < TOL
        assert np.abs(backend.tool_jacobian(q) - model.jacobian_from_axes(q)).max() < TOL
        assert np.abs(backend.jacobian(q, "tool") - model.jacobian_from_axes(q, "tool")).max() < TOL
        J12 = model.jacobian_from_axes(q, "link_1", "link_2")
        assert np.abs(backend.jacobian(q, "link_1", "link_2") - J12).max() < TOL
        assert np.abs(backend.jacobian(q, "station") - model.jacobian_from_axes(q, "station")).max() < TOL
        xyzq = backend.tool_pose_xyz_quat_xyzw(q)
        assert np.allclose(xyzq[:3], model.fk_dh_product(q)[:3, 3], atol=TOL)
        assert np.allclose(matrix_from_xyzw(xyzq[3:]), model.fk_dh_product(q)[:3, :3], atol=TOL)
        qd = rng.normal(size=model.n)
        assert np.allclose(backend.tool_twist(q, qd), model.jacobian_from_axes(q) @ qd, atol=TOL)


def _model_of(path):
    return RobotModel.from_yaml(path) if path.endswith(".yaml") else RobotModel.from_urdf(path, None, "tool0")


@pytest.mark.parametrize("path", YAML_FILES + ([str(URDF_FILE)] if URDF_FILE.exists() else []),
                         ids=lambda p: pathlib.Path(p).name)
def test_public_api_is_the_textbook_formulation(path):
    """fk / jacobian / link_frames (compiled) against the DH product and the axis formula (F12, F22, F23)."""
    model = _model_of(path)
    frames = model.frame_names
    for q in sample(model, np.random.default_rng(15), 40):
        assert np.abs(model.link_frames(q) - model.link_frames_dh_product(q)).max() < TOL
        for frame in frames:
            for reference in ("base", "link_1", "station", "tool"):
                err = np.abs(model.fk(q, frame, reference) - model.fk_dh_product(q, frame, reference)).max()
                assert err < TOL, f"{model.name}: fk({frame!r}, {reference!r}) off by {err:.2e}"
            if frame == "station":
                continue
            for expressed_in in ("base", frame, "link_2", "station"):
                err = np.abs(model.jacobian(q, expressed_in, frame)
                             - model.jacobian_from_axes(q, expressed_in, frame)).max()
                assert err < TOL, f"{model.name}: jacobian({expressed_in!r}, {frame!r}) off by {err:.2e}"


def test_public_api_rejects_what_the_textbook_rejects():
    model = RobotModel.from_yaml(YAML_FILES[0])
    for call in (model.fk, model.jacobian, model.link_frames):
        with pytest.raises(ValueError, match="q must have"):
            call(np.zeros(model.n + 1))
        with pytest.raises(ValueError, match="not finite"):
            call(np.full(model.n, np.nan))
        assert np.array_equal(call([0.0] * model.n), call(np.zeros(model.n)))   # lists convert
    for bad in ("universe", "nowhere", None):
        with pytest.raises(UnknownFrameError, match="known frames"):
            model.fk(np.zeros(model.n), bad)
        with pytest.raises(UnknownFrameError, match="known frames"):
            model.jacobian(np.zeros(model.n), "base", bad)
    T = model.fk(np.zeros(model.n))
    T[0, 0] = 99.0                                     # the caller owns what it gets
    assert model.fk(np.zeros(model.n))[0, 0] != 99.0


def test_public_api_from_several_threads():
    model = RobotModel.from_yaml(YAML_FILES[0])
    Q = sample(model, np.random.default_rng(16), 400)
    expected = model.fk_batch(Q)
    results = {}

    def work(rows):
        results[rows.start] = [model.fk(Q[i]) for i in rows]

    threads = [threading.Thread(target=work, args=(range(k, k + 100),)) for k in range(0, 400, 100)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    got = np.array([T for k in sorted(results) for T in results[k]])
    assert np.abs(got - expected).max() < TOL


def test_backend_rejects_bad_configurations():
    model = RobotModel.from_yaml(YAML_FILES[0])
    backend = KinematicsBackend(model)
    calls = (backend.tool_pose, backend.tool_jacobian, backend.tool_pose_xyz_quat_xyzw, backend.link_poses,
             lambda q: backend.jacobian(q, "tool"), lambda q: backend.frame_pose(q, "link_1"))
    for call in calls:
        with pytest.raises(ValueError, match="entries"):
            call(np.zeros(model.n + 1))
        for bad in (np.nan, np.inf):
            q = np.zeros(model.n)
            q[-1] = bad
            with pytest.raises(ValueError, match="not finite"):
                call(q)
    # a list is converted
    assert np.allclose(backend.tool_pose([0.0] * model.n), model.fk(np.zeros(model.n)))
    with pytest.raises(ValueError, match="unknown frame"):
        backend.frame_pose(np.zeros(model.n), "nowhere")
    with pytest.raises(ValueError, match="qd"):
        backend.tool_twist(np.zeros(model.n), np.full(model.n, np.nan))


def test_a_model_pickles_and_its_copy_computes_the_same():
    import pickle
    model = RobotModel.from_yaml(YAML_FILES[0])
    q = np.full(model.n, 0.3)
    T = model.fk(q)                                  # builds the compiled path first
    copy = pickle.loads(pickle.dumps(model))
    assert np.array_equal(copy.fk(q), T) and np.array_equal(copy.jacobian(q), model.jacobian(q))
