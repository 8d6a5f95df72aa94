"""Goals of inverse kinematics (F14): checking them and mapping {G} to the wrist {W}.

Craig §4.8 ("the standard frames"): the user gives the goal {G} — where the tool {T} should
be — relative to the station {S}; the solver needs the wrist {W} = {N} in the base {B}:

    ^B_W T = ^B_S T · ^S_G T · ^T_W T        (^T_W T = (^W_T T)⁻¹, the tool's inverse)

Here the goal may be given in {B} (``goal_frame="base"``) or in {S} (``"station"``), and the
frame that must reach it (``tip``) may be the tool {T}, the wrist {W} or any model frame
rigidly attached to a link (a URDF link name, ``link_k``). Everything is plain numpy.
"""
import math

import numpy as np

from arm_kinematics.rotations import ROTATION_MATRIX_ATOL
from arm_kinematics.transforms import inverse_transform

BASE_FRAMES = ("base", "link_0")
STATION_FRAMES = ("station",)


def check_transform(T, name):
    """A 4×4 homogeneous transform as a float array, else ValueError naming `name`.

    Finite entries, bottom row [0 0 0 1], rotation orthonormal with det +1 within
    ``ROTATION_MATRIX_ATOL`` (1e-9: chained float products are ~1e-15 off; anything worse is a
    malformed goal, not something to re-orthonormalise silently).

    >>> check_transform(np.eye(4), "T_goal").shape
    (4, 4)
    >>> check_transform(np.diag([1.0, 1.0, -1.0, 1.0]), "T_goal")
    Traceback (most recent call last):
    ...
    ValueError: T_goal: rotation part is a reflection (det = -1), not a rotation
    """
    try:
        T = np.asarray(T, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a 4x4 homogeneous transform, got {type(T).__name__}") from None
    if T.shape != (4, 4):
        raise ValueError(f"{name}: must be a 4x4 homogeneous transform, got shape {T.shape}")
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), bottom = T.tolist()
    if not math.isfinite(r00 + r01 + r02 + px + r10 + r11 + r12 + py + r20 + r21 + r22 + pz):
        raise ValueError(f"{name}: has non-finite entries (NaN or inf)")   # a NaN or ±inf propagates
    if bottom != [0.0, 0.0, 0.0, 1.0]:
        raise ValueError(f"{name}: bottom row must be [0, 0, 0, 1], got {bottom}")
    worst = max(abs(r00 * r00 + r10 * r10 + r20 * r20 - 1.0), abs(r01 * r01 + r11 * r11 + r21 * r21 - 1.0),
                abs(r02 * r02 + r12 * r12 + r22 * r22 - 1.0), abs(r00 * r01 + r10 * r11 + r20 * r21),
                abs(r00 * r02 + r10 * r12 + r20 * r22), abs(r01 * r02 + r11 * r12 + r21 * r22))
    if worst > ROTATION_MATRIX_ATOL:
        raise ValueError(f"{name}: rotation part is not orthonormal (max |RᵀR − I| = {worst:.3g}, "
                         f"allowed {ROTATION_MATRIX_ATOL:g})")
    det = r00 * (r11 * r22 - r12 * r21) - r01 * (r10 * r22 - r12 * r20) + r02 * (r10 * r21 - r11 * r20)
    if det < 0.0:
        raise ValueError(f"{name}: rotation part is a reflection (det = {det:.3g}), not a rotation")
    return T


def tip_attachment(model, tip):
    """(k, ^k_tip T) of a frame that the arm can place: rigidly attached to link k ≥ 1.

    ``tool`` / the file's tool frame give (n, ^N_T T), ``wrist`` / ``link_n`` give (n, I).
    ValueError (naming `tip`) for unknown frames and for frames that do not move (base,
    station, link_0).
    """
    if not isinstance(tip, str):
        raise ValueError(f"tip: must be a frame name, got {tip!r}")
    if tip in STATION_FRAMES or tip in BASE_FRAMES or tip == model.base_frame:
        raise ValueError(f"tip: {tip!r} does not move with the joints; give a frame on the arm "
                         f"(tool, wrist, link_1 … link_{model.n})")
    try:
        k, offset = model.frame_link(tip)   # the model's own frame table (F59)
    except (KeyError, ValueError):
        known = ", ".join(model.frame_names)
        raise ValueError(f"tip: unknown frame {tip!r}; known frames: {known}") from None
    if k < 1:
        raise ValueError(f"tip: {tip!r} is fixed to the base and cannot be placed by the joints")
    return k, offset


def goal_in_base(model, T_goal, goal_frame):
    """F14. ^B_G T from a goal given in `goal_frame` ("base" {B} or "station" {S}).

    >>> from arm_kinematics import RobotModel
    >>> m = RobotModel.from_yaml("config/robots/planar_3r.yaml")
    >>> bool(np.allclose(goal_in_base(m, m.S_B_T, "station"), np.eye(4)))
    True
    """
    if goal_frame in BASE_FRAMES or goal_frame == model.base_frame:
        return T_goal
    if goal_frame in STATION_FRAMES:
        return model.B_S_T @ T_goal
    raise ValueError(f"goal_frame: must be 'base' ({model.base_frame}) or 'station', got {goal_frame!r}")


def wrist_goal(B_G_T, k_tip_T):
    """F14. ^B_W T = ^B_G T · (^W_tip T)⁻¹: where link k must be for the tip to reach {G}.

    >>> W_T_T = np.eye(4); W_T_T[2, 3] = 0.1          # a tool 0.1 m along z of the wrist
    >>> wrist_goal(np.eye(4), W_T_T)[:3, 3].tolist()
    [0.0, 0.0, -0.1]
    """
    return B_G_T @ inverse_transform(k_tip_T)


def pose_errors(T, T_goal):
    """(position error ‖p − p_goal‖ in m, orientation error ∠(Rᵀ R_goal) in rad).

    The angle comes from atan2(‖vee(skew part)‖, (tr − 1)/2), accurate near 0 (arccos of
    the trace alone loses half the digits there).

    >>> from arm_kinematics.transforms import transform_about_z
    >>> [round(e, 12) for e in pose_errors(np.eye(4), transform_about_z(1e-10))]
    [0.0, 1e-10]
    """
    (a00, a01, a02, ax), (a10, a11, a12, ay), (a20, a21, a22, az), _ = T.tolist()
    (b00, b01, b02, bx), (b10, b11, b12, by), (b20, b21, b22, bz), _ = T_goal.tolist()
    # E = Aᵀ B: its trace and the skew part E − Eᵀ give cos and sin of the angle
    trace = (a00 * b00 + a10 * b10 + a20 * b20 + a01 * b01 + a11 * b11 + a21 * b21
             + a02 * b02 + a12 * b12 + a22 * b22)
    sx = (a01 * b02 + a11 * b12 + a21 * b22) - (a02 * b01 + a12 * b11 + a22 * b21)
    sy = (a02 * b00 + a12 * b10 + a22 * b20) - (a00 * b02 + a10 * b12 + a20 * b22)
    sz = (a00 * b01 + a10 * b11 + a20 * b21) - (a01 * b00 + a11 * b10 + a21 * b20)
    return (math.sqrt((ax - bx) ** 2 + (ay - by) ** 2 + (az - bz) ** 2),
            math.atan2(0.5 * math.sqrt(sx * sx + sy * sy + sz * sz), 0.5 * (trace - 1.0)))
