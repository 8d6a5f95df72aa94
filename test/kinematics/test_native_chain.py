"""The compiled chain kernel (arm_kinematics._native.chain) against the Python formulations.

FK and Jacobians: test_fk_pinocchio.py holds the public API (the kernel) to Pinocchio and to the
textbook products at 1e-12; here, what only the kernel does: argument handling in C, the
fallback when it is not built, threads, reference cycles. Numeric IK: the compiled solver and
``solve_numeric_reference`` (numpy on Pinocchio, the same steps and the same SplitMix64
restarts) on seeded goals; every answer is checked by the model's textbook FK
(``fk_dh_product``), independent of both.
"""
import gc
import threading
import weakref

import numpy as np
import pytest
from robot_samples import ROBOTS, S_B_T, load, sample

import arm_kinematics._native as native_module
from arm_kinematics import RobotModel
from arm_kinematics.ik import solve_ik
from arm_kinematics.ik.goals import pose_errors
from arm_kinematics.ik.numeric import SplitMix64, backend_for

TOL = 1e-12


def reference_solve(model, T, **kwargs):
    """solve_ik with the numeric reference formulation (the compiled solver switched off)."""
    backend = backend_for(model)
    backend.use_compiled = False
    try:
        return solve_ik(model, T, solver="numeric", **kwargs)
    finally:
        backend.use_compiled = True


def check_answer(model, r, T, tip="tool"):
    assert model.within_limits(r.q)
    ep, eo = pose_errors(model.fk_dh_product(r.q, tip), T)
    assert ep <= 1e-5 and eo <= 1e-5
    assert r.position_error == pytest.approx(ep, abs=1e-12)


# ---- FK and Jacobians -----------------------------------------------------------------------
def test_every_input_form_gives_the_same_answer():
    m = load(ROBOTS / "puma560.yaml")
    q = np.array([0.3, -0.7, 0.2, 1.1, -0.4, 0.9])
    T, J = m.fk_dh_product(q), m.jacobian_from_axes(q)
    strided = np.zeros((6, 2))
    strided[:, 0] = q
    for form in (q, q.tolist(), tuple(q), strided[:, 0], np.ascontiguousarray(q[::-1])[::-1],
                 q.view(q.dtype.newbyteorder()).byteswap()):      # big-endian float64
        assert np.abs(m.fk(form) - T).max() < TOL
        assert np.abs(m.jacobian(form) - J).max() < TOL
    assert np.array_equal(m.fk(np.zeros(6, dtype=int)), m.fk(np.zeros(6)))
    q32 = q.astype(np.float32)                            # converted, as check_configuration does
    assert np.abs(m.fk(q32) - m.fk_dh_product(q32)).max() < TOL
    Q = sample(m, np.random.default_rng(1), 5)
    assert np.abs(m.fk_batch(np.asfortranarray(Q)) - m.fk_batch(Q)).max() == 0.0
    assert np.abs(m.fk_batch(Q.tolist()) - m.fk_batch(Q)).max() == 0.0
    assert m.fk_batch(np.zeros((0, 6))).shape == (0, 4, 4)


