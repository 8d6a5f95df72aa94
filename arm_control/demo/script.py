"""The scripted task of `./arm demo`: poses, the contact plane, gains and each step's threshold.

Pure (no ROS). Everything is derived from the robot model, so another robot file gets the same
script: the free-space moves go between poses inside the joint limits, the contact plane is a
horizontal table (normal +z of {B}) at the tool's height in the contact pose, and the force
steps use {B} as the constraint frame {C} (the tool pushes along −z_C).
"""
from dataclasses import dataclass

import numpy as np

# Poses of the PUMA 560 away from singularities, the tool pointing down; the contact pose is
# the lowest (the tool 40 cm below the shoulder). Other robots get poses from their ranges.
KNOWN_POSES = {
    "puma560": {"home": [0.0, -0.5, 0.3, 0.0, 0.4, 0.0], "goal": [0.5, -0.9, 0.5, 0.4, 0.7, 0.3],
                "via": [0.3, -0.6, 0.1, 0.2, 0.0, 0.1], "contact": [0.0, -0.04, -0.19, 0.0, 0.23, 0.0]},
}
LOCKSTEP_PERIOD = 0.002        # s of simulated time per control cycle (500 Hz)
PLANE_STIFFNESS = 5000.0       # N/m, k_e of the contact plane
PLANE_FRICTION = 0.2           # Coulomb coefficient of the plane
FORCE_SETPOINT = 10.0          # N, pushed along z_C
COMPLIANCE_STIFFNESS_Z = 1.0e4  # N/m along z_T in compliance
COMPLIANCE_PRESS = 0.005       # m: the compliance reference lies this far inside the plane


@dataclass(frozen=True)
class Threshold:
    """A step passes when figure `name` is at most `limit` (or at least, with at_least)."""
    name: str
    limit: float
    at_least: bool = False

    def holds(self, value):
        return bool(np.isfinite(value) and (value >= self.limit if self.at_least else value <= self.limit))

    def text(self):
        return f"{self.name} {'≥' if self.at_least else '≤'} {self.limit:g}"


THRESHOLDS = {
    "fk": [Threshold("position difference", 1e-8), Threshold("orientation difference", 1e-8)],
    "ik": [Threshold("solutions", 1, at_least=True), Threshold("worst solution error", 1e-6)],
    "joint": [Threshold("tracking RMS", 1e-3), Threshold("tracking max", 5e-3)],
    "line": [Threshold("max deviation", 2e-3), Threshold("final error", 2e-3)],
    "compliance": [Threshold("force error", 3.0)],
    "force": [Threshold("force error", 1.0)],
    "hybrid": [Threshold("force RMS error", 2.0), Threshold("final error", 2e-3)],
    "bag": [Threshold("lost", 0)],
}


@dataclass(frozen=True)
class DemoScript:
    home: np.ndarray          # initial joint positions (the driver starts here)
    goal: np.ndarray          # nominal goal of the Ruckig move (IK picks the nearest solution)
    via: np.ndarray           # via point of the LSPB path
    contact: np.ndarray       # the tool touches the plane here
    T_contact: np.ndarray     # ^B_T T at the contact pose
    plane_point: np.ndarray   # on the surface, in {B} (m)
    plane_normal: np.ndarray  # unit, out of the material, in {B}

    def lifted(self, height, shift=0.0):
        """^B_T T of the contact pose moved `height` m off the plane and `shift` m along x_B."""
        T = self.T_contact.copy()
        T[:3, 3] += height * self.plane_normal + shift * np.array([1.0, 0.0, 0.0])
        return T


def _range_pose(model, fraction):
    mid = 0.5 * (model.lower + model.upper)
    return np.round(mid + fraction * (model.upper - mid), 3)


def script_for(model):
    """The demo's poses for `model` (the tool origin touches the plane at `contact`)."""
    known = KNOWN_POSES.get(model.name.lower().replace(" ", "").replace("_", ""))
    if known is not None and len(known["home"]) == model.n:
        home, goal, via, contact = (np.array(known[k]) for k in ("home", "goal", "via", "contact"))
    else:
        home, goal, via, contact = (_range_pose(model, f) for f in (0.0, 0.3, -0.2, 0.15))
    T_contact = model.fk(contact)
    return DemoScript(home, goal, via, contact, T_contact, T_contact[:3, 3].copy(), np.array([0.0, 0.0, 1.0]))


def suite_parameters(model, script, time_mode):
    """The ROS parameters of sim_driver and arm_controller (a --params-file for arm_bringup)."""
    period = LOCKSTEP_PERIOD
    k_e = PLANE_STIFFNESS
    driver = {"command_interface": "effort", "time_mode": time_mode, "lockstep_period": period,
              "physics_rate": 1000.0, "publish_rate": 1.0 / period,
              "initial_positions": [float(v) for v in script.home],
              "contact_plane_points": [float(v) for v in script.plane_point],
              "contact_plane_normals": [float(v) for v in script.plane_normal],
              "contact_stiffness": [k_e], "contact_friction": [PLANE_FRICTION]}
    force = {"kp": [900.0], "kv": [60.0], "k_pf": [1.0e4], "k_vf": [210.0], "environment_stiffness": [k_e]}
    controller = {"command_interface": "effort", "mode": "computed_torque",
                  "cartesian.kp": [2500.0], "cartesian.kv": [100.0],
                  "compliance.frame": "base",
                  "compliance.stiffness": [2.0e4, 2.0e4, COMPLIANCE_STIFFNESS_Z, 500.0, 500.0, 500.0],
                  "compliance.damping": [30.0, 30.0, 20.0, 3.0, 3.0, 3.0],
                  **{f"{mode}.{k}": list(v) for mode in ("force", "hybrid") for k, v in force.items()}}
    return {"sim_driver": {"ros__parameters": driver}, "arm_controller": {"ros__parameters": controller}}


def compliance_force(k_c, k_e, press):
    """Steady contact force of a spring K_c (the compliance law) in series with the plane k_e,
    the reference `press` m inside the surface (friction-free): f = K_c k_e / (K_c + k_e) d."""
    return k_c * k_e / (k_c + k_e) * press


def line_deviation(points, a, b):
    """Largest distance (m) of `points` (k×3) from the segment a→b."""
    points = np.asarray(points, float)
    d = b - a
    s = np.clip((points - a) @ d / max(d @ d, 1e-18), 0.0, 1.0)
    return float(np.linalg.norm(points - (a + s[:, None] * d), axis=1).max())


def tracking_figures(errors):
    """RMS (over every sample and joint) and max |e| of a (k×n) error array."""
    e = np.asarray(errors, float)
    if e.size == 0:
        return float("nan"), float("nan")
    return float(np.sqrt(np.mean(e ** 2))), float(np.abs(e).max())
