"""The numpy batch kernel (fast_kinematics.ChainKernel), what RobotModel's batch calls run when the
compiled chain is not built, against the textbook products of odd_chains: every factor kind
(general, quarter and half turns, tiny twists, offsets, general URDF axes), batch sizes that
differ from n, several cache chunks, and the documented factor encoding."""
import math

import numpy as np
import pytest
from odd_chains import (
    odd_dh,
    odd_dh_frames,
    odd_tool,
    odd_urdf,
    odd_urdf_frames,
    odd_urdf_tool,
    sample_q,
)
from robot_samples import ROBOTS, load

from arm_kinematics.fast_kinematics import (
    _CHUNK,
    MAT,
    RX,
    RZ,
    RZQ,
    TX,
    TZ,
    TZQ,
    ChainKernel,
    _chunks,
    factors_of_joint,
)

TOL = 1e-12
CHAINS = {"odd_modified": (lambda: odd_dh("modified"), lambda q: odd_dh_frames("modified", q), odd_tool),
          "odd_standard": (lambda: odd_dh("standard"), lambda q: odd_dh_frames("standard", q), odd_tool),
          "odd_urdf": (odd_urdf, odd_urdf_frames, odd_urdf_tool)}


@pytest.fixture(params=sorted(CHAINS))
def chain(request):
    make, frames_of, tool = CHAINS[request.param]
    return make(), frames_of, tool()


def reference(frames_of, Q):
    return np.array([frames_of(q) for q in Q])


