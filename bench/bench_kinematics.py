"""Per-call time of forward kinematics and Jacobians: the public API (RobotModel.fk / .jacobian /
.link_frames, compiled), the nodes' path (KinematicsBackend), the textbook numpy path
(fk_dh_product, jacobian_from_axes, velocity propagation) and Pinocchio's own Python calls, on
the same configurations in the same run (PUMA 560 if its file exists, else a PUMA-like 6R built
here), plus batch FK throughput (RobotModel.fk_batch) next to a loop of Pinocchio calls.

Figures only (`name: value unit`); nothing here passes or fails on time.
Run: `.venv/bin/python -c "import bench.bench_kinematics as b; b.run()"` or `./arm bench kinematics`.
"""
import pathlib
import time

import numpy as np
import pinocchio as pin

from arm_kinematics import RobotModel
from arm_kinematics.pinocchio_model import KinematicsBackend
from arm_kinematics.robot_description import description_from_dict
from arm_kinematics.velocities import jacobian_from_propagation
from bench.marks import mark

ROOT = pathlib.Path(__file__).resolve().parent.parent
STATES = 200
REPEATS = 7
BATCH = 100_000


def _robot():
    path = ROOT / "config" / "robots" / "puma560.yaml"
    if path.exists():
        return RobotModel.from_yaml(path)
    lim = {"lower": -3.0, "upper": 3.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0, "effort": 1.0}
    rows = [(0, 0, 0), (-np.pi / 2, 0, 0), (0, 0.4318, 0.15005), (-np.pi / 2, 0.0203, 0.4318),
            (np.pi / 2, 0, 0), (-np.pi / 2, 0, 0)]
    joints = [dict(name=f"joint_{i + 1}", type="revolute", alpha=al, a=a, d=d, theta=0.0, limits=lim)
              for i, (al, a, d) in enumerate(rows)]
    return RobotModel(description_from_dict(dict(name="puma_like", dh_convention="modified", joints=joints)))


def _per_call_us(function, states, repeats=REPEATS):
    """Median over `repeats` sweeps of the mean time of one call, in µs."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for q in states:
            function(q)
        times.append((time.perf_counter() - start) / len(states))
    return 1e6 * float(np.median(times))


def _throughput(function, Q, repeats=5):
    """Configurations per second of function(Q), median over `repeats` runs after one warm-up."""
    function(Q)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function(Q)
        times.append(time.perf_counter() - start)
    return Q.shape[0] / float(np.median(times))


def run():
    model = _robot()
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    hi = np.where(np.isfinite(model.upper), model.upper, np.pi)
    states = list(rng.uniform(lo, hi, size=(STATES, model.n)))
    backend = KinematicsBackend(model)
    pm, data = backend.model, backend.model.createData()
    tool = pm.getFrameId("tool")
    fk, update, update_all = pin.forwardKinematics, pin.updateFramePlacement, pin.updateFramePlacements
    frames_fk, frame_jacobian = pin.framesForwardKinematics, pin.computeFrameJacobian
    lwa = pin.LOCAL_WORLD_ALIGNED

    def pin_fk_one_frame(q):
        fk(pm, data, q)
        return update(pm, data, tool).homogeneous

    def pin_fk_all_frames(q):
        fk(pm, data, q)
        update_all(pm, data)
        return data.oMf[tool].homogeneous

    def pin_frames_fk(q):
        frames_fk(pm, data, q)
        return data.oMf[tool].homogeneous

    print(f"robot: {model.name} ({model.n} joints)")
    node_fk = _per_call_us(backend.tool_pose, states)
    pin_fk = _per_call_us(pin_fk_one_frame, states)
    print(f"fk_node_backend_tool_pose: {node_fk:.2f} us")
    print(f"fk_node_backend_tool_pose_xyz_quat_xyzw: "
          f"{_per_call_us(backend.tool_pose_xyz_quat_xyzw, states):.2f} us")
    print(f"fk_pinocchio_forwardKinematics_updateFramePlacement: {pin_fk:.2f} us")
    print(f"fk_pinocchio_forwardKinematics_updateFramePlacements: "
          f"{_per_call_us(pin_fk_all_frames, states):.2f} us")
    print(f"fk_pinocchio_framesForwardKinematics: {_per_call_us(pin_frames_fk, states):.2f} us")
    print(f"fk_node_over_pinocchio: {node_fk / pin_fk:.2f} x")
    model.fk(states[0])                                   # builds the compiled path
    public_fk = _per_call_us(model.fk, states)
    print(f"fk_public_model_fk: {public_fk:.2f} us")
    print(f"fk_public_over_pinocchio: {public_fk / pin_fk:.2f} x  {mark(public_fk / pin_fk, 1.5, 'x')}")
    print(f"fk_textbook_model_fk_dh_product: {_per_call_us(model.fk_dh_product, states):.2f} us")
    print(f"link_poses_node_backend: {_per_call_us(backend.link_poses, states):.2f} us")
    print(f"link_frames_public_model_link_frames: {_per_call_us(model.link_frames, states):.2f} us")
    print(f"link_frames_textbook_model_link_frames_dh_product: "
          f"{_per_call_us(model.link_frames_dh_product, states):.2f} us")

    node_jac = _per_call_us(backend.tool_jacobian, states)
    pin_jac = _per_call_us(lambda q: frame_jacobian(pm, data, q, tool, lwa), states)
    print(f"jacobian_node_backend_tool_jacobian: {node_jac:.2f} us")
    print(f"jacobian_node_backend_jacobian_tool_frame: "
          f"{_per_call_us(lambda q: backend.jacobian(q, 'tool'), states):.2f} us")
    print(f"jacobian_pinocchio_computeFrameJacobian: {pin_jac:.2f} us")
    print(f"jacobian_node_over_pinocchio: {node_jac / pin_jac:.2f} x")
    public_jac = _per_call_us(model.jacobian, states)
    print(f"jacobian_public_model_jacobian: {public_jac:.2f} us")
    print(f"jacobian_public_over_pinocchio: {public_jac / pin_jac:.2f} x  "
          f"{mark(public_jac / pin_jac, 1.5, 'x')}")
    print(f"jacobian_textbook_model_jacobian_from_axes: "
          f"{_per_call_us(model.jacobian_from_axes, states):.2f} us")
    print(f"jacobian_textbook_velocity_propagation: "
          f"{_per_call_us(lambda q: jacobian_from_propagation(model, q), states):.2f} us")

    Q = rng.uniform(lo, hi, size=(BATCH, model.n))
    print(f"batch_fk_fk_batch_tool: {_throughput(model.fk_batch, Q):.3e} configs/s")
    print(f"batch_fk_link_frames_batch: {_throughput(model.link_frames_batch, Q):.3e} configs/s")
    print(f"batch_jacobian_jacobian_batch: {_throughput(model.jacobian_batch, Q):.3e} configs/s")
    Qs = Q[:20_000]
    loop = _throughput(lambda A: [pin_fk_one_frame(q) for q in A], Qs)
    print(f"batch_fk_pinocchio_python_loop: {loop:.3e} configs/s")
