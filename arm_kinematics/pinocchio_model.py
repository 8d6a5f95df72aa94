"""Pinocchio from a RobotModel: the independent referee in tests, and the nodes' fast backend.

Joint i of Pinocchio sits where the factorisation of :mod:`arm_kinematics.model` puts the
joint motion: its placement in joint i−1 is post_{i−1} · pre_i, and link i's body (inertia, and
the chain frame {i}, named ``chain_frame(i)`` = ``"{i}"``) sits at post_i in it. ``tool`` and every
named frame of the model (``link_i``, URDF link names, base/tool frame names) are operational
frames placed where the model's own ``frame_link`` puts them, so for a robot file
``data.oMf[model.getFrameId("link_3")]`` is ^0_3 T, and for a URDF whose link ``link_3`` is not
the chain frame {3} (e.g. a standard-DH export, where ``axis_3`` is) it is that URDF link, as in
``RobotModel.fk``. Every joint is a z-joint (RZ / PZ), whichever convention the model came from
(URDF axes are aligned by pre/post).
"""
import math
import threading

import numpy as np
import pinocchio as pin

from arm_kinematics.transforms import inverse_transform


def chain_frame(i):
    """Name of the chain frame {i} in the Pinocchio model: Craig's notation, which no robot file
    or URDF link uses, so it never shadows a named frame."""
    return f"{{{i}}}"


