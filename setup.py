"""ament_python package arm_suite: pure math packages plus thin rclpy nodes."""
import glob

import numpy
from setuptools import Extension, find_packages, setup

PACKAGE = "arm_suite"

# Executable name -> module:function. Every node is a console script, so it is on the venv's
# PATH after ./arm setup and under lib/arm_suite (setup.cfg) for `ros2 run` on a full install.
NODES = {
    "sim_driver": "arm_control.nodes.sim_driver:main",
    "fk_publisher": "arm_kinematics.nodes.fk_publisher:main",
    "trajectory_server": "arm_control.nodes.trajectory_server:main",
    "ik_server": "arm_kinematics.nodes.ik_server:main",
    "dynamics_server": "arm_dynamics.nodes.dynamics_server:main",
    "arm_controller": "arm_control.nodes.arm_controller:main",
    "robot_markers": "arm_kinematics.nodes.robot_markers:main",
    "arm_bringup": "arm_control.bringup:main",
    "arm-suite": "arm_control.cli.main:main",
    "bag_recorder": "arm_control.nodes.bag_recorder:main",
    "bag_player": "arm_control.nodes.bag_player:main",
    "arm-bag": "arm_control.bag.cli:main",
}

# Compiled kernels: every arm_kinematics/_native/<name>.cpp is the extension module
# arm_kinematics._native.<name> (C++17, the CPython C API only; built in place by ./arm setup).
NATIVE_KERNELS = [
    Extension(f"arm_kinematics._native.{path[len('arm_kinematics/_native/'):-len('.cpp')]}", [path],
              depends=glob.glob("arm_kinematics/_native/*.hpp"), language="c++",
              include_dirs=[numpy.get_include()],   # the numpy C API (arrays in and out without copies)
              extra_compile_args=["-std=c++17", "-O2", "-fno-math-errno"])
    for path in sorted(glob.glob("arm_kinematics/_native/*.cpp"))
]

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["arm_ros*", "arm_kinematics*", "arm_dynamics*", "arm_control*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob.glob("config/*.yaml")),
        ("share/" + PACKAGE + "/config/robots", glob.glob("config/robots/*")),
        ("share/" + PACKAGE + "/config/params", glob.glob("config/params/*")),
        ("share/" + PACKAGE + "/config/joint_limits", glob.glob("config/joint_limits/*")),
        ("share/" + PACKAGE + "/launch", glob.glob("launch/*.py")),
    ],
    ext_modules=NATIVE_KERNELS,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="arm_suite developers",
    description="Kinematics, dynamics, trajectories and control of a serial manipulator as ROS 2 nodes",
    license="Apache-2.0",
    entry_points={"console_scripts": [f"{exe} = {target}" for exe, target in NODES.items()]},
)
