"""RobotModel: the one source of truth for a serial chain's kinematic and inertial constants.

Following Pinocchio's habit, the model holds constants only and no algorithm mutates it.
Every link transform (F12) is factored as

    ^{i−1}_i T(q_i) = pre_i · motion_i(q_i) · post_i

with motion_i = Rz(q_i) (revolute) or Tz(q_i) (prismatic) and constant pre_i, post_i:

    modified DH  Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i) · motion · I
    standard DH  Rz(θ_i) [Tz(d_i) for prismatic] · motion · [Tz(d_i)] Tx(a_i) Rx(α_i)
    URDF         (fixed joints) · origin_i · A_i · motion · A_iᵀ

(Rz(q) commutes with Tz(d), so this is exact.) A URDF joint turns about a general unit axis u;
A_i is a constant rotation whose third column is u, so Rot(u, q) = A_i Rz(q) A_iᵀ and the
motion stays a z-motion for every model: code that uses pre/post never special-cases URDF.
The frame right after pre_i is the joint's *motion frame* (z = joint axis, origin on it).
The same factors place Pinocchio's joints, so the referee is built from the model's numbers.

Frames (F59): ``link_0`` = base {B} = {0}; ``link_i``; ``wrist`` {W} = {N}; ``tool`` {T};
``station`` {S}; the file's base_frame / tool_frame names; for a URDF every link name.
"""
import math

import numpy as np

from arm_kinematics.robot_description import load_description
from arm_kinematics.transforms import (
    inverse_transform,
    link_transform_modified_dh,
    link_transform_standard_dh,
    transform_about_x,
    transform_about_z,
    translation_x,
    translation_z,
)


class UnknownFrameError(ValueError, KeyError):
    """A frame name the model does not know (both a ValueError and, as before, a KeyError)."""

    def __str__(self):
        return str(self.args[0])


