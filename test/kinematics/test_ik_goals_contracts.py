"""Contracts of ik/goals.check_transform that the IK tests do not reach (issue 14's sampled
mutation holes): integer input comes back as floats, a goal whose rotation has exact zeros
where a cofactor divides is a rotation like any other, and tip_attachment's frames."""

import numpy as np
import pytest
from robot_samples import ROBOTS, load

from arm_kinematics.ik.goals import check_transform, tip_attachment


def test_an_integer_transform_is_returned_as_floats():
    T = check_transform(np.eye(4, dtype=int), "T_goal")
    assert T.dtype == np.float64
    np.testing.assert_array_equal(T, np.eye(4))


@pytest.mark.parametrize("R", [
    [[0, -1, 0], [1, 0, 0], [0, 0, 1]],        # a quarter turn about z: r00 = 0 exactly
    [[0, 0, 1], [1, 0, 0], [0, 1, 0]],         # a cyclic permutation: no diagonal at all
])
def test_exact_zeros_in_the_rotation_are_accepted(R):
    T = np.eye(4)
    T[:3, :3] = R
    np.testing.assert_array_equal(check_transform(T, "T_goal"), T)
    T[:3, 0] *= -1.0                          # the same with one axis flipped is a reflection
    with pytest.raises(ValueError) as info:
        check_transform(T, "T_goal")
    assert str(info.value) == "T_goal: rotation part is a reflection (det = -1), not a rotation"


def test_a_tip_is_any_frame_on_links_1_to_n_and_nothing_fixed_to_the_base():
    model = load(ROBOTS / "ur5.urdf")
    for frame, link in (("shoulder_link", 1), ("link_1", 1), ("forearm_link", 3), ("tool0", 6)):
        k, offset = tip_attachment(model, frame)
        assert k == link
        np.testing.assert_allclose(model.fk(np.full(6, 0.3), frame),
                                   model.fk(np.full(6, 0.3), f"link_{k}") @ offset, rtol=0, atol=1e-12)
    with pytest.raises(ValueError) as info:
        tip_attachment(model, "base_link_inertia")
    assert str(info.value) == ("tip: 'base_link_inertia' is fixed to the base and cannot be placed by "
                               "the joints")
    with pytest.raises(ValueError) as info:
        tip_attachment(model, 3)
    assert str(info.value) == "tip: must be a frame name, got 3"
