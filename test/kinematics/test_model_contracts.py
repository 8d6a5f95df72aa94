"""RobotModel's contracts on the odd chains of odd_chains (general twists, offsets, prismatic
joints, general URDF axes): the textbook formulations (link_transform, link_frames_dh_product,
fk_dh_product, jacobian_from_axes) and the batch calls without the compiled kernel, against
the references written in odd_chains and central differences; and the checks' exact messages.
"""
import pickle

import numpy as np
import pytest
from odd_chains import (
    ODD_TABLE,
    ODD_URDF_JOINTS,
    _axis_motion,
    _rpy,
    _trans,
    dh_link,
    named_pose,
    numeric_jacobian,
    odd_dh,
    odd_dh_tree,
    odd_station,
    odd_urdf,
    sample_q,
)

from arm_kinematics import RobotModel
from arm_kinematics.fast_kinematics import ChainKernel
from arm_kinematics.robot_description import description_from_dict

TOL = 1e-12



def without_kernel(model):
    """The model as a build without the compiled chain sees it (what RobotModel.native caches)."""
    model._native = False
    return model


def frame_names(model):
    return [f for f in model.frame_names if not f.startswith("link_") or int(f[5:]) <= model.n]


def test_link_transforms_are_the_textbook_matrices(odd):
    q = sample_q(odd, np.random.default_rng(1), 1)[0]
    got = odd.link_transforms(q)
    assert len(got) == odd.n
    for i in range(1, odd.n + 1):
        if odd.dh_convention == "urdf":
            _, kind, xyz, rpy, axis = ODD_URDF_JOINTS[i - 1]
            expected = _trans(*xyz) @ _rpy(*rpy) @ _axis_motion(kind, axis, q[i - 1])
        else:
            expected = dh_link(odd.dh_convention, ODD_TABLE[i - 1], q[i - 1])
        assert np.abs(odd.link_transform(i, q[i - 1]) - expected).max() < TOL, i
        assert np.abs(got[i - 1] - expected).max() < TOL, i
    for i in (0, odd.n + 1):
        with pytest.raises(ValueError) as error:
            odd.link_transform(i, 0.0)
        assert str(error.value) == f"i must be a joint number 1..{odd.n}, got {i}"


def test_textbook_fk_of_every_named_frame_in_every_reference(odd):
    for q in sample_q(odd, np.random.default_rng(2), 3):
        frames = odd.link_frames_dh_product(q)
        assert frames.shape == (odd.n + 1, 4, 4)
        for k in range(odd.n + 1):
            assert np.abs(frames[k] - named_pose(odd, q, f"link_{k}")).max() < TOL
        for frame in frame_names(odd):
            expected = named_pose(odd, q, frame)
            assert np.abs(odd.fk_dh_product(q, frame) - expected).max() < TOL, frame
            for reference in ("link_2", "station", "tool", "base"):
                relative = np.linalg.inv(named_pose(odd, q, reference)) @ expected
                got = odd.fk_dh_product(q, frame, reference)
                assert np.abs(got - relative).max() < TOL, (frame, reference)


def test_textbook_jacobian_is_the_derivative_of_the_pose(odd):
    for q in sample_q(odd, np.random.default_rng(3), 2):
        for tip in ("tool", "link_3", "wrist"):
            J_base = numeric_jacobian(odd, q, tip)
            J = odd.jacobian_from_axes(q, "base", tip)
            assert J.shape == (6, odd.n)
            assert np.abs(J - J_base).max() < 1e-8, tip
            k = odd.frame_link(tip)[0]
            assert np.array_equal(J[:, k:], np.zeros((6, odd.n - k)))
            for frame in ("link_1", "station", tip):
                R = named_pose(odd, q, frame)[:3, :3]
                expected = np.vstack((R.T @ J_base[:3], R.T @ J_base[3:]))
                assert np.abs(odd.jacobian_from_axes(q, frame, tip) - expected).max() < 1e-8, (frame, tip)
                assert np.abs(odd.jacobian_from_axes(q, frame, tip)
                              - np.vstack((R.T @ J[:3], R.T @ J[3:]))).max() < TOL


def test_joint_axes_pass_through_the_motion_frames(odd):
    q = sample_q(odd, np.random.default_rng(4), 1)[0]
    Z, P = odd.joint_axes(odd.link_frames_dh_product(q))
    frames = [named_pose(odd, q, f"link_{k}") for k in range(odd.n + 1)]
    for i in range(odd.n):
        # joint i + 1 moves frame {i + 1} about Z_i through P_i: a rotation keeps P_i, and the
        # derivative of the next frame's origin is Z_i × (p − P_i) (revolute) or Z_i (prismatic)
        dq = np.zeros(odd.n)
        dq[i] = 1e-6
        p_plus = named_pose(odd, q + dq, f"link_{i + 1}")[:3, 3]
        p_minus = named_pose(odd, q - dq, f"link_{i + 1}")[:3, 3]
        v = (p_plus - p_minus) / 2e-6
        p = frames[i + 1][:3, 3]
        expected = np.cross(Z[i], p - P[i]) if odd.is_revolute[i] else Z[i]
        assert np.abs(v - expected).max() < 1e-8, i
        assert abs(np.linalg.norm(Z[i]) - 1.0) < TOL