class RobotModel:
    """A serial manipulator from a DH table (F13) or a URDF chain, with limits and inertias.

    extra_frames: {name: (k, ^k_name T)} frames rigidly attached to link frame {k}.
    """

    def __init__(self, description, extra_frames=None):
        self.description = description
        self.name = description.name
        self.dh_convention = description.dh_convention   # modified | standard | urdf
        if self.dh_convention not in ("modified", "standard", "urdf"):
            raise ValueError(f"dh_convention must be modified, standard or urdf, got {self.dh_convention!r}")
        self.joints = description.joints
        self.n = len(self.joints)
        self.joint_names = [j.name for j in self.joints]
        self.joint_types = [j.type for j in self.joints]
        self.is_revolute = np.array([j.type == "revolute" for j in self.joints])
        self.is_continuous = np.array([bool(getattr(j, "continuous", False)) for j in self.joints])
        limits = [j.limits for j in self.joints]
        self.lower = np.array([lim.lower for lim in limits])
        self.upper = np.array([lim.upper for lim in limits])
        self.velocity_limits = np.array([lim.velocity for lim in limits])
        self.acceleration_limits = np.array([lim.acceleration for lim in limits])
        self.jerk_limits = np.array([lim.jerk for lim in limits])
        self.effort_limits = np.array([lim.effort for lim in limits])
        self.base_frame = description.base_frame
        self.tool_frame = description.tool_frame
        self.S_B_T = description.S_B_T          # base {B} in station {S}
        self.B_S_T = inverse_transform(self.S_B_T)
        self.N_T_T = description.N_T_T          # tool {T} in the last link frame {N}
        self.gravity_S = description.gravity
        self.gravity_B = self.B_S_T[:3, :3] @ self.gravity_S  # gravity in {B}
        self.pre, self.post = zip(*(self._factor(j) for j in self.joints), strict=True)
        self._post_is_identity = [np.array_equal(p, np.eye(4)) for p in self.post]
        # ^iẐ_i and a point of joint i's axis, in link frame {i}: (0,0,1) and 0 for modified DH.
        self.link_axes = np.array([p[:3, :3].T @ [0.0, 0.0, 1.0] for p in self.post])
        self.link_axis_points = np.array([-p[:3, :3].T @ p[:3, 3] for p in self.post])
        self._frames = self._frame_table(extra_frames or {})
        self.frame_names = list(self._frames) + ["station"]
        for array in (self.lower, self.upper, self.is_revolute, self.is_continuous,
                      self.link_axes, self.link_axis_points, *self.pre, *self.post):
            array.setflags(write=False)
        self._kernel = None
        self._native = None        # the compiled chain; False once known to be missing
        self._fast = None

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_yaml(cls, path, strict=False):
        """Load and validate a robot YAML file (docs/design.md schema, F13).

        strict: a zero link mass or a triangle-breaking inertia tensor is an error, not a warning.
        """
        return cls(load_description(path, strict=strict))

    @classmethod
    def from_urdf(cls, path_or_xml, base_link=None, tip_link=None):
        """A model of the chain base_link → tip_link of a URDF file or XML string.

        Defaults: the root link, and the only leaf that a movable joint moves (an error lists
        them if there are several). See :func:`arm_kinematics.urdf.chain_from_urdf` for what is read.
        """
        from arm_kinematics.urdf import chain_from_urdf
        description, frames = chain_from_urdf(path_or_xml, base_link, tip_link)
        return cls(description, extra_frames=frames)

    def to_urdf(self):
        """URDF XML of this model (links link_0..link_n, tool frame, inertials, limits)."""
        from arm_kinematics.urdf import urdf_from_model
        return urdf_from_model(self)

    def _factor(self, joint):
        if self.dh_convention == "urdf":
            return joint.pre, joint.post
        if self.dh_convention == "modified":
            pre = link_transform_modified_dh(joint.alpha, joint.a, joint.d, joint.theta)
            return pre, np.eye(4)
        if joint.type == "revolute":
            pre = transform_about_z(joint.theta)
            post = translation_z(joint.d) @ translation_x(joint.a) @ transform_about_x(joint.alpha)
        else:
            pre = transform_about_z(joint.theta) @ translation_z(joint.d)
            post = translation_x(joint.a) @ transform_about_x(joint.alpha)
        return pre, post

    def _frame_table(self, extra_frames):
        """name → (link index k, offset ^k_name T or None).

        The F59 names base, wrist, tool (and station) always mean {B}, {W}, {T} ({S}); a URDF
        link of one of those names is kept as ``urdf:<name>``. Other URDF link names win over
        the numbered aliases link_i (so a re-imported export keeps its link_i frames).
        """
        reserved = {"base": (0, None), "wrist": (self.n, None), "tool": (self.n, self.N_T_T)}
        table = dict(reserved)
        for name, (k, offset) in extra_frames.items():
            if not 0 <= k <= self.n:
                raise ValueError(f"extra_frames[{name!r}]: link index must be 0..{self.n}, got {k}")
            key = f"urdf:{name}" if name in reserved or name == "station" else name
            table[key] = (k, None if np.array_equal(offset, np.eye(4)) else np.asarray(offset, float))
        for i in range(self.n + 1):
            table.setdefault(f"link_{i}", (i, None))
        table.setdefault(self.base_frame, (0, None))
        table.setdefault(self.tool_frame, (self.n, self.N_T_T))
        return table

    def is_base_frame(self, frame):
        """True when the named frame is {B} itself (base, link_0, the base_frame name, …)."""
        entry = self._frames.get(frame)
        return entry is not None and entry[0] == 0 and entry[1] is None

    # ---- link transforms (F12) ----------------------------------------------------------
    def motion(self, i, q_i):
        """motion_i(q_i): Rz(q_i) for a revolute joint, Tz(q_i) for a prismatic one (0-based i)."""
        return transform_about_z(q_i) if self.is_revolute[i] else translation_z(q_i)

    def link_transform(self, i, q_i):
        """F12. ^{i−1}_i T for joint i (1-based, as in the textbook) at joint value q_i.

        DH models use the closed form of their convention; URDF chains pre · motion · post.
        """
        if not 1 <= i <= self.n:
            raise ValueError(f"i must be a joint number 1..{self.n}, got {i}")
        j = self.joints[i - 1]
        if self.dh_convention == "urdf":
            return self.pre[i - 1] @ self.motion(i - 1, q_i) @ self.post[i - 1]
        theta, d = (j.theta + q_i, j.d) if j.type == "revolute" else (j.theta, j.d + q_i)
        if self.dh_convention == "modified":
            return link_transform_modified_dh(j.alpha, j.a, d, theta)
        return link_transform_standard_dh(j.alpha, j.a, d, theta)

    def link_transforms(self, q):
        """[^0_1 T, ^1_2 T, ..., ^{N−1}_N T] at configuration q."""
        q = self.check_configuration(q)
        return [self.link_transform(i + 1, q[i]) for i in range(self.n)]

    # ---- forward kinematics -------------------------------------------------------------
    def link_frames(self, q):
        """F12/F13. (n+1, 4, 4): ^0_i T for i = 0..n (frame 0 is the base {B}).

        Runs the compiled kernel (:meth:`fast`); :meth:`link_frames_dh_product` is the textbook
        product it is tested against.
        """
        return (self._fast or self._build_fast()).link_frames(q)

    def link_frames_dh_product(self, q):
        """F12/F13 as in the textbook: the product of the link transforms, in numpy.

        Right-multiplying by Rz(q) only mixes columns 0 and 1, by Tz(q) only moves column 3.
        """
        q = self.check_configuration(q).tolist()          # Python floats: math.cos is 10× np.cos
        frames = np.empty((self.n + 1, 4, 4))
        frames[0] = np.eye(4)
        T = frames[0]
        for i in range(self.n):
            T = T @ self.pre[i]
            if self.is_revolute[i]:
                c, s = math.cos(q[i]), math.sin(q[i])
                x, y = T[:, 0].copy(), T[:, 1].copy()
                T[:, 0], T[:, 1] = c * x + s * y, c * y - s * x
            else:
                T[:, 3] += q[i] * T[:, 2]
            if not self._post_is_identity[i]:
                T = T @ self.post[i]
            frames[i + 1] = T
        return frames

    def _lookup(self, frame):
        if frame in self._frames:
            return self._frames[frame]
        raise UnknownFrameError(f"unknown frame {frame!r}; known frames: {', '.join(self.frame_names)}")

    def frame_link(self, frame):
        """(k, ^k_frame T): the link frame {k} a named frame is fixed to, and its constant offset."""
        if frame == "station":
            raise UnknownFrameError("frame 'station' is not attached to a link (it is ^B_S T = model.B_S_T)")
        k, offset = self._lookup(frame)
        return k, np.eye(4) if offset is None else offset.copy()

    def frame_transform(self, frames, frame):
        """F59. ^B_frame T from the (n+1) link frames of :meth:`link_frames`."""
        if frame == "station":
            return self.B_S_T.copy()
        k, offset = self._lookup(frame)
        return frames[k].copy() if offset is None else frames[k] @ offset

    def fk(self, q, frame="tool", reference="base"):
        """F12/F59. 4×4 pose of a named frame in `reference` (default {B}): ^ref_frame T(q).

        Runs the compiled kernel (:meth:`fast`); :meth:`fk_dh_product` is the textbook formulation.

        >>> import pathlib
        >>> m = RobotModel.from_yaml(pathlib.Path(__file__).parents[1] / "config/robots/planar_3r.yaml")
        >>> bool(np.allclose(m.fk([0.0, 0.0, 0.0])[:3, 3], [1.1, 0.0, 0.0]))
        True
        """
        return (self._fast or self._build_fast()).fk(q, frame, reference)

    def fk_dh_product(self, q, frame="tool", reference="base"):
        """F12/F59 as in the textbook: :meth:`fk` from :meth:`link_frames_dh_product`."""
        frames = self.link_frames_dh_product(q)
        T = self.frame_transform(frames, frame)
        if self.is_base_frame(reference):
            return T
        return inverse_transform(self.frame_transform(frames, reference)) @ T

    # ---- the compiled paths -----------------------------------------------------------------
    @property
    def fast(self):
        """The compiled single-configuration path: the C++ chain kernel
        (:func:`arm_kinematics.fast_kinematics.native_chain`), or, when it is not built,
        Pinocchio (``pinocchio_model.PublicKinematics``). Both check q and frame names as
        :meth:`check_configuration` and :meth:`frame_link` do."""
        return self._fast or self._build_fast()

    @property
    def native(self):
        """The compiled chain kernel (``arm_kinematics._native.chain.Chain``), or None if not built."""
        if self._native is None:
            from arm_kinematics.fast_kinematics import native_chain
            self._native = native_chain(self) or False
        return self._native or None

    def _build_fast(self):
        fast = self.native
        if fast is None:
            from arm_kinematics.pinocchio_model import PublicKinematics
            fast = PublicKinematics(self)
        self._fast = fast
        # From now on model.fk(q) is the compiled function itself (an instance attribute wins
        # over the method): no Python frame at all between the caller and the kernel.
        self.fk, self.jacobian, self.link_frames = fast.fk, fast.jacobian, fast.link_frames
        return fast

    def __getstate__(self):
        """Pickle the constants only; the compiled paths are rebuilt on first use."""
        state = dict(self.__dict__)
        for key in ("fk", "jacobian", "link_frames"):
            state.pop(key, None)
        state["_fast"] = state["_kernel"] = state["_native"] = None
        return state

    # ---- batch forward kinematics and Jacobians -------------------------------------------
    @property
    def kernel(self):
        """The numpy batch kernel (:class:`~arm_kinematics.fast_kinematics.ChainKernel`): the fallback."""
        if self._kernel is None:
            from arm_kinematics.fast_kinematics import ChainKernel
            self._kernel = ChainKernel(self)
        return self._kernel

    def fk_batch(self, Q, frame="tool"):
        """F12/F13 vectorised: (N, n) configurations → (N, 4, 4) poses of `frame` in {B}.

        Runs the compiled kernel; without it, the numpy :attr:`kernel`.
        """
        native = self.native
        if native is not None:
            return native.fk_batch(Q, frame)
        Q = self.check_batch(Q)
        if frame == "station":
            return np.broadcast_to(self.B_S_T, (Q.shape[0], 4, 4)).copy()
        k, offset = self._lookup(frame)
        T = self.kernel.frames(Q, k)
        return T if offset is None else T @ offset

    def link_frames_batch(self, Q):
        """(N, n) → (N, n+1, 4, 4): every link frame ^0_i T for every configuration."""
        native = self.native
        if native is not None:
            return native.link_frames_batch(Q)
        return self.kernel.all_frames(self.check_batch(Q))

    def jacobian_batch(self, Q, frame="base", tip="tool"):
        """F22/F23 vectorised: (N, n) → (N, 6, n) Jacobians of `tip`'s origin, rows [v; ω], in `frame`."""
        native = self.native
        if native is not None:
            return native.jacobian_batch(Q, frame, tip)
        Q = self.check_batch(Q)
        k, offset = self._lookup(tip)
        J, _ = self.kernel.jacobians(Q, k, np.eye(4) if offset is None else offset)
        if self.is_base_frame(frame):
            return J
        R = self.fk_batch(Q, frame)[:, :3, :3]                 # ^B_frame R
        return np.concatenate((np.einsum("nji,njk->nik", R, J[:, :3]),
                               np.einsum("nji,njk->nik", R, J[:, 3:])), axis=1)

    # ---- Jacobian (F22, F23) ------------------------------------------------------------
    def joint_axes(self, frames):
        """Joint axes Ẑ_i and axis points P_i (in {B}) from the link frames.

        Joint i moves about the z axis of its motion frame ^0_{i−1}T · pre_i (modified DH:
        frame {i}; standard DH: frame {i−1} turned by θ_i; URDF: the joint's axis).
        """
        Z = np.empty((self.n, 3))
        P = np.empty((self.n, 3))
        for i in range(self.n):
            A = frames[i] @ self.pre[i]
            Z[i], P[i] = A[:3, 2], A[:3, 3]
        return Z, P

    def jacobian(self, q, frame="base", tip="tool"):
        """F22/F23. 6×n geometric Jacobian of `tip`'s origin, rows [v; ω], expressed in `frame`.

        Runs the compiled kernel (:meth:`fast`); :meth:`jacobian_from_axes` is the textbook formulation (and
        ``velocities.jacobian_from_propagation`` the velocity-propagation one).
        """
        return (self._fast or self._build_fast()).jacobian(q, frame, tip)

    def jacobian_from_axes(self, q, frame="base", tip="tool"):
        """F22/F23 as in the textbook: the geometric Jacobian column by column from the joint axes.

        Revolute column [Ẑ_i × (P_tip − P_i); Ẑ_i], prismatic column [Ẑ_i; 0] (F22); joints
        beyond `tip` give zero columns; frame ≠ base: diag(^frame_B R, ^frame_B R) J (F23).
        """
        frames = self.link_frames_dh_product(q)
        k, _ = self._lookup(tip)
        Z, P = self.joint_axes(frames)
        p_tip = self.frame_transform(frames, tip)[:3, 3]
        revolute = self.is_revolute[:k, None]
        J = np.zeros((6, self.n))
        J[:3, :k] = np.where(revolute, np.cross(Z[:k], p_tip - P[:k]), Z[:k]).T
        J[3:, :k] = np.where(revolute, Z[:k], 0.0).T
        if not self.is_base_frame(frame):
            R = self.frame_transform(frames, frame)[:3, :3].T   # ^frame_B R
            J = np.vstack((R @ J[:3], R @ J[3:]))
        return J

    # ---- checks -------------------------------------------------------------------------
    def check_configuration(self, q):
        """q as a float array of length n; raises ValueError naming the problem."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n,):
            raise ValueError(f"q must have {self.n} entries ({', '.join(self.joint_names)}), "
                             f"got shape {q.shape}")
        if not np.all(np.isfinite(q)):
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(q))]
            raise ValueError(f"q is not finite for joint(s) {', '.join(bad)}")
        return q

    def check_batch(self, Q):
        """Q as a float (N, n) array of finite values; raises ValueError naming the problem."""
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.n:
            raise ValueError(f"Q must have shape (N, {self.n}), got {Q.shape}")
        if not np.all(np.isfinite(Q)):
            rows = np.flatnonzero(~np.all(np.isfinite(Q), axis=1))
            raise ValueError(f"Q is not finite in row(s) {rows[:10].tolist()}")
        return Q

    def within_limits(self, q, tolerance=0.0):
        """True when lower − tolerance ≤ q ≤ upper + tolerance for every joint."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tolerance) and np.all(q <= self.upper + tolerance))

    def __repr__(self):
        return f"RobotModel({self.name!r}, {self.dh_convention}, {self.n} joints)"
