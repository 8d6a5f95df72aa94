"""arm_controller's gains as ROS parameters: ``<mode>.<gain>``, each declared with description,
unit and range, validated by the controllers' own gain records before it takes effect.

A value is one number (every joint / axis) or one per joint (joint gains) / per Cartesian axis
[x, y, z, rx, ry, rz] (Cartesian gains). A bad value is refused with the record's reason, and
the running gains stay.
"""
import math

import numpy as np
from rcl_interfaces.msg import SetParametersResult

from arm_control.controllers import GAINS
from arm_ros.common import Parameter, declare_parameters

# mode -> [(gain, unit, default, description)]
GAIN_PARAMETERS = {
    "joint_pd": [("kp", "N·m/rad | N/m", [400.0], "PD(+I) proportional gain per joint"),
                 ("kv", "N·m·s/rad | N·s/m", [40.0], "PD(+I) derivative gain per joint"),
                 ("ki", "N·m/(rad·s) | N/(m·s)", [0.0], "PD(+I) integral gain per joint"),
                 ("integral_limit", "rad·s | m·s", [math.inf], "bound on |∫e| per joint")],
    # A triple pole at −ω, ω = 30 rad/s (ComputedTorqueGains.from_bandwidth(30, integral=True)):
    # K_v = 3ω, K_p = 3ω², K_i = ω³. Nominal gains: scaled down as (s K_v, s² K_p, s³ K_i) when the
    # states come too slowly or too late for them (controllers/sampling.py, docs/controllers.md).
    "computed_torque": [("kp", "1/s²", [2700.0], "nominal servo K_p of θ̈* = θ̈_d + K_v ė + K_p e + "
                         "K_i ∫e (F46); default 3ω², ω = 30 rad/s"),
                        ("kv", "1/s", [90.0], "nominal servo K_v (F46); default 3ω (triple pole at −ω "
                         "with K_p = 3ω², K_i = ω³); scaled down with the state interval and latency"),
                        ("ki", "1/s³", [27000.0], "nominal servo K_i against constant disturbances "
                         "(F47); default ω³"),
                        ("integral_limit", "rad·s | m·s", [0.05], "bound on |∫e| per joint at the "
                         "nominal gains (K_i · limit, the integral's authority, is kept when scaled)")],
    "cartesian": [("kp", "1/s²", [400.0], "Cartesian servo K_p per axis of {B} (F56)"),
                  ("kv", "1/s", [40.0], "Cartesian servo K_v per axis of {B} (F56)")],
    "compliance": [("stiffness", "N/m ×3, N·m/rad ×3", [2000.0, 2000.0, 2000.0, 100.0, 100.0, 100.0],
                    "active stiffness K_px per Cartesian axis (F57, F58)"),
                   ("damping", "N·m·s/rad | N·s/m", [10.0], "joint damping K_v (F58)")],
    "force": [("kp", "1/s²", [400.0], "servo K_p on the position-controlled axes of {C}"),
              ("kv", "1/s", [40.0], "servo K_v on the position-controlled axes of {C}"),
              ("k_pf", "1/s²", [400.0], "force gain k_pf of F55 per axis of {C}"),
              ("k_vf", "1/s", [60.0], "force damping k_vf of F55 per axis of {C}"),
              ("environment_stiffness", "N/m ×3, N·m/rad ×3", [5000.0],
               "environment stiffness k_e the force law assumes (F52–F55), > 0")],
}
GAIN_PARAMETERS["hybrid"] = GAIN_PARAMETERS["force"]
DEFAULT_FORCE_AXES = (0, 0, 1, 0, 0, 0)


GAIN_TABLE = tuple(
    Parameter(f"{mode}.{gain}", default, f"{mode}: {description}; one value for all or one per "
              "joint/axis", unit, 0.0, math.inf)
    for mode, gains in GAIN_PARAMETERS.items() for gain, unit, default, description in gains
) + (Parameter("compliance.frame", "base", "Frame of the compliance stiffness axes",
               choices=("base", "tool")),)


class GainParameters:
    """Declares every mode's gains (GAIN_TABLE) and keeps the records; ``on_set`` is the
    parameter callback."""

    def __init__(self, node, model, on_gains):
        self.model, self.on_gains = model, on_gains
        declared = declare_parameters(node, GAIN_TABLE)
        self.values = {p.name: getattr(declared, p.name) for p in GAIN_TABLE}
        self.force_axes = {"force": DEFAULT_FORCE_AXES, "hybrid": DEFAULT_FORCE_AXES}
        for mode in GAIN_PARAMETERS:     # the defaults must be valid: fail at start-up if not
            reason = self.check(mode, {})
            if reason:
                raise ValueError(reason)

    def gains(self, mode, changes=None, force_axes=None):
        """The gains record of `mode` with `changes` ({parameter: value}) applied."""
        values = dict(self.values, **(changes or {}))
        fields = {gain: np.array(values[f"{mode}.{gain}"], dtype=float) for gain, *_ in GAIN_PARAMETERS[mode]}
        for field in fields:
            if fields[field].size == 1:
                fields[field] = float(fields[field][0])
        if mode == "compliance":
            fields["frame"] = values["compliance.frame"]
        if mode in ("force", "hybrid"):
            axes = self.force_axes[mode] if force_axes is None else force_axes
            fields["force_axes"] = np.array([bool(a) for a in axes])
        size = self.model.n if mode in ("joint_pd", "computed_torque", "compliance") else 6
        return GAINS[mode](**fields).sized(size)

    def check(self, mode, changes, force_axes=None):
        try:
            self.gains(mode, changes, force_axes)
        except ValueError as e:
            return str(e)
        return ""

    def on_set(self, parameters):
        """Validate every changed gain; take them all or none."""
        changes = {p.name: p.value for p in parameters if p.name in self.values}
        modes = {name.split(".")[0] for name in changes}
        for mode in modes:
            reason = self.check(mode, changes)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        self.values.update(changes)
        for mode in modes:
            self.on_gains(mode, self.gains(mode))
        return SetParametersResult(successful=True)