def test_batch_calls_without_the_kernel_are_the_textbook_ones(odd):
    model = without_kernel(odd)
    Q = sample_q(model, np.random.default_rng(5), 3)
    assert model.native is None and isinstance(model.kernel, ChainKernel) and model.kernel is model.kernel
    frames = model.link_frames_batch(Q)
    assert frames.shape == (3, model.n + 1, 4, 4)
    for frame in frame_names(model):
        T = model.fk_batch(Q, frame)
        assert T.shape == (3, 4, 4)
        for row, q in enumerate(Q):
            assert np.abs(T[row] - named_pose(model, q, frame)).max() < TOL, frame
    for row, q in enumerate(Q):
        assert np.abs(frames[row] - model.link_frames_dh_product(q)).max() < TOL
    for tip in ("tool", "link_2"):
        for frame in ("base", "link_3", "station", "tool"):
            J = model.jacobian_batch(Q, frame, tip)
            assert J.shape == (3, 6, model.n)
            for row, q in enumerate(Q):
                assert np.abs(J[row] - model.jacobian_from_axes(q, frame, tip)).max() < TOL, (frame, tip)
    with pytest.raises(ValueError, match=r"Q must have shape \(N, "):
        model.link_frames_batch(np.zeros((2, model.n + 1)))
    with pytest.raises(ValueError, match="not finite in row"):
        model.jacobian_batch(np.full((2, model.n), np.nan))


def test_batch_calls_run_the_compiled_kernel_when_it_is_built():
    """Bit for bit the compiled chain's answer (the numpy kernel rounds differently here)."""
    model = odd_dh("modified")
    native = model.native
    assert native is not None            # built by ./arm setup (test_native_kernels)
    Q = sample_q(model, np.random.default_rng(6), 50)
    fallback = ChainKernel(model)
    assert np.array_equal(model.link_frames_batch(Q), native.link_frames_batch(Q))
    assert not np.array_equal(model.link_frames_batch(Q), fallback.all_frames(Q))
    assert np.array_equal(model.fk_batch(Q, "tool"), native.fk_batch(Q, "tool"))
    assert not np.array_equal(model.fk_batch(Q, "tool"), fallback.frames(Q, model.n) @ model.N_T_T)
    J = native.jacobian_batch(Q, "link_2", "tool")
    assert np.array_equal(model.jacobian_batch(Q, "link_2", "tool"), J)


def test_configuration_checks_name_the_problem():
    model = odd_dh("modified")
    names = ", ".join(model.joint_names)
    assert model.check_configuration([0, 1, 2, 3, 4, 5, 6, 7]).dtype == np.float64
    assert np.array_equal(model.check_configuration(["0.5"] * 8), np.full(8, 0.5))
    with pytest.raises(ValueError) as error:
        model.check_configuration(np.zeros((2, 4)))
    assert str(error.value) == f"q must have 8 entries ({names}), got shape (2, 4)"
    q = np.zeros(8)
    q[[2, 6]] = np.nan, -np.inf
    with pytest.raises(ValueError) as error:
        model.check_configuration(q)
    assert str(error.value) == "q is not finite for joint(s) j3, j7"
    Q = model.check_batch([[0] * 8, ["0.25"] * 8])
    assert Q.dtype == np.float64 and np.array_equal(Q[1], np.full(8, 0.25))
    for shape in ((8,), (3, 7), (1, 2, 8)):
        with pytest.raises(ValueError) as error:
            model.check_batch(np.zeros(shape))
        assert str(error.value) == f"Q must have shape (N, 8), got {shape}"
    Q = np.zeros((15, 8))
    Q[[1, 3], 0] = np.nan
    with pytest.raises(ValueError) as error:
        model.check_batch(Q)
    assert str(error.value) == "Q is not finite in row(s) [1, 3]"
    Q[:, 5] = np.inf                          # every row: the message lists the first 10
    with pytest.raises(ValueError) as error:
        model.check_batch(Q)
    assert str(error.value) == f"Q is not finite in row(s) {list(range(10))}"


def test_within_limits_is_inclusive_and_widened_by_the_tolerance():
    model = odd_dh("modified")
    assert model.within_limits(model.lower) and model.within_limits(model.upper)
    for bound, step in ((model.lower, -1e-9), (model.upper, 1e-9)):
        for j in (0, 2, 7):
            q = bound.copy()
            q[j] += step
            assert not model.within_limits(q)
            assert model.within_limits(q, tolerance=1e-9) and not model.within_limits(q, tolerance=5e-10)
    assert model.within_limits([0.0] * 8) is True


