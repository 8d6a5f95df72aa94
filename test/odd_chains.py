"""Made-up chains that reach what no shipped robot file does, and their textbook references.

Every shipped robot has twists of 0 or ±90° and zero joint offsets. The DH chain here has a
general twist (0.3 rad), a half turn (π), twists so small their cosine is exactly 1 (1e-9, and
1e-16 whose sine rounds away), a link length of exactly 1 m, nonzero offsets θ_i and d_i, and
prismatic joints whose constant θ is general, +90°, −90° and 180°. The URDF chain has an
identity joint origin, a prismatic joint along a general axis and a revolute one about a
general axis. The references are written here from the textbook, not taken from the code:
Craig eq. (3.6) for modified DH, the standard DH matrix Rz Tz Tx Rx, and for the URDF the
product of origin · Rot(u, q) (Rodrigues) or origin · Trans(u q).
"""
import math

import numpy as np

from arm_kinematics import RobotModel
from arm_kinematics.robot_description import description_from_dict

# name, type, alpha, a, d, theta
ODD_TABLE = [("j1", "revolute", 0.0, 0.0, 0.3, 0.4),
             ("j2", "revolute", 0.3, 1.0, 0.0, 0.0),
             ("j3", "prismatic", math.pi, 0.2, 0.15, 0.7),
             ("j4", "revolute", 1e-9, 0.5, 0.1, -0.2),
             ("j5", "prismatic", -math.pi / 2, 0.0, 0.05, math.pi / 2),
             ("j6", "revolute", 1e-16, 0.3, 0.0, 0.0),
             ("j7", "prismatic", math.pi / 2, 0.1, 0.0, -math.pi / 2),
             ("j8", "prismatic", 0.0, 0.25, 0.0, math.pi)]
ODD_TOOL = {"xyz": [0.05, -0.02, 0.12], "rpy": [0.2, -0.4, 0.9]}


def odd_dh_tree(convention):
    joints = []
    for name, kind, alpha, a, d, theta in ODD_TABLE:
        lower, upper = (-2.5, 2.5) if kind == "revolute" else (-0.3, 0.4)
        joints.append({"name": name, "type": kind, "alpha": alpha, "a": a, "d": d, "theta": theta,
                       "limits": {"lower": lower, "upper": upper, "velocity": 2.0,
                                  "acceleration": 8.0, "jerk": 40.0, "effort": 20.0}})
    return {"name": f"odd_{convention}", "dh_convention": convention, "tool": ODD_TOOL,
            "station": {"xyz": [0.5, -1.0, 0.2], "rpy": [0.0, 0.0, 0.7]}, "joints": joints}