def test_keywords_and_bad_arguments():
    m = load(ROBOTS / "puma560.yaml")
    q = np.zeros(6)
    T = m.fk(q=q, reference="link_1", frame="tool")
    assert np.abs(T - m.fk_dh_product(q, "tool", "link_1")).max() < TOL
    assert np.array_equal(m.jacobian(q, tip="link_3"), m.jacobian(q, "base", "link_3"))
    with pytest.raises(TypeError, match="unexpected keyword"):
        m.fk(q, where="tool")
    with pytest.raises(TypeError, match="multiple values"):
        m.fk(q, "tool", frame="tool")
    with pytest.raises(TypeError, match="missing required"):
        m.jacobian()
    with pytest.raises(ValueError, match="q must have 6 entries"):
        m.fk(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="not finite for joint.*joint_3"):
        m.jacobian([0, 0, np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="row"):
        m.jacobian_batch(np.array([[0.0] * 6, [np.nan] * 6]))
    with pytest.raises(ValueError, match="not attached to a link"):
        m.jacobian(q, "base", "station")


def test_station_and_tool_frames(station_robot_path):
    m = RobotModel.from_yaml(station_robot_path)
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    assert np.abs(m.fk(q, "tool", "station") - S_B_T @ m.fk_dh_product(q)).max() < 1e-14
    assert np.abs(m.fk(q, "station") - m.B_S_T).max() == 0.0
    for frame in ("station", "tool", "link_2"):
        assert np.abs(m.jacobian(q, frame) - m.jacobian_from_axes(q, frame)).max() < TOL


def test_several_threads_share_one_kernel():
    m = load(ROBOTS / "panda.yaml")
    Q = sample(m, np.random.default_rng(2), 2000)
    expected = m.jacobian_batch(Q, "tool")
    results = {}

    def work(k):
        results[k] = (m.jacobian_batch(Q, "tool"), np.array([m.jacobian(q, "tool") for q in Q[:200]]))

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for batch, single in results.values():
        assert np.array_equal(batch, expected) and np.array_equal(single, expected[:200])


def test_a_model_and_its_kernel_are_collected():
    """model.fk is the kernel's method and the kernel holds the model's checks: a cycle the
    garbage collector must be able to break (the kernel takes part in GC)."""
    m = load(ROBOTS / "ur5.yaml")
    m.fk(np.zeros(6))
    solve_ik(m, m.fk(np.full(6, 0.3)), solver="numeric")
    ref = weakref.ref(m)
    del m
    gc.collect()
    assert ref() is None


def test_without_the_kernel_the_python_paths_answer(monkeypatch):
    """A build without the compiler: one warning, Pinocchio / numpy / the reference IK answer."""
    monkeypatch.setitem(native_module._loaded, "chain", None)
    del native_module._loaded["chain"]

    def refuse(name):
        raise ImportError(f"no module {name}")

    monkeypatch.setattr(native_module.importlib, "import_module", refuse)
    m = load(ROBOTS / "panda.yaml")
    with pytest.warns(RuntimeWarning, match="not built"):
        assert m.native is None
    q = sample(m, np.random.default_rng(3), 1)[0]
    assert np.abs(m.fk(q) - m.fk_dh_product(q)).max() < TOL
    assert np.abs(m.jacobian(q, "tool") - m.jacobian_from_axes(q, "tool")).max() < TOL
    assert np.abs(m.fk_batch(q[None])[0] - m.fk_dh_product(q)).max() < TOL
    r = solve_ik(m, m.fk(q), solver="numeric", timeout=1.0)
    assert r.success
    check_answer(m, r, m.fk(q))


@pytest.mark.parametrize("name", ["stanford.yaml", "ur5.urdf"])
def test_the_fallback_paths_are_the_textbook_formulation(name):
    """What answers without the kernel: Pinocchio for single calls, numpy ChainKernel for batches."""
    from arm_kinematics.fast_kinematics import ChainKernel
    from arm_kinematics.pinocchio_model import PublicKinematics
    m = load(ROBOTS / name)
    fallback, kernel = PublicKinematics(m), ChainKernel(m)
    Q = sample(m, np.random.default_rng(4), 20)
    for k, q in enumerate(Q):
        assert np.abs(fallback.link_frames(q) - m.link_frames_dh_product(q)).max() < TOL
        assert np.abs(kernel.all_frames(Q[k:k + 1])[0] - m.link_frames_dh_product(q)).max() < TOL
        for frame in ("tool", "link_2"):
            assert np.abs(fallback.fk(q, frame, "station") - m.fk_dh_product(q, frame, "station")).max() < TOL
            J = m.jacobian_from_axes(q, "link_1", frame)
            assert np.abs(fallback.jacobian(q, "link_1", frame) - J).max() < TOL
            batch, _ = kernel.jacobians(Q[k:k + 1], *m.frame_link(frame))
            assert np.abs(batch[0] - m.jacobian_from_axes(q, "base", frame)).max() < TOL


# ---- numeric IK: compiled against the reference ------------------------------------------------
def test_splitmix64_reference_values():
    # SplitMix64 seeded with 0: first outputs 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4 (published vectors)
    rng = SplitMix64(0)
    assert rng.uniform() == (0xE220A8397B1DCDAF >> 11) * 2.0 ** -53
    assert rng.uniform() == (0x6E789E6AA1B965F4 >> 11) * 2.0 ** -53


@pytest.mark.parametrize("name", ["ur5.yaml", "panda.yaml", "puma560.yaml", "ur5.urdf"])
def test_compiled_and_reference_solvers_agree(name):
    m = load(ROBOTS / name)
    tip = "tool0" if name.endswith(".urdf") else "tool"
    rng = np.random.default_rng(31)
    seed = 0.5 * (m.lower + m.upper)
    same = 0
    Q = sample(m, rng, 40)
    for q in Q:
        T = m.fk(q, tip)
        a = solve_ik(m, T, seed=seed, tip=tip, solver="numeric", timeout=2.0, random_seed=5)
        b = reference_solve(m, T, seed=seed, tip=tip, timeout=2.0, random_seed=5)
        assert a.success and b.success, (a.message, b.message)
        check_answer(m, a, T, tip)
        check_answer(m, b, T, tip)
        # the same steps from the same starts: the same descent, unless rounding tips a restart
        same += a.attempts == b.attempts and np.abs(a.q - b.q).max() < 1e-6
    assert same >= 0.95 * len(Q)          # 100 % on x86-64 here, restarts included


@pytest.mark.parametrize("solve", [solve_ik, reference_solve], ids=["compiled", "reference"])
def test_timeout_and_attempt_caps(solve):
    m = load(ROBOTS / "panda.yaml")
    T = np.eye(4)
    T[:3, 3] = [0.95, 0.0, 0.333]           # inside the reach ball, beyond the true reach
    solve(m, m.fk(np.zeros(7)))
    r = solve(m, T, timeout=0.01)
    assert r.status == "TIMED_OUT" and 0.01 <= r.solve_time < 0.26 and m.within_limits(r.best_q)
    assert r.position_error == pytest.approx(pose_errors(m.fk_dh_product(r.best_q), T)[0], abs=1e-9)
    r = solve(m, T, timeout=10.0, max_attempts=4)
    assert r.status == "NO_IK_SOLUTION" and r.attempts == 4


@pytest.mark.parametrize("solve", [solve_ik, reference_solve], ids=["compiled", "reference"])
def test_inner_tip_and_station_goal(solve, station_robot_path):
    m = load(ROBOTS / "panda.yaml")
    seed = 0.5 * (m.lower + m.upper)
    q = np.random.default_rng(8).uniform(m.lower, m.upper)
    T = m.fk(q, "link_6")                   # 6 joints for a 6-D goal; joint 7 keeps the seed
    r = solve(m, T, seed=seed, tip="link_6", timeout=1.0)
    assert r.success and np.array_equal(r.q[6:], seed[6:])
    check_answer(m, r, T, "link_6")
    s = RobotModel.from_yaml(station_robot_path)
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    r = solve(s, S_B_T @ s.fk(q), goal_frame="station", seed=q + 0.3, timeout=1.0)
    assert r.success
    check_answer(s, r, s.fk_dh_product(q))


def test_solvers_in_several_threads_give_the_same_answers():
    m = load(ROBOTS / "panda.yaml")
    goals = m.fk_batch(sample(m, np.random.default_rng(9), 60))
    expected = [solve_ik(m, T, timeout=2.0).q for T in goals]
    results = {}

    def work(k):
        results[k] = [solve_ik(m, T, timeout=2.0).q for T in goals]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for answers in results.values():
        assert all(np.array_equal(a, b) for a, b in zip(answers, expected, strict=True))