def test_a_pickle_holds_the_constants_only():
    """The same bytes whether or not the compiled paths and the batch kernel were built."""
    fresh = odd_dh("standard")
    used = odd_dh("standard")
    q = np.zeros(8)
    used.fk(q), used.jacobian(q), used.link_frames(q), used.kernel
    assert pickle.dumps(fresh) == pickle.dumps(used)
    copy = pickle.loads(pickle.dumps(used))
    assert np.array_equal(copy.fk(q), used.fk(q)) and copy.fk is not used.fk


def test_model_attributes_of_the_table():
    model = odd_dh("standard")
    assert repr(model) == "RobotModel('odd_standard', standard, 8 joints)"
    assert model.joint_names == [row[0] for row in ODD_TABLE]
    assert model.joint_types == [row[1] for row in ODD_TABLE]
    assert model.is_revolute.tolist() == [row[1] == "revolute" for row in ODD_TABLE]
    assert not model.is_continuous.any() and odd_urdf().is_continuous.tolist() == [False, False, False, True]
    assert np.array_equal(model.velocity_limits, np.full(8, 2.0))
    assert np.array_equal(model.acceleration_limits, np.full(8, 8.0))
    assert np.array_equal(model.jerk_limits, np.full(8, 40.0))
    assert np.array_equal(model.effort_limits, np.full(8, 20.0))
    assert np.array_equal(model.lower[:3], [-2.5, -2.5, -0.3])
    assert np.array_equal(model.upper[:3], [2.5, 2.5, 0.4])
    for array in (model.lower, model.upper, model.is_revolute, model.link_axes, model.pre[0], model.post[0]):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0
    # gravity in {B}: the station turns {B} by 0.7 rad about z_S, so g_B = Rz(0.7)ᵀ g_S
    tree = odd_dh_tree("standard")
    tree["gravity"] = [1.0, 0.0, -9.81]
    model = RobotModel(description_from_dict(tree))
    assert np.abs(model.gravity_S - [1.0, 0.0, -9.81]).max() == 0.0
    assert np.abs(model.gravity_B - [np.cos(0.7), -np.sin(0.7), -9.81]).max() < TOL
    assert np.abs(model.S_B_T - odd_station()).max() < TOL
    assert np.abs(model.B_S_T - np.linalg.inv(odd_station())).max() < TOL


def test_an_unknown_convention_is_refused():
    model = odd_dh("modified")
    description = model.description.__class__(**{**model.description.__dict__, "dh_convention": "craig"})
    with pytest.raises(ValueError) as error:
        RobotModel(description)
    assert str(error.value) == "dh_convention must be modified, standard or urdf, got 'craig'"


def test_link_axes_are_the_joint_axes_seen_from_the_link_frames(odd):
    """link_axes[i] = ^iẐ_i and link_axis_points[i] a point of joint i's axis, both in link frame {i}."""
    q = sample_q(odd, np.random.default_rng(7), 1)[0]
    Z, P = odd.joint_axes(odd.link_frames_dh_product(q))
    assert odd.link_axes.shape == odd.link_axis_points.shape == (odd.n, 3)
    for i in range(odd.n):
        T = named_pose(odd, q, f"link_{i + 1}")
        assert np.abs(T[:3, :3] @ odd.link_axes[i] - Z[i]).max() < TOL
        point = T[:3, :3] @ odd.link_axis_points[i] + T[:3, 3]
        assert np.abs(np.cross(Z[i], point - P[i])).max() < TOL
    if odd.dh_convention == "modified":
        assert np.array_equal(odd.link_axes, np.tile([0.0, 0.0, 1.0], (odd.n, 1)))
        assert np.array_equal(odd.link_axis_points, np.zeros((odd.n, 3)))


def test_textbook_defaults_are_the_tool_in_the_base(odd):
    q = sample_q(odd, np.random.default_rng(8), 1)[0]
    assert np.abs(odd.fk_dh_product(q) - named_pose(odd, q, "tool")).max() < TOL
    assert np.abs(odd.jacobian_from_axes(q) - numeric_jacobian(odd, q, "tool")).max() < 1e-8
    assert np.abs(odd.jacobian_from_axes(q, tip="link_2") - numeric_jacobian(odd, q, "link_2")).max() < 1e-8
    R = named_pose(odd, q, "link_3")[:3, :3]
    J = numeric_jacobian(odd, q, "tool")
    assert np.abs(odd.jacobian_from_axes(q, "link_3") - np.vstack((R.T @ J[:3], R.T @ J[3:]))).max() < 1e-8