def odd_dh(convention):
    return RobotModel(description_from_dict(odd_dh_tree(convention)))


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def _rpy(r, p, y):
    """URDF rpy: Rz(y) Ry(p) Rx(r), as a 4×4."""
    cp, sp, cy, sy = math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Ry = np.array([[cp, 0, sp, 0], [0, 1, 0, 0], [-sp, 0, cp, 0], [0, 0, 0, 1.0]])
    Rz = np.array([[cy, -sy, 0, 0], [sy, cy, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return Rz @ Ry @ _rx(r)


def dh_link(convention, row, q):
    """^{i−1}_i T of one table row at joint value q: Craig (3.6) or the standard DH matrix."""
    _, kind, alpha, a, d, theta = row
    theta, d = (theta + q, d) if kind == "revolute" else (theta, d + q)
    if convention == "modified":
        ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
        return np.array([[ct, -st, 0, a],
                         [st * ca, ct * ca, -sa, -sa * d],
                         [st * sa, ct * sa, ca, ca * d],
                         [0, 0, 0, 1.0]])
    return _rz(theta) @ _trans(0, 0, d) @ _trans(a, 0, 0) @ _rx(alpha)


def odd_dh_frames(convention, q):
    """(n+1, 4, 4): ^0_i T of the odd DH chain, the product of the textbook link matrices."""
    frames = [np.eye(4)]
    for row, q_i in zip(ODD_TABLE, q, strict=True):
        frames.append(frames[-1] @ dh_link(convention, row, q_i))
    return np.array(frames)


def odd_tool():
    return _trans(*ODD_TOOL["xyz"]) @ _rpy(*ODD_TOOL["rpy"])


# URDF: (name, type, xyz, rpy, axis); the tool0 link sits 0.1 m along z of l4, turned 0.3 rad.
ODD_URDF_JOINTS = [("u1", "revolute", (0, 0, 0), (0, 0, 0), (0, 0, 1)),
                   ("u2", "prismatic", (0.1, 0.2, 0.3), (0.3, -0.2, 0.5), (0.6, 0, 0.8)),
                   ("u3", "revolute", (0, 0, 0.4), (math.pi / 2, 0, 0), (0, 1, 0)),
                   ("u4", "continuous", (0.2, 0, 0), (0, 0.1, 0), (0.48, 0.6, 0.64))]
ODD_URDF_TOOL = ((0, 0, 0.1), (0, 0, 0.3))


def odd_urdf_xml():
    links = ["base_link", "l1", "l2", "l3", "l4", "tool0"]
    parts = ['<robot name="odd_urdf">'] + [f'<link name="{name}"/>' for name in links]
    for k, (name, kind, xyz, rpy, axis) in enumerate(ODD_URDF_JOINTS):
        limit = ('<limit velocity="2" effort="5"/>' if kind == "continuous" else
                 '<limit lower="-0.3" upper="0.4" velocity="2" effort="5"/>' if kind == "prismatic" else
                 '<limit lower="-2.5" upper="2.5" velocity="2" effort="5"/>')
        parts.append(f'<joint name="{name}" type="{kind}"><parent link="{links[k]}"/>'
                     f'<child link="{links[k + 1]}"/><origin xyz="{" ".join(map(repr, xyz))}" '
                     f'rpy="{" ".join(map(repr, rpy))}"/><axis xyz="{" ".join(map(repr, axis))}"/>'
                     f'{limit}</joint>')
    xyz, rpy = ODD_URDF_TOOL
    parts.append(f'<joint name="tool_joint" type="fixed"><parent link="l4"/><child link="tool0"/>'
                 f'<origin xyz="{" ".join(map(repr, xyz))}" rpy="{" ".join(map(repr, rpy))}"/></joint>')
    return "".join(parts) + "</robot>"


def odd_urdf():
    return RobotModel.from_urdf(odd_urdf_xml(), "base_link", "tool0")


def _axis_motion(kind, axis, q):
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    T = np.eye(4)
    if kind == "prismatic":
        T[:3, 3] = q * u
        return T
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    T[:3, :3] = np.eye(3) + math.sin(q) * K + (1 - math.cos(q)) * K @ K     # Rodrigues
    return T


def odd_urdf_frames(q):
    """(n+1, 4, 4): the URDF link frames base_link, l1..l4 in base_link, from the file's numbers."""
    frames = [np.eye(4)]
    for (_, kind, xyz, rpy, axis), q_i in zip(ODD_URDF_JOINTS, q, strict=True):
        frames.append(frames[-1] @ _trans(*xyz) @ _rpy(*rpy) @ _axis_motion(kind, axis, q_i))
    return np.array(frames)


def odd_urdf_tool():
    xyz, rpy = ODD_URDF_TOOL
    return _trans(*xyz) @ _rpy(*rpy)


def sample_q(model, rng, N):
    """(N, n) joint values within the limits (±π for a continuous joint)."""
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    return rng.uniform(lo, hi, size=(N, model.n))


def odd_station():
    """^S_B T of the odd DH chain (its station entry)."""
    return _trans(0.5, -1.0, 0.2) @ _rpy(0.0, 0.0, 0.7)


def named_pose(model, q, name):
    """^B_name T of a named frame of an odd chain, from the references above (F59 names)."""
    urdf = model.dh_convention == "urdf"
    frames = odd_urdf_frames(q) if urdf else odd_dh_frames(model.dh_convention, q)
    n = len(frames) - 1
    if name in ("base", "base_link", "link_0"):
        return np.eye(4)
    if name == "station":
        return np.eye(4) if urdf else np.linalg.inv(odd_station())
    if name in ("tool", "tool0"):
        return frames[n] @ (odd_urdf_tool() if urdf else odd_tool())
    if name == "wrist":
        return frames[n]
    k = int(name[1:]) if name[0] == "l" and name[1:].isdigit() else int(name.split("_")[1])
    return frames[k]


def numeric_jacobian(model, q, tip, h=1e-6):
    """6×n [v; ω] of the origin of frame `tip` in {B}, by central differences of named_pose."""
    J = np.zeros((6, len(q)))
    R = named_pose(model, q, tip)[:3, :3]
    for j in range(len(q)):
        dq = np.zeros(len(q))
        dq[j] = h
        Tp, Tm = named_pose(model, q + dq, tip), named_pose(model, q - dq, tip)
        J[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R.T
        J[3:, j] = W[2, 1], W[0, 2], W[1, 0]
    return J
