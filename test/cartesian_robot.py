"""A made-up 6-joint "Cartesian robot" for the contracts of cartesian.py: q = position and
rotation vector, so its IK and Jacobian are exact and cheap; a 7th joint, if any, makes it
redundant. Shared by test_trajectory_cartesian_contracts.py and test_trajectory_cartesian_failures.py."""

import numpy as np
import pytest

from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.records import TrajectoryError
from arm_kinematics.rotations import axis_angle_from_matrix, matrix_from_axis_angle


def pose(p, R=None):
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = p
    return T


class PointRobot:
    """q = (x, y, z, rotation vector); a 7th joint, if any, adds to x (a redundant arm)."""

    def __init__(self, n=6):
        self.n = n

    def fk(self, q):
        q = np.asarray(q, float)
        angle = np.linalg.norm(q[3:6])
        R = np.eye(3) if angle == 0.0 else matrix_from_axis_angle(q[3:6] / angle, angle)
        p = q[:3].copy()
        if self.n > 6:
            p[0] += q[6]
        return pose(p, R)

    def jacobian(self, q):
        # exact along a path from R = I about a fixed axis (the rotation vector grows linearly)
        J = np.eye(6)
        return np.hstack((J, np.eye(6)[:, :1])) if self.n > 6 else J

    def ik(self, T, seed):
        K, angle = axis_angle_from_matrix(T[:3, :3])
        q = np.concatenate((T[:3, 3], np.asarray(K) * angle))
        if self.n > 6:
            q = np.append(q, seed[6])
            q[0] -= seed[6]
        return q


def limits(n=6, v=10.0, a=100.0, lower=-10.0, upper=10.0):
    return JointLimits([lower] * n, [upper] * n, [v] * n, [a] * n, names=[f"q{i}" for i in range(n)])


def error_of(call, *args, **kwargs):
    with pytest.raises(TrajectoryError) as info:
        call(*args, **kwargs)
    return info.value
