"""pinocchio_model on the odd chains of odd_chains: PublicKinematics (what RobotModel.fk /
.jacobian / .link_frames run without the compiled chain) and KinematicsBackend (the nodes')
against the textbook references and central differences, every frame and reference, the
documented fast path (a valid ndarray skips the Python check), input forms, threads, and the
exact messages; build_pinocchio_model's limits, gravity, inertias and armature."""
import threading

import numpy as np
import pytest
from odd_chains import named_pose, numeric_jacobian, odd_dh, odd_urdf, sample_q
from robot_samples import ROBOTS, load

from arm_kinematics.model import UnknownFrameError
from arm_kinematics.pinocchio_model import (
    KinematicsBackend,
    PublicKinematics,
    build_pinocchio_model,
    chain_frame,
)

TOL = 1e-12



def counted(model):
    """Count the calls of model.check_configuration made by what is built afterwards."""
    calls, original = [], model.check_configuration

    def check(q):
        calls.append(1)
        return original(q)

    model.check_configuration = check
    return calls


def rotated(R, J):
    return np.vstack((R.T @ J[:3], R.T @ J[3:]))


def unknown_message(model, name):
    return f"unknown frame {name!r}; known frames: {', '.join(model.frame_names)}"


STATION_MESSAGE = "frame 'station' is not attached to a link (it is ^B_S T = model.B_S_T)"


def test_public_fk_and_link_frames_are_the_textbook_poses(odd):
    public = PublicKinematics(odd)
    assert public.robot is odd
    names = [f for f in odd.frame_names if not f.startswith("link_") or int(f[5:]) <= odd.n]
    for q in sample_q(odd, np.random.default_rng(1), 2):
        assert np.abs(public.fk(q) - named_pose(odd, q, "tool")).max() < TOL
        frames = public.link_frames(q)
        assert frames.shape == (odd.n + 1, 4, 4)
        for k in range(odd.n + 1):
            assert np.abs(frames[k] - named_pose(odd, q, f"link_{k}")).max() < TOL
        for frame in names:
            expected = named_pose(odd, q, frame)
            for reference in ("base", "link_0", "link_2", "station", "tool"):
                relative = np.linalg.inv(named_pose(odd, q, reference)) @ expected
                assert np.abs(public.fk(q, frame, reference) - relative).max() < TOL, (frame, reference)


def test_public_jacobians_are_the_derivatives(odd):
    public = PublicKinematics(odd)
    for q in sample_q(odd, np.random.default_rng(2), 2):
        assert np.abs(public.jacobian(q) - numeric_jacobian(odd, q, "tool")).max() < 1e-8
        for tip in ("tool", "link_3"):
            J = odd.jacobian_from_axes(q, "base", tip)
            assert np.abs(J - numeric_jacobian(odd, q, tip)).max() < 1e-8
            for frame in ("base", "link_0", "link_1", "station", tip):
                R = named_pose(odd, q, frame)[:3, :3]
                assert np.abs(public.jacobian(q, frame, tip) - rotated(R, J)).max() < TOL, (frame, tip)


def test_public_calls_with_a_valid_array_skip_the_python_check():
    """The documented fast path: one finite check, no check_configuration, for a float ndarray."""
    model = odd_dh("modified")
    calls = counted(model)
    public = PublicKinematics(model)
    q = sample_q(model, np.random.default_rng(3), 1)[0]
    public.fk(q)                          # this thread's first call makes its pinocchio.Data
    calls.clear()
    answers = [public.fk(q), public.fk(q, "link_2", "link_1"), public.fk(q, "tool", "base_link"),
               public.jacobian(q), public.jacobian(q, "link_3", "link_2"), public.jacobian(q, "tool", "tool"),
               public.link_frames(q)]
    assert calls == []
    again = [public.fk(list(q)), public.fk(tuple(q), "link_2", "link_1"),
             public.fk(list(q), "tool", "base_link"),
             public.jacobian(list(q)), public.jacobian(list(q), "link_3", "link_2"),
             public.jacobian(list(q), "tool", "tool"), public.link_frames(list(q))]
    assert len(calls) == 7                 # a list goes through the check, which converts it
    for a, b in zip(answers, again, strict=True):
        assert np.array_equal(a, b)


