"""Bad input to the rigid-body helpers (F26–F30) is a ValueError naming the argument (found by
mutation testing, docs/mutation.md: the names were never checked), and the checks' edges: a
tensor asymmetric by 1e-7 relative is refused (rounding is 1e-16), a 1-D point list is refused."""
import inspect

import numpy as np
import pytest

from arm_dynamics import accelerations, inertia

ROTATION = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
TENSOR = np.diag([2.0, 3.0, 4.0])
# a valid value per argument name; the bad value of each kind below
VALID = {"A_B_R": ROTATION, "B_I": TENSOR, "C_I": TENSOR, "mass": 2.0, "x_length": 0.3, "y_length": 0.2,
         "z_length": 0.1, "radius": 0.05, "height": 0.4, "length": 0.5, "axis": "y"}
BAD = {"A_B_R": np.ones((3, 3)), "B_I": np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
       "axis": "w"}
BAD["C_I"] = BAD["B_I"]
FUNCTIONS = [accelerations.point_acceleration, accelerations.point_acceleration_fixed_in_frame,
             accelerations.angular_acceleration, inertia.inertia_tensor_box, inertia.inertia_tensor_cylinder,
             inertia.inertia_tensor_sphere, inertia.inertia_tensor_rod, inertia.parallel_axis_tensor,
             inertia.rotate_inertia_tensor]
CASES = [(f, name) for f in FUNCTIONS for name in inspect.signature(f).parameters]


def _valid(name):
    return VALID.get(name, np.array([0.1, -0.2, 0.3]))


def _bad(name):
    if name in BAD:
        return BAD[name]
    return -1.0 if isinstance(VALID.get(name), float) else np.array([0.1, np.nan, 0.3])


@pytest.mark.parametrize("function, name", CASES, ids=[f"{f.__name__}-{n}" for f, n in CASES])
def test_every_argument_is_named_in_its_error(function, name):
    arguments = {n: _valid(n) for n in inspect.signature(function).parameters}
    function(**arguments)                                  # the valid call works
    arguments[name] = _bad(name)
    with pytest.raises(ValueError) as caught:
        function(**arguments)
    assert str(caught.value).startswith(name), str(caught.value)


def test_wrong_shapes_are_named_too():
    with pytest.raises(ValueError, match=r"^B_Q: expected shape \(3,\)"):
        accelerations.point_acceleration_fixed_in_frame(np.zeros(3), ROTATION, np.zeros(4), np.zeros(3),
                                                        np.zeros(3))
    shapes = r"^points must be \(K, 3\) and masses \(K,\), got \(3,\) and \(1,\)"
    with pytest.raises(ValueError, match=shapes):
        inertia.inertia_tensor_from_point_masses([1.0, 2.0, 3.0], [1.0])
    with pytest.raises(ValueError, match=r"^points must be \(K, 3\)"):
        inertia.inertia_tensor_from_point_masses(np.zeros((2, 2)), [1.0, 1.0])
    with pytest.raises(ValueError, match=r"^points must be \(K, 3\)"):
        inertia.inertia_tensor_from_point_masses(np.zeros((2, 3)), [1.0])


def test_a_tensor_asymmetric_beyond_rounding_is_refused():
    nearly = np.array([[1000.0, 1.0, 0.0], [1.0 + 1e-4, 1000.0, 0.0], [0.0, 0.0, 1000.0]])   # 1e-7 relative
    with pytest.raises(ValueError, match="^C_I must be symmetric"):
        inertia.parallel_axis_tensor(nearly, 1.0, np.zeros(3))
    rounded = nearly.copy()
    rounded[1, 0] = 1.0 + 1e-13
    np.testing.assert_allclose(inertia.parallel_axis_tensor(rounded, 1.0, np.zeros(3)), rounded)
