"""Contracts of velocities.py's Jacobian analysis (issue 14's mutation holes): what
singularity_report passes to the model, how it scales and signs what it reports, its exact message,
and the rank-deficient cases of condition_number, without a RuntimeWarning."""

import os

import numpy as np
import pytest

from arm_kinematics.model import RobotModel
from arm_kinematics.velocities import (
    condition_number,
    jacobian_from_propagation,
    manipulability,
    singularity_report,
)

PUMA_560 = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "config", "robots", "puma560.yaml")


class GivenJacobian:
    """A model that answers one fixed Jacobian and records how it was asked for it."""

    joint_names = ("a", "b", "c")

    def __init__(self, J):
        self.J = np.array(J, dtype=float)
        self.asked = []

    def jacobian(self, q, frame="base", tip="tool"):
        self.asked.append((tuple(q), frame, tip))
        return self.J          # the report must not change the model's array


@pytest.mark.filterwarnings("error")      # a division by σ_min = 0 would warn
def test_condition_number_of_a_rank_deficient_jacobian_is_inf_without_a_warning():
    assert condition_number(np.diag([3.0, 2.0, 0.0])) == np.inf
    assert condition_number(np.zeros((2, 2))) == np.inf
    assert condition_number(np.diag([3.0, 2.0, 0.5])) == 6.0     # σ_max / σ_min, not σ_1
    assert manipulability(np.diag([3.0, 2.0, 0.5])) == 3.0


def test_the_report_asks_for_the_frame_and_tip_and_scales_only_the_linear_rows():
    J = np.zeros((6, 3))
    J[0, 0], J[3, 1], J[5, 2] = 4.0, 1.0, 0.5      # v_x from joint a, ω_x from b, ω_z from c
    model = GivenJacobian(J)
    report = singularity_report(model, [0.1, 0.2, 0.3], threshold=0.25, frame="link_1", tip="wrist",
                                length_scale=2.0)
    assert model.asked == [((0.1, 0.2, 0.3), "link_1", "wrist")]
    np.testing.assert_array_equal(model.J, J)                        # not scaled in place
    np.testing.assert_allclose(report.singular_values, [2.0, 1.0, 0.5], rtol=0, atol=1e-15)
    assert report.sigma_min == 0.5 and report.condition_number == 4.0
    assert report.manipulability == pytest.approx(1.0, abs=1e-15) and not report.near_singular
    np.testing.assert_allclose(report.joint_direction, [0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(report.cartesian_direction, [0, 0, 0, 0, 0, 1.0], atol=1e-15)
    assert report.joints_involved == ("c",)


def test_the_weakest_direction_is_signed_by_its_largest_joint_component():
    rng = np.random.default_rng(41)
    for _ in range(20):
        model = GivenJacobian(rng.normal(size=(6, 3)))
        report = singularity_report(model, [0.0] * 3)
        d, c = report.joint_direction, report.cartesian_direction
        assert d[np.argmax(np.abs(d))] > 0.0
        # the pair stays a singular pair: J d = σ_min c
        np.testing.assert_allclose(model.J @ d, report.sigma_min * c, atol=1e-12)


@pytest.mark.filterwarnings("error")
def test_a_singular_jacobian_is_reported_with_an_infinite_condition_number():
    J = np.zeros((6, 3))
    J[0, 0], J[0, 1], J[3, 2] = 1.0, 1.0, 2.0        # joints a and b move the tool the same way
    report = singularity_report(GivenJacobian(J), [0.0] * 3)
    assert report.sigma_min == pytest.approx(0.0, abs=1e-15) and report.near_singular
    assert report.condition_number == np.inf or report.condition_number > 1e15
    np.testing.assert_allclose(report.joint_direction, [2 ** -0.5, -(2 ** -0.5), 0.0], atol=1e-15)
    assert report.joints_involved == ("a", "b")
    exact = np.zeros((6, 3))
    exact[0, 0] = 1.0
    assert singularity_report(GivenJacobian(exact), [0.0] * 3).condition_number == np.inf


def test_near_singular_is_strictly_below_the_threshold():
    J = np.diag([3.0, 2.0, 0.5])
    J = np.vstack((J, np.zeros((3, 3))))
    assert not singularity_report(GivenJacobian(J), [0.0] * 3, threshold=0.5).near_singular
    assert singularity_report(GivenJacobian(J), [0.0] * 3, threshold=0.5000001).near_singular


def test_the_message_says_what_the_fields_say():
    J = np.zeros((6, 3))
    J[0, 0], J[3, 1], J[5, 2], J[5, 1] = 4.0, 1.0, -0.5, 0.2
    report = singularity_report(GivenJacobian(J), [0.0] * 3, threshold=1.0, frame="base", tip="tool0")
    d = report.joint_direction
    combo = " ".join(f"{c:+.3f}·{n}" for c, n in zip(d, "abc", strict=True) if abs(c) >= 0.1)
    assert report.message == (
        f"NEAR-SINGULAR: sigma_min = {report.sigma_min:.3e} (< 1); weakest joint-rate direction {combo} "
        f"(moves tool0 least); weakest [v; w] direction in base: "
        f"{np.array2string(report.cartesian_direction, precision=3)}")
    regular = singularity_report(GivenJacobian(J), [0.0] * 3, threshold=1e-3)
    assert regular.message.startswith(f"regular: sigma_min = {regular.sigma_min:.3e} (>= 0.001); ")
    assert "·b" in combo and "·c" in combo and "·a" not in combo


@pytest.mark.parametrize("scale", [0.0, -1.0, float("nan")])
def test_length_scale_must_be_positive(scale):
    with pytest.raises(ValueError, match=r"^length_scale must be > 0 m, got "):
        singularity_report(GivenJacobian(np.eye(6)[:, :3]), [0.0] * 3, length_scale=scale)


def test_the_propagated_jacobian_of_the_base_frame_is_zero():
    # no joint moves {0}: the recursion runs no step, and its zero start is the answer
    model = RobotModel.from_yaml(PUMA_560)
    q = np.array([0.3, -0.7, 0.4, 0.9, 1.2, -0.5])
    for tip in ("link_0", "base"):
        np.testing.assert_array_equal(jacobian_from_propagation(model, q, tip=tip), np.zeros((6, 6)))
    np.testing.assert_allclose(jacobian_from_propagation(model, q), model.jacobian(q), rtol=0, atol=1e-12)
