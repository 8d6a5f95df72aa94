"""The arm drawn without meshes: spheres at the link frame origins, cylinders between them and
an x-y-z triad at the tool frame {T}. Pure: geometry from the model; the robot_markers node turns
the primitives into visualization_msgs/Marker.

Every primitive's pose is in the base frame {B}. A cylinder's local z axis runs along the
segment (centre at its midpoint), as RViz draws a CYLINDER; an arrow points along its local x
axis, as RViz draws an ARROW.
"""
from dataclasses import dataclass

import numpy as np

from arm_kinematics.rotations import matrix_from_axis_angle, rotation_y, rotation_z
from arm_kinematics.transforms import transform_from_rotation_translation

JOINT_RGBA = (0.95, 0.6, 0.1, 1.0)
LINK_RGBA = (0.6, 0.65, 0.7, 1.0)
TRIAD_RGBA = ((0.9, 0.1, 0.1, 1.0), (0.1, 0.8, 0.1, 1.0), (0.1, 0.3, 0.95, 1.0))   # x y z
MIN_SEGMENT = 1e-9   # m: coincident frame origins (e.g. PUMA {0} and {1}) get no cylinder


@dataclass(frozen=True)
class Primitive:
    namespace: str        # joints | links | tool
    kind: str             # sphere | cylinder | arrow
    B_P_T: np.ndarray     # 4x4 pose of the primitive in {B}
    scale_xyz: tuple      # m: sphere: diameters; cylinder: diameter, diameter, length;
                          # arrow: length, shaft and head diameters
    rgba: tuple


def rotation_z_onto(direction):
    """A rotation whose z axis is the unit vector `direction` (shortest rotation from Ẑ)."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    s, c = np.linalg.norm(axis), float(z @ direction)
    if s < 1e-12:
        return np.eye(3) if c > 0 else rotation_y(np.pi)
    return matrix_from_axis_angle(axis / s, float(np.arctan2(s, c)))


def arm_primitives(model, q, link_radius=0.02, joint_radius=0.035, triad_length=0.1):
    """Primitives of the arm at configuration q: spheres at the origins of {0} … {n} and {T},
    a cylinder for each segment between consecutive distinct origins, and the tool triad."""
    frames = model.link_frames(q)
    B_T_T = model.frame_transform(frames, "tool")
    origins = [T[:3, 3] for T in frames] + [B_T_T[:3, 3]]
    out = [Primitive("joints", "sphere", transform_from_rotation_translation(np.eye(3), p),
                     (2 * joint_radius,) * 3, JOINT_RGBA) for p in origins]
    for start, end in zip(origins[:-1], origins[1:], strict=True):
        segment = end - start
        length = float(np.linalg.norm(segment))
        if length < MIN_SEGMENT:
            continue
        pose = transform_from_rotation_translation(rotation_z_onto(segment / length), 0.5 * (start + end))
        out.append(Primitive("links", "cylinder", pose, (2 * link_radius, 2 * link_radius, length),
                             LINK_RGBA))
    # Arrows point along their local x: x as is, y = Rz(90°) x, z = Ry(−90°) x.
    for R_axis, rgba in zip((np.eye(3), rotation_z(np.pi / 2), rotation_y(-np.pi / 2)), TRIAD_RGBA,
                            strict=True):
        pose = transform_from_rotation_translation(B_T_T[:3, :3] @ R_axis, B_T_T[:3, 3])
        out.append(Primitive("tool", "arrow", pose, (triad_length, 0.1 * triad_length, 0.2 * triad_length),
                             rgba))
    return out
