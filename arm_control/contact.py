"""The spring environment of force control (Craig §11.4, F52): planes the tool pushes against.

Each plane is a half space given in the base frame {B} by a point on its surface and its unit
normal pointing out of the material, into free space. The tool frame's origin is the contact
point. When it is ``d > 0`` inside the material, the environment pushes back along the normal
with ``f_n = k_e d + b_e ḋ`` (a spring–damper, never pulling: f_n ≥ 0) and, with Coulomb
friction μ, opposes the sliding velocity with ``μ f_n`` (smoothed below ``FRICTION_SPEED`` so a
resting tool does not chatter). Pure: no ROS.

Sign convention (DESIGN.md, as the force sensor reports it): the wrench returned is what the
tool exerts ON the environment, the opposite of what the environment exerts on the tool.
"""
from dataclasses import dataclass

import numpy as np

FRICTION_SPEED = 1e-3   # m/s: below this the friction force is proportionally smaller


@dataclass(frozen=True)
class ContactPlane:
    """One spring plane: ``point_B`` (m) and unit ``normal_B`` in {B}, stiffness k_e (N/m),
    damping b_e (N·s/m), Coulomb friction coefficient μ (dimensionless)."""
    point_B: np.ndarray
    normal_B: np.ndarray
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0


def planes_from_parameters(points, normals, stiffness, damping, friction):
    """Planes from flat parameter lists (3 values per point and per normal, one per plane for
    the rest; damping and friction may be empty = 0). ValueError names the field."""
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    count = len(stiffness)
    if points.size != 3 * count or normals.size != 3 * count:
        raise ValueError(f"contact planes: {count} stiffness value(s) need {3 * count} values in "
                         f"contact_plane_points and contact_plane_normals, got {points.size} and "
                         f"{normals.size}")
    damping = list(damping) or [0.0] * count
    friction = list(friction) or [0.0] * count
    if len(damping) != count or len(friction) != count:
        raise ValueError(f"contact planes: contact_damping and contact_friction need {count} "
                         f"value(s) (or none), got {len(damping)} and {len(friction)}")
    planes = []
    for i in range(count):
        n = normals[3 * i:3 * i + 3]
        norm = np.linalg.norm(n)
        checks = [(np.isfinite(points).all() and np.isfinite(n).all(), "finite point and normal"),
                  (norm > 1e-9, "a non-zero normal"),
                  (np.isfinite(stiffness[i]) and stiffness[i] > 0.0, "contact_stiffness > 0 N/m"),
                  (np.isfinite(damping[i]) and damping[i] >= 0.0, "contact_damping >= 0 N·s/m"),
                  (np.isfinite(friction[i]) and friction[i] >= 0.0, "contact_friction >= 0")]
        for ok, need in checks:
            if not ok:
                raise ValueError(f"contact plane {i}: needs {need}")
        planes.append(ContactPlane(points[3 * i:3 * i + 3].copy(), n / norm, float(stiffness[i]),
                                   float(damping[i]), float(friction[i])))
    return tuple(planes)


def contact_force_B(planes, p_B, v_B):
    """Force (N, in {B}) the tool exerts on the environment, with the tool origin at ``p_B`` (m)
    moving at ``v_B`` (m/s). Zero when no plane is penetrated."""
    f_env = np.zeros(3)      # what the environment exerts on the tool
    for plane in planes:
        n = plane.normal_B
        depth = -float(np.dot(p_B - plane.point_B, n))
        if depth <= 0.0:
            continue
        normal_speed = float(np.dot(v_B, n))
        f_n = max(plane.stiffness * depth - plane.damping * normal_speed, 0.0)
        f_env += f_n * n
        if plane.friction > 0.0 and f_n > 0.0:
            v_t = v_B - normal_speed * n
            f_env -= plane.friction * f_n * v_t / np.sqrt(v_t @ v_t + FRICTION_SPEED ** 2)
    return -f_env


class ForceSensor:
    """The wrist force sensor: the contact wrench in {T} with optional seeded Gaussian noise
    (standard deviations in N and N·m)."""

    def __init__(self, force_noise=0.0, torque_noise=0.0, seed=0):
        self.sigma = np.array([force_noise] * 3 + [torque_noise] * 3, dtype=float)
        self.rng = np.random.default_rng(seed)

    def measure(self, wrench_T):
        if not self.sigma.any():
            return wrench_T.copy()
        return wrench_T + self.sigma * self.rng.standard_normal(6)