def finite_difference_jacobian(frames_of, q, k, offset, h=1e-6):
    """[v; ω] columns of the point ^0_k T · offset by central differences of the reference."""
    J = np.zeros((6, len(q)))
    for j in range(len(q)):
        dq = np.zeros(len(q))
        dq[j] = h
        Tp, Tm = frames_of(q + dq)[k] @ offset, frames_of(q - dq)[k] @ offset
        J[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ (frames_of(q)[k] @ offset)[:3, :3].T
        J[3:, j] = W[2, 1], W[0, 2], W[1, 0]
    return J


def test_factor_lists_are_the_documented_codes():
    """(code, joint index or -1, a, b) per factor, identities dropped, q entering as RZQ/TZQ."""
    mod, std, urdf = odd_dh("modified"), odd_dh("standard"), odd_urdf()
    c, s = math.cos, math.sin
    expected = {
        (mod, 0): [(RZQ, 0, 0.4, 0.0), (TZ, -1, 0.3, 0.0)],
        (mod, 2): [(RX, -1, c(math.pi), s(math.pi)), (TX, -1, 0.2, 0.0), (RZ, -1, c(0.7), s(0.7)),
                   (TZQ, 2, 0.15, 0.0)],
        (mod, 5): [(RX, -1, 1.0, 1e-16), (TX, -1, 0.3, 0.0), (RZQ, 5, 0.0, 0.0)],
        (std, 1): [(RZQ, 1, 0.0, 0.0), (TX, -1, 1.0, 0.0), (RX, -1, c(0.3), s(0.3))],
        (std, 4): [(RZ, -1, c(math.pi / 2), 1.0), (TZQ, 4, 0.05, 0.0), (RX, -1, c(-math.pi / 2), -1.0)],
        (urdf, 0): [(RZQ, 0, 0.0, 0.0)],                   # identity origin, z axis: pre = post = I
        (urdf, 1): [(MAT, -1, urdf.pre[1], 0.0), (TZQ, 1, 0.0, 0.0), (MAT, -1, urdf.post[1], 0.0)],
    }
    for (model, i), factors in expected.items():
        got = factors_of_joint(model, i)
        assert [f[:2] for f in got] == [f[:2] for f in factors], (model.name, i, got)
        for (code, _, a, b), (_, _, a0, b0) in zip(got, factors, strict=True):
            assert np.array_equal(a, a0) and b == b0, (model.name, i, got)
            assert code != MAT or not np.array_equal(a, np.eye(4))
    assert not np.array_equal(urdf.pre[1], np.eye(4)) and not np.array_equal(urdf.post[1], np.eye(4))


def test_batch_frames_are_the_textbook_products(chain):
    model, frames_of, _ = chain
    kernel = ChainKernel(model)
    Q = sample_q(model, np.random.default_rng(1), 7)            # 7 rows: neither n nor n + 1
    expected = reference(frames_of, Q)
    frames = kernel.all_frames(Q)
    assert frames.shape == (7, model.n + 1, 4, 4)
    assert np.abs(frames - expected).max() < TOL
    for k in range(model.n + 1):
        T = kernel.frames(Q, k)
        assert T.shape == (7, 4, 4)
        assert np.abs(T - expected[:, k]).max() < TOL
        assert np.array_equal(T[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (7, 1)))


def test_batch_jacobians_are_the_derivatives_of_the_textbook_product(chain):
    model, frames_of, tool = chain
    kernel = ChainKernel(model)
    Q = sample_q(model, np.random.default_rng(2), 5)
    for tip in ("tool", f"link_{model.n - 2}"):
        k, offset = model.frame_link(tip)
        if tip == "tool":
            assert k == model.n and np.abs(offset - tool).max() < TOL
        J, tip_T = kernel.jacobians(Q, k, offset)
        assert J.shape == (5, 6, model.n) and tip_T.shape == (5, 4, 4)
        for row, q in enumerate(Q):
            assert np.abs(tip_T[row] - frames_of(q)[k] @ offset).max() < TOL
            assert np.abs(J[row] - finite_difference_jacobian(frames_of, q, k, offset)).max() < 1e-8
            assert np.abs(J[row] - model.jacobian_from_axes(q, "base", tip)).max() < TOL
            assert np.array_equal(J[row, :, k:], np.zeros((6, model.n - k)))
    Z, P, T = kernel.axes_and_frames(Q, model.n)
    assert Z.shape == P.shape == (5, model.n, 3) and T.shape == (5, 4, 4)
    for row, q in enumerate(Q):     # joint i turns about z of its motion frame ^0_{i−1}T · pre_i:
        frames = frames_of(q)       # Z is that axis, P a point on it
        for i in range(model.n):
            A = frames[i] @ model.pre[i]
            assert np.abs(Z[row, i] - A[:3, 2]).max() < TOL
            assert np.abs(np.cross(P[row, i] - A[:3, 3], A[:3, 2])).max() < TOL
    assert np.abs(T - reference(frames_of, Q)[:, model.n]).max() < TOL


@pytest.mark.parametrize("name", ["stanford.yaml", "ur5.yaml", "ur5.urdf", "puma560.yaml"])
def test_shipped_robots_in_batch_are_their_link_transform_products(name):
    model = load(ROBOTS / name)
    kernel = ChainKernel(model)
    Q = sample_q(model, np.random.default_rng(3), 4)
    frames = kernel.all_frames(Q)
    for row, q in enumerate(Q):
        T = np.eye(4)
        for i, A in enumerate(model.link_transforms(q)):
            T = T @ A
            assert np.abs(frames[row, i + 1] - T).max() < TOL


def planar_3r_closed_form(Q):
    """Craig Example 3.3: ^0_3 T of the planar 3R (L1 = 0.5, L2 = 0.4) and its tool point (L3 = 0.2)."""
    q1, q12, q123 = Q[:, 0], Q[:, 0] + Q[:, 1], Q.sum(axis=1)
    T = np.zeros((len(Q), 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = np.cos(q123), -np.sin(q123), np.sin(q123), np.cos(q123)
    T[:, 2, 2] = T[:, 3, 3] = 1.0
    T[:, 0, 3] = 0.5 * np.cos(q1) + 0.4 * np.cos(q12)
    T[:, 1, 3] = 0.5 * np.sin(q1) + 0.4 * np.sin(q12)
    joints = np.stack([np.zeros_like(q1), 0.5 * np.cos(q1), T[:, 0, 3]], axis=1), \
        np.stack([np.zeros_like(q1), 0.5 * np.sin(q1), T[:, 1, 3]], axis=1)
    tip = T[:, :2, 3] + 0.2 * np.stack([np.cos(q123), np.sin(q123)], axis=1)
    J = np.zeros((len(Q), 6, 3))
    J[:, 0] = -(tip[:, 1, None] - joints[1])       # ẑ × (p_tip − p_j)
    J[:, 1] = tip[:, 0, None] - joints[0]
    J[:, 5] = 1.0
    return T, J


def test_many_configurations_run_in_cache_sized_chunks():
    """Rows across three chunks of _CHUNK, each its own configuration: every row is computed."""
    N = 2 * _CHUNK + 5
    assert _chunks(N) == [(0, _CHUNK), (_CHUNK, 2 * _CHUNK), (2 * _CHUNK, N)]
    assert _chunks(3) == [(0, 3)]
    model = load(ROBOTS / "planar_3r.yaml")
    kernel = ChainKernel(model)
    Q = sample_q(model, np.random.default_rng(4), N)
    T, J = planar_3r_closed_form(Q)
    assert np.abs(kernel.frames(Q, 3) - T).max() < TOL
    assert np.abs(kernel.all_frames(Q)[:, 3] - T).max() < TOL
    J_kernel, tip = kernel.jacobians(Q, 3, model.N_T_T)
    assert np.abs(J_kernel - J).max() < TOL
    assert np.abs(tip - T @ model.N_T_T).max() < TOL


def test_no_configurations_give_empty_batches():
    model = odd_dh("modified")
    kernel = ChainKernel(model)
    Q = np.zeros((0, model.n))
    assert kernel.frames(Q, model.n).shape == (0, 4, 4)
    assert kernel.all_frames(Q).shape == (0, model.n + 1, 4, 4)
    assert kernel.jacobians(Q, model.n, np.eye(4))[0].shape == (0, 6, model.n)