def test_public_calls_refuse_bad_configurations_with_the_model_s_messages():
    model = odd_dh("modified")
    public = PublicKinematics(model)
    names = ", ".join(model.joint_names)
    public.fk(np.zeros(8))
    calls = (public.fk, public.jacobian, public.link_frames, lambda q: public.jacobian(q, "link_2", "tool"),
             lambda q: public.fk(q, "link_2", "link_1"))
    for call in calls:
        with pytest.raises(ValueError) as error:
            call(np.zeros(9))
        assert str(error.value) == f"q must have 8 entries ({names}), got shape (9,)"
        q = np.zeros(8)
        q[3] = np.nan
        with pytest.raises(ValueError) as error:
            call(q)
        assert str(error.value) == "q is not finite for joint(s) j4"
    assert np.array_equal(public.fk(np.zeros(8, dtype=int)), public.fk(np.zeros(8)))
    assert np.array_equal(public.jacobian(np.zeros(8, dtype=np.float32)), public.jacobian(np.zeros(8)))


def test_public_calls_refuse_unknown_frames_with_the_model_s_message():
    model = odd_dh("standard")
    public = PublicKinematics(model)
    q = np.zeros(8)
    for bad in ("nowhere", "universe", "link_9"):
        for call in (lambda b=bad: public.fk(q, b), lambda b=bad: public.fk(q, "tool", b),
                     lambda b=bad: public.jacobian(q, "base", b),
                     lambda b=bad: public.jacobian(q, b, "tool")):
            with pytest.raises(UnknownFrameError) as error:
                call()
            assert str(error.value) == unknown_message(model, bad)
    with pytest.raises(UnknownFrameError) as error:
        public.jacobian(q, "base", "station")
    assert str(error.value) == STATION_MESSAGE
    assert np.array_equal(public.fk(q, "station"), model.B_S_T)


def test_each_thread_gets_its_own_data():
    model = odd_urdf()
    public = PublicKinematics(model)
    Q = sample_q(model, np.random.default_rng(4), 40)
    results = {}

    def work(k):
        # the first call of each thread is an ndarray, the fast path: no Data yet for this thread
        first = public.jacobian(Q[k]) if k % 2 else public.fk(Q[k])
        results[k] = (first, [public.fk(q, "l3") for q in Q])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k, (first, poses) in results.items():
        expected = numeric_jacobian(model, Q[k], "tool") if k % 2 else named_pose(model, Q[k], "tool")
        assert np.abs(first - expected).max() < 1e-8
        assert max(np.abs(T - named_pose(model, q, "l3")).max() for T, q in zip(poses, Q, strict=True)) < TOL


def test_backend_poses_jacobians_and_twists(odd):
    backend = KinematicsBackend(odd)
    assert backend.robot is odd and backend.n == odd.n
    for q in sample_q(odd, np.random.default_rng(5), 2):
        T = named_pose(odd, q, "tool")
        assert np.abs(backend.tool_pose(q) - T).max() < TOL
        xyz_quat = backend.tool_pose_xyz_quat_xyzw(q)
        x, y, z, w = xyz_quat[3:]
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        assert np.abs(xyz_quat[:3] - T[:3, 3]).max() < TOL and np.abs(R - T[:3, :3]).max() < TOL
        J = numeric_jacobian(odd, q, "tool")
        assert np.abs(backend.tool_jacobian(q) - J).max() < 1e-8
        qd = np.linspace(-1.0, 1.0, odd.n)
        assert np.abs(backend.tool_twist(q, qd) - backend.tool_jacobian(q) @ qd).max() < TOL
        frames = backend.link_poses(q)
        assert frames.shape == (odd.n + 1, 4, 4)
        for k in range(odd.n + 1):
            assert np.abs(frames[k] - named_pose(odd, q, f"link_{k}")).max() < TOL
        for frame in ("tool", "link_2", "station", "base", "wrist"):
            assert np.abs(backend.frame_pose(q, frame) - named_pose(odd, q, frame)).max() < TOL, frame
        for tip in ("tool", "link_3"):
            J = odd.jacobian_from_axes(q, "base", tip)
            for frame in ("base", "link_0", "link_1", "station", tip):
                R = named_pose(odd, q, frame)[:3, :3]
                assert np.abs(backend.jacobian(q, frame, tip) - rotated(R, J)).max() < TOL, (frame, tip)
        assert np.abs(backend.jacobian(q) - odd.jacobian_from_axes(q)).max() < TOL


