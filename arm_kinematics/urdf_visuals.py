"""Stick-figure <visual>s for an exported URDF, so RViz / Foxglove draw the arm. Pure, no ROS.

Every link gets a sphere at its origin; every joint draws a cylinder in its parent link from the
parent's origin to the joint's origin. Readers of kinematics and inertia (our URDF reader,
Pinocchio's buildModelFromXML) ignore <visual>, so the model read back is unchanged.
"""
import xml.etree.ElementTree as ET

import numpy as np

from arm_kinematics.urdf_frames import format_numbers as _fmt
from arm_kinematics.urdf_frames import rotation_aligning_z, rpy_from_matrix_urdf

STICK_RADIUS = 0.015    # m


def add_stick_visuals(robot, radius=STICK_RADIUS):
    """Add the visuals to the <robot> element `robot` in place."""
    links = {el.get("name"): el for el in robot.findall("link")}
    for el in links.values():
        visual = ET.SubElement(el, "visual")
        ET.SubElement(ET.SubElement(visual, "geometry"), "sphere", radius=repr(1.5 * radius))
    for joint in robot.findall("joint"):
        origin = joint.find("origin")
        p = np.array([float(v) for v in origin.get("xyz").split()]) if origin is not None else np.zeros(3)
        length = float(np.linalg.norm(p))
        if length < 1e-9:
            continue
        visual = ET.SubElement(links[joint.find("parent").get("link")], "visual")
        ET.SubElement(visual, "origin", xyz=_fmt(p / 2),
                      rpy=_fmt(rpy_from_matrix_urdf(rotation_aligning_z(p / length))))
        ET.SubElement(ET.SubElement(visual, "geometry"), "cylinder", radius=repr(radius),
                      length=repr(length))
