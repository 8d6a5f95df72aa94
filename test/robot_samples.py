"""Shared by the kinematics tests: the robot files, seeded configurations, and the textbook
closed form of the PUMA 560 (Craig eq. 3.14) used as an independent reference."""
import glob
import pathlib

import numpy as np
import pinocchio as pin

from arm_kinematics import RobotModel

ROBOTS = pathlib.Path(__file__).resolve().parent.parent / "config" / "robots"
ROBOT_FILES = sorted(glob.glob(str(ROBOTS / "*.yaml"))) + sorted(glob.glob(str(ROBOTS / "*.urdf")))


def load(path):
    """A RobotModel of a YAML file, or of a URDF file with tip tool0."""
    path = str(path)
    return RobotModel.from_yaml(path) if path.endswith(".yaml") else RobotModel.from_urdf(path, None, "tool0")


def sample(model, rng, N):
    """(N, n) configurations uniform within the limits (±π where a joint is continuous)."""
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    return rng.uniform(lo, hi, size=(N, model.n))


def pinocchio_q(pin_model, joint_names, Q):
    """Our (N, n) joint values → Pinocchio configurations (continuous joints use cos, sin)."""
    out = np.tile(pin.neutral(pin_model), (Q.shape[0], 1))
    for k, name in enumerate(joint_names):
        jid = pin_model.getJointId(name)
        i, nq = pin_model.idx_qs[jid], pin_model.nqs[jid]
        if nq == 1:
            out[:, i] = Q[:, k]
        else:
            out[:, i], out[:, i + 1] = np.cos(Q[:, k]), np.sin(Q[:, k])
    return out


def puma_0_6_T_craig(Q, a2, a3, d3, d4):
    """Craig, Introduction to Robotics (3rd ed.), eq. (3.14): ^0_6 T of the PUMA 560.

    Q: (..., 6) joint angles; returns (..., 4, 4).
    """
    Q = np.asarray(Q, dtype=float)
    c1, s1 = np.cos(Q[..., 0]), np.sin(Q[..., 0])
    c2, s2 = np.cos(Q[..., 1]), np.sin(Q[..., 1])
    c4, s4 = np.cos(Q[..., 3]), np.sin(Q[..., 3])
    c5, s5 = np.cos(Q[..., 4]), np.sin(Q[..., 4])
    c6, s6 = np.cos(Q[..., 5]), np.sin(Q[..., 5])
    c23, s23 = np.cos(Q[..., 1] + Q[..., 2]), np.sin(Q[..., 1] + Q[..., 2])
    r11 = c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6)
    r21 = s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6)
    r31 = -s23 * (c4 * c5 * c6 - s4 * s6) - c23 * s5 * c6
    r12 = c1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) + s1 * (c4 * c6 - s4 * c5 * s6)
    r22 = s1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) - c1 * (c4 * c6 - s4 * c5 * s6)
    r32 = -s23 * (-c4 * c5 * s6 - s4 * c6) + c23 * s5 * s6
    r13 = -c1 * (c23 * c4 * s5 + s23 * c5) - s1 * s4 * s5
    r23 = -s1 * (c23 * c4 * s5 + s23 * c5) + c1 * s4 * s5
    r33 = s23 * c4 * s5 - c23 * c5
    px = c1 * (a2 * c2 + a3 * c23 - d4 * s23) - d3 * s1
    py = s1 * (a2 * c2 + a3 * c23 - d4 * s23) + d3 * c1
    pz = -a3 * s23 - a2 * s2 - d4 * c23
    zero, one = np.zeros_like(px), np.ones_like(px)
    rows = [[r11, r12, r13, px], [r21, r22, r23, py], [r31, r32, r33, pz], [zero, zero, zero, one]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


# ---- a test-only robot with a non-identity station {S} and tool {T} --------------------------
# Every shipped robot file has an identity station, where ^B_S T = ^S_B T and a mix-up of the
# two cannot show. This variant of the PUMA 560 puts its base at (1, 2, 0.5) m in {S}, turned
# 90° about z_S, and its tool 0.1 m out along z_6, turned 90° about x_6. The transforms are typed
# here by hand from those words, not computed by the code under test.
STATION = {"xyz": [1.0, 2.0, 0.5], "rpy": [0.0, 0.0, float(np.pi / 2)]}
TOOL = {"xyz": [0.0, 0.0, 0.1], "rpy": [float(np.pi / 2), 0.0, 0.0]}
S_B_T = np.array([[0.0, -1.0, 0.0, 1.0],      # x_B = y_S, y_B = −x_S; origin of {B} at (1, 2, 0.5)
                  [1.0, 0.0, 0.0, 2.0],
                  [0.0, 0.0, 1.0, 0.5],
                  [0.0, 0.0, 0.0, 1.0]])
B_S_T = np.array([[0.0, 1.0, 0.0, -2.0],      # (^S_B T)⁻¹: Rᵀ and −Rᵀ p
                  [-1.0, 0.0, 0.0, 1.0],
                  [0.0, 0.0, 1.0, -0.5],
                  [0.0, 0.0, 0.0, 1.0]])
N_T_T = np.array([[1.0, 0.0, 0.0, 0.0],       # y_T = z_6, z_T = −y_6; 0.1 m along z_6
                  [0.0, 0.0, -1.0, 0.0],
                  [0.0, 1.0, 0.0, 0.1],
                  [0.0, 0.0, 0.0, 1.0]])


def write_station_robot(directory, base="puma560"):
    """Write `base`.yaml with the STATION and TOOL above to `directory`; returns the path."""
    import yaml

    tree = yaml.safe_load((ROBOTS / f"{base}.yaml").read_text())
    tree.update(name=f"{base}_station", station=STATION, tool=TOOL)
    path = pathlib.Path(directory) / f"{base}_station.yaml"
    path.write_text(yaml.safe_dump(tree, sort_keys=False))
    return str(path)