def test_backend_checks_configurations_rates_and_frames():
    model = odd_dh("modified")
    calls = counted(model)
    backend = KinematicsBackend(model)
    names = ", ".join(model.joint_names)
    q = np.full(8, 0.1)
    for call in (backend.tool_pose, backend.tool_pose_xyz_quat_xyzw, backend.tool_jacobian,
                 backend.link_poses, lambda q: backend.frame_pose(q, "link_2"),
                 lambda q: backend.jacobian(q, "link_1", "tool")):
        call(q)
        assert calls == []                 # a valid float array: no Python check
        assert np.array_equal(call(list(q)), call(q)) and len(calls) == 1
        calls.clear()
        with pytest.raises(ValueError) as error:
            call(np.zeros(7))
        assert str(error.value) == f"q must have 8 entries ({names}), got shape (7,)"
        bad = q.copy()
        bad[7] = np.inf
        with pytest.raises(ValueError) as error:
            call(bad)
        assert str(error.value) == "q is not finite for joint(s) j8"
        calls.clear()
    for qd in (np.zeros(7), np.full(8, np.nan)):
        with pytest.raises(ValueError) as error:
            backend.tool_twist(q, qd)
        assert str(error.value) == f"qd must be 8 finite joint rates, got {qd!r}"
    assert np.array_equal(backend.tool_twist(q, [1] * 8), backend.tool_jacobian(q) @ np.ones(8))
    for bad in ("nowhere", "universe"):
        with pytest.raises(UnknownFrameError) as error:
            backend.frame_pose(q, bad)
        assert str(error.value) == unknown_message(model, bad)
    with pytest.raises(UnknownFrameError) as error:
        backend.jacobian(q, "base", "station")
    assert str(error.value) == STATION_MESSAGE
    assert backend.frame_id("link_2") == backend.model.getFrameId("link_2") == backend.frame_id("link_2")


def test_pinocchio_model_carries_the_limits_gravity_and_inertias():
    model = odd_dh("standard")
    tree_model = build_pinocchio_model(model)
    assert tree_model.name == model.name and tree_model.nq == model.n
    assert np.array_equal(tree_model.lowerPositionLimit, model.lower)
    assert np.array_equal(tree_model.upperPositionLimit, model.upper)
    assert np.array_equal(tree_model.velocityLimit, model.velocity_limits)
    assert np.array_equal(tree_model.effortLimit, model.effort_limits)
    assert np.array_equal(tree_model.gravity.linear, model.gravity_B)
    assert np.array_equal(tree_model.gravity.angular, np.zeros(3))
    assert [tree_model.names[i] for i in range(1, model.n + 1)] == model.joint_names
    kinds = [tree_model.joints[i].shortname() for i in range(1, model.n + 1)]
    assert kinds == ["JointModelRZ" if r else "JointModelPZ" for r in model.is_revolute]
    for i in range(model.n + 1):
        assert tree_model.existFrame(chain_frame(i)) and chain_frame(i) == f"{{{i}}}"


def test_pinocchio_bodies_are_the_link_inertias_and_armature_is_optional():
    """Link i's inertia sits at post_i in joint i (mass, COM and tensor moved there), and the
    reflected rotor inertia η² I_m (F50) is Pinocchio's armature only when asked for."""
    model = load(ROBOTS / "ur5.yaml")                 # standard DH: post_i is not the identity
    tree_model = build_pinocchio_model(model)
    assert np.array_equal(tree_model.armature, np.zeros(model.n))
    for i, joint in enumerate(model.joints):
        body = tree_model.inertias[i + 1]
        R, p = model.post[i][:3, :3], model.post[i][:3, 3]
        assert body.mass == joint.inertial.mass
        assert np.abs(body.lever - (R @ joint.inertial.com + p)).max() < TOL
        assert np.abs(body.inertia - R @ joint.inertial.inertia @ R.T).max() < TOL
    puma = load(ROBOTS / "puma560.yaml")
    armature = [j.actuator.gear_ratio ** 2 * j.actuator.rotor_inertia for j in puma.joints]
    assert np.abs(build_pinocchio_model(puma, with_armature=True).armature - armature).max() < TOL
    assert np.array_equal(build_pinocchio_model(puma).armature, np.zeros(6)) and min(armature) > 0
