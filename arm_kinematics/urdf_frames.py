"""URDF's frame conventions, shared by the URDF writer (urdf.py) and its visuals (urdf_visuals.py).

A rotation as URDF ``rpy``, a rotation taking ẑ onto a joint axis, and numbers as URDF attribute
text. Its own module so that urdf.py can use the visuals and the visuals these, with no circle.
"""
import math

import numpy as np

from arm_kinematics.transforms import matrix_from_rpy_urdf  # noqa: F401 (doctest)


def rotation_aligning_z(axis):
    """A rotation A with A ẑ = axis (unit), exact permutations/signs for ±x, ±y, ±z.

    >>> rotation_aligning_z(np.array([1.0, 0.0, 0.0])) @ [0.0, 0.0, 1.0]
    array([1., 0., 0.])
    """
    z = np.asarray(axis, dtype=float)
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(z)))] = 1.0       # the basis vector least along the axis
    x = helper - (helper @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(z, x), z))


def rpy_from_matrix_urdf(R):
    """URDF rpy of R = Rz(yaw) Ry(pitch) Rx(roll), accurate at and near pitch = ±π/2.

    Yaw first, then roll and pitch from Rz(yaw)ᵀ R, so an ill-determined yaw near gimbal lock is
    absorbed by roll and the matrix is reproduced to rounding.

    >>> np.round(rpy_from_matrix_urdf(matrix_from_rpy_urdf([0.1, -0.2, 0.3])), 12)
    array([ 0.1, -0.2,  0.3])
    """
    yaw = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    r00 = c * R[0, 0] + s * R[1, 0]
    r11, r12 = c * R[1, 1] - s * R[0, 1], c * R[1, 2] - s * R[0, 2]
    pitch = math.atan2(-R[2, 0], r00)
    roll = math.atan2(-r12, r11)
    return np.array([roll, pitch, yaw])


def format_numbers(values):
    """URDF attribute text of a number or vector: exact (repr) floats separated by spaces.

    >>> format_numbers([1, 0.5])
    '1.0 0.5'
    """
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))