def build_pinocchio_model(robot, with_armature=False):
    """A ``pinocchio.Model`` of `robot` (gravity in {B}; link inertias where the file has them).

    with_armature: add the reflected rotor inertia η² I_m of each actuator (F50) to the
    joint-space inertia, as Pinocchio's ``model.armature``.
    """
    model = pin.Model()
    model.name = robot.name
    model.gravity = pin.Motion(np.asarray(robot.gravity_B, dtype=float), np.zeros(3))
    model.addFrame(pin.Frame(chain_frame(0), 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    parent = 0
    previous_post = np.eye(4)
    armature = np.zeros(robot.n)
    for i, joint in enumerate(robot.joints):
        placement = pin.SE3(previous_post @ robot.pre[i])
        joint_model = pin.JointModelRZ() if joint.type == "revolute" else pin.JointModelPZ()
        joint_id = model.addJoint(parent, joint_model, placement, joint.name)
        limits = joint.limits
        model.lowerPositionLimit[i] = limits.lower
        model.upperPositionLimit[i] = limits.upper
        model.velocityLimit[i] = limits.velocity
        model.effortLimit[i] = limits.effort
        body_placement = pin.SE3(robot.post[i])
        if joint.inertial is not None:
            inertia = pin.Inertia(joint.inertial.mass, np.asarray(joint.inertial.com, dtype=float),
                                  np.asarray(joint.inertial.inertia, dtype=float))
            model.appendBodyToJoint(joint_id, inertia, body_placement)
        if joint.actuator is not None:
            armature[i] = joint.actuator.gear_ratio ** 2 * joint.actuator.rotor_inertia
        model.addFrame(pin.Frame(chain_frame(i + 1), joint_id, 0, body_placement, pin.FrameType.OP_FRAME))
        parent = joint_id
        previous_post = robot.post[i]
    tool = pin.SE3(robot.post[-1] @ robot.N_T_T)
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    for name in robot.frame_names:
        if name == "station" or model.existFrame(name):
            continue
        k, offset = robot.frame_link(name)
        placement = offset if k == 0 else robot.post[k - 1] @ offset
        model.addFrame(pin.Frame(name, k, 0, pin.SE3(placement), pin.FrameType.OP_FRAME))
    if with_armature:
        model.armature = armature
    return model


class KinematicsBackend:
    """Single-configuration FK, Jacobian and twist through Pinocchio, for the nodes (F12, F22).

    Same numbers as :class:`RobotModel` (tests hold them to 1e-12), at C++ speed. Holds one
    ``pinocchio.Data`` work buffer, so one backend serves one thread. Every call checks q (a
    float array of n finite values; ValueError naming the problem otherwise).

    The hot calls (tool_pose, jacobian) are closures over the Pinocchio objects: measured, each
    attribute lookup and numpy reduction counts at this scale (Pinocchio's own FK is ~0.6 µs),
    so the finite check is a Python sum over q.tolist() (0.2 µs; numpy's isfinite costs 1 µs)
    and Pinocchio's own size check is used, re-raised with our message.
    """

    def __init__(self, robot):
        self.robot = robot
        self.model = build_pinocchio_model(robot)
        self.data = self.model.createData()
        self.n = robot.n
        self.tool_id = self.model.getFrameId("tool")
        self.link_ids = [self.model.getFrameId(chain_frame(i)) for i in range(robot.n + 1)]
        self._ids = {}
        model, data, tool_id, check = self.model, self.data, self.tool_id, robot.check_configuration
        shape = (robot.n,)
        forward, update = pin.forwardKinematics, pin.updateFramePlacement
        frame_jacobian = pin.computeFrameJacobian
        world_aligned, isfinite, to_xyz_quat = pin.LOCAL_WORLD_ALIGNED, math.isfinite, pin.SE3ToXYZQUAT

        def checked(q):
            try:
                if q.shape == shape and isfinite(sum(q.tolist())):
                    return q                # dtype: Pinocchio converts or refuses
            except (AttributeError, TypeError):   # not a 1-D ndarray
                pass
            return check(q)                 # raises, or converts (a list, …)

        def tool_pose(q):
            """^B_T T(q), 4×4 (F12)."""
            try:
                if not isfinite(sum(q.tolist())):
                    q = check(q)
                forward(model, data, q)
            except Exception:               # wrong size or type: our message, or converted
                forward(model, data, check(q))
            return update(model, data, tool_id).homogeneous

        def tool_pose_xyz_quat_xyzw(q):
            """^B_T T(q) as [x, y, z, qx, qy, qz, qw] (m; ROS quaternion order), for PoseStamped."""
            try:
                if not isfinite(sum(q.tolist())):
                    q = check(q)
                forward(model, data, q)
            except Exception:
                forward(model, data, check(q))
            return to_xyz_quat(update(model, data, tool_id))

        def tool_jacobian(q):
            """6×n Jacobian [v; ω] of the tool origin in {B} (F22)."""
            try:
                if not isfinite(sum(q.tolist())):
                    q = check(q)
                return frame_jacobian(model, data, q, tool_id, world_aligned)
            except Exception:
                return frame_jacobian(model, data, check(q), tool_id, world_aligned)

        self.checked, self.tool_pose, self.tool_jacobian = checked, tool_pose, tool_jacobian
        self.tool_pose_xyz_quat_xyzw = tool_pose_xyz_quat_xyzw

    def frame_id(self, frame):
        """Pinocchio frame id of a model frame name (ValueError for any other name: Pinocchio's
        own "universe" and chain frames "{i}" are not frames of the model)."""
        if frame not in self._ids:
            self.robot.frame_link(frame)            # raises UnknownFrameError naming the frames
            self._ids[frame] = self.model.getFrameId(frame)
        return self._ids[frame]

    def frame_pose(self, q, frame):
        """^B_frame T(q), 4×4, for any named frame of the model."""
        if frame == "station":
            return self.robot.B_S_T.copy()
        frame_id = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, self.checked(q))
        return pin.updateFramePlacement(self.model, self.data, frame_id).homogeneous

    def link_poses(self, q):
        """(n+1, 4, 4): ^0_i T for i = 0..n, as ``RobotModel.link_frames``."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, self.checked(q))
        update = pin.updateFramePlacement
        return np.array([update(model, data, i).homogeneous for i in self.link_ids])

    def jacobian(self, q, frame="base", tip="tool"):
        """6×n Jacobian of `tip`'s origin, rows [v; ω], expressed in `frame` (base or any frame)."""
        tip_id = self.tool_id if tip == "tool" else self.frame_id(tip)
        q = self.checked(q)
        if frame == tip:
            return pin.computeFrameJacobian(self.model, self.data, q, tip_id, pin.LOCAL)
        J = pin.computeFrameJacobian(self.model, self.data, q, tip_id, pin.LOCAL_WORLD_ALIGNED)
        if self.robot.is_base_frame(frame):
            return J
        if frame == "station":
            R = self.robot.S_B_T[:3, :3]
        else:
            R = pin.updateFramePlacement(self.model, self.data, self.frame_id(frame)).rotation.T
        return np.vstack((R @ J[:3], R @ J[3:]))

    def tool_twist(self, q, qd):
        """[v; ω] of the tool origin in {B}: J(q) q̇ (F22)."""
        qd = np.asarray(qd, dtype=float)
        if qd.shape != (self.n,) or not np.all(np.isfinite(qd)):
            raise ValueError(f"qd must be {self.n} finite joint rates, got {qd!r}")
        return self.tool_jacobian(q) @ qd


class PublicKinematics:
    """Pinocchio behind ``RobotModel.fk``, ``.jacobian``, ``.link_frames`` when the compiled chain
    kernel (``arm_kinematics._native.chain``) is not built (F12, F22, F23).

    Same contract as the textbook methods (``RobotModel.fk_dh_product``, ``link_frames_dh_product``,
    ``jacobian_from_axes``), which stay as the readable reference the tests compare against.
    Thread-safe: one ``pinocchio.Data`` per thread. Only the model's own frame names are
    accepted (Pinocchio's extra "universe" is not a frame of ours). The common calls (tool in
    {B}) are closures with their locals bound, because at ~1 µs per Pinocchio call a Python
    attribute lookup or a numpy reduction is a visible share of the time.
    """

    def __init__(self, robot):
        self.robot = robot
        self.model = model = build_pinocchio_model(robot)
        self._local = local = threading.local()
        names = [f for f in robot.frame_names if f != "station"]
        self.ids = ids = {f: model.getFrameId(f) for f in names}
        link_ids = [model.getFrameId(chain_frame(i)) for i in range(robot.n + 1)]
        base_names = frozenset(f for f in names if robot.is_base_frame(f))
        tool_id, shape, check = ids["tool"], (robot.n,), robot.check_configuration
        forward, update = pin.forwardKinematics, pin.updateFramePlacement
        frame_jacobian, lwa, local_frame = pin.computeFrameJacobian, pin.LOCAL_WORLD_ALIGNED, pin.LOCAL
        isfinite, B_S_T = math.isfinite, robot.B_S_T

        def data_of_thread():
            try:
                return local.data
            except AttributeError:
                local.data = model.createData()
                return local.data

        def checked(q):
            try:
                if q.shape == shape and isfinite(sum(q.tolist())):
                    return q
            except (AttributeError, TypeError):
                pass
            return check(q)

        def frame_id(frame):
            try:
                return ids[frame]
            except (KeyError, TypeError):
                robot.frame_link(frame)          # raises UnknownFrameError naming the frames
                raise

        def placement(data, frame):
            if frame == "station":
                return B_S_T
            return update(model, data, frame_id(frame)).homogeneous

        def fk(q, frame="tool", reference="base"):
            """F12/F59. ^reference_frame T(q), 4×4 (RobotModel.fk, compiled)."""
            # the common case costs one finite check; Pinocchio itself refuses a wrong size or
            # dtype, and any refusal goes through check(), which raises our message or converts
            try:
                data = local.data
                if not isfinite(sum(q.tolist())):
                    raise ValueError
                forward(model, data, q)
            except Exception:           # no Data for this thread yet, not finite, a list, a size
                data = data_of_thread()
                q = check(q)
                forward(model, data, q)
            if frame == "tool" and reference in base_names:
                return update(model, data, tool_id).homogeneous
            T = placement(data, frame)
            if reference in base_names:
                return T.copy()
            return inverse_transform(placement(data, reference)) @ T

        def link_frames(q):
            """F12/F13. (n+1, 4, 4): ^0_i T, i = 0..n (RobotModel.link_frames, compiled)."""
            data = data_of_thread()
            forward(model, data, checked(q))
            # one updateFramePlacement per link: indexing data.oMf costs ~5 µs per element
            return np.array([update(model, data, i).homogeneous for i in link_ids])

        def jacobian(q, frame="base", tip="tool"):
            """F22/F23. 6×n Jacobian [v; ω] of `tip`'s origin in `frame` (RobotModel.jacobian, compiled)."""
            tip_id = tool_id if tip == "tool" else frame_id(tip)
            try:
                data = local.data
                if not isfinite(sum(q.tolist())):
                    raise ValueError
                if frame in base_names:
                    return frame_jacobian(model, data, q, tip_id, lwa)
                if q.shape != shape:    # the calls below are outside this try
                    raise ValueError
            except Exception:           # as in fk: check() raises our message or converts
                data = data_of_thread()
                q = check(q)
            if frame in base_names:
                return frame_jacobian(model, data, q, tip_id, lwa)
            if frame == tip:
                return frame_jacobian(model, data, q, tip_id, local_frame)
            J = frame_jacobian(model, data, q, tip_id, lwa)    # also runs forward kinematics
            R = placement(data, frame)[:3, :3].T             # ^frame_B R
            return np.vstack((R @ J[:3], R @ J[3:]))

        self.fk, self.link_frames, self.jacobian = fk, link_frames, jacobian
