"""Vectorised forward kinematics and Jacobians for many configurations at once (F12, F13, F22).

A chain's transform is a product of elementary factors; right-multiplying a 4×4 by one of
them touches only a few columns:

    · Rx(α)   mixes columns 1 and 2          · Tx(a)  adds a·col 0 to col 3
    · Rz(θ)   mixes columns 0 and 1          · Tz(d)  adds d·col 2 to col 3

so the batch kernel keeps the three rotation columns and the origin as (3, N) arrays
(structure of arrays: every numpy call runs over N contiguous numbers) and applies each factor
as 2–6 array operations, never a 4×4 matrix product. The constant bottom row [0 0 0 1] is never
computed. A general constant factor (URDF joint origins) is applied column by column, skipping
zero entries and multiplications by ±1, so axis-aligned URDF joints stay cheap too.
Work runs in chunks that fit in cache. ``RobotModel.fk_batch`` and friends use it when the
compiled kernel is not built.

:func:`native_chain` builds that compiled kernel (``arm_kinematics._native.chain``, C++): the same
pre_i · motion(q_i) · post_i factors, one configuration at a time in 3×4 transforms, behind
``RobotModel.fk`` / ``.jacobian`` / ``.link_frames`` and their batch forms, and the numeric IK.
"""
import numpy as np

from arm_kinematics._native import load

# Elementary factor codes. A factor is (code, joint index or -1, constant a, constant b):
#   RX: Rx(α), a=cos α, b=sin α          RZ: Rz(θ) constant, a=cos θ, b=sin θ
#   RZQ: Rz(q_j + a)                      TX: Tx(a)        TZ: Tz(a)     TZQ: Tz(q_j + a)
#   MAT: constant 4×4 transform a
RX, RZ, RZQ, TX, TZ, TZQ, MAT = range(7)
_CHUNK = 8192  # configurations per pass: (3, 8192) doubles = 196 kB per column array


def native_chain(model):
    """The compiled chain of `model` (``arm_kinematics._native.chain.Chain``), or None.

    None (with one warning, from ``_native.load``) when the kernel is not built; None also for
    a chain longer than the kernel's MAX_JOINTS. Its frame table is the model's own (the F59
    names, URDF links, ``station`` as a frame fixed in {B}); errors are the model's: a bad q
    goes to ``check_configuration``, an unknown name to ``frame_link``.
    """
    module = load("chain")
    if module is None or model.n > module.MAX_JOINTS:
        return None
    names = list(model._frames)
    index = {name: i for i, name in enumerate(names)}
    index["station"] = len(names)
    frames = [model._frames[name] for name in names] + [(-1, model.B_S_T)]
    return module.Chain(model.pre, model.post, model.is_revolute.tolist(), index, frames,
                        model.check_configuration, model.check_batch, model.frame_link)


def factors_of_joint(model, i):
    """Elementary factors of ^{i−1}_i T(q_i) (0-based joint i), q_i entering as RZQ or TZQ.

    DH models are written in their own factors (the offset θ_i or d_i is added to q before
    the cosine, as in F12); other models use pre_i · motion(q_i) · post_i.
    """
    joint = model.joints[i]
    revolute = bool(model.is_revolute[i])
    convention = model.dh_convention
    if convention in ("modified", "standard"):
        if revolute:
            rz, tz = (RZQ, i, joint.theta, 0.0), (TZ, -1, joint.d, 0.0)
        else:
            rz, tz = (RZ, -1, np.cos(joint.theta), np.sin(joint.theta)), (TZQ, i, joint.d, 0.0)
        rx = (RX, -1, np.cos(joint.alpha), np.sin(joint.alpha))
        tx = (TX, -1, joint.a, 0.0)
        sequence = [rx, tx, rz, tz] if convention == "modified" else [rz, tz, tx, rx]
    else:
        motion = (RZQ, i, 0.0, 0.0) if revolute else (TZQ, i, 0.0, 0.0)
        sequence = [(MAT, -1, model.pre[i], 0.0), motion, (MAT, -1, model.post[i], 0.0)]
    return [f for f in sequence if not _is_identity(f)]


def _is_identity(factor):
    code, _, a, b = factor
    if code in (RX, RZ):
        return a == 1.0 and b == 0.0
    if code in (TX, TZ):
        return a == 0.0
    if code == MAT:
        return np.array_equal(a, np.eye(4))
    return False


class ChainKernel:
    """Compiled factor lists of a model; evaluates link frames, axes and Jacobians in batch."""

    def __init__(self, model):
        self.n = model.n
        self.is_revolute = np.array(model.is_revolute, dtype=bool)
        self.offsets = np.zeros(model.n)          # θ_i or d_i added to q_i before the motion
        self.joint_factors = []
        for i in range(model.n):
            factors = []
            for code, j, a, b in factors_of_joint(model, i):
                if code in (RZQ, TZQ):
                    self.offsets[j] = a
                elif code in (RX, RZ):
                    a, b = _snap(a), _snap(b)
                factors.append((code, a, b))
            self.joint_factors.append(factors)

    # ---- the kernel ---------------------------------------------------------------------
    def _run(self, Q, stop, frame_sink=None, axis_sink=None):
        """Apply joints 0..stop−1 to the identity, in place on a (4, 3, N) column store.

        Returns (store, order): column k of the result is store[order[k]]. A quarter-turn
        factor only swaps which stored array plays which column (free) and flips one sign.
        frame_sink(k, store, order) sees the result after joint k (frame {k+1});
        axis_sink(k, z, p) the joint axis and a point on it (in {B}) for joint k.
        """
        N = Q.shape[0]
        store = np.zeros((4, 3, N))
        for k in range(3):
            store[k, k] = 1.0
        cols = list(store)                    # views; cols[k] is the current column k
        buf, buf2 = np.empty((3, N)), np.empty((3, N))
        Qt = Q[:, :stop].T + self.offsets[:stop, None]
        revolute = self.is_revolute[:stop]
        C = np.cos(Qt[revolute]) if revolute.any() else None
        S = np.sin(Qt[revolute]) if revolute.any() else None
        row = np.cumsum(revolute) - 1         # joint → its row in C, S
        for k in range(stop):
            for code, a, b in self.joint_factors[k]:
                if code == RZQ or code == TZQ:
                    if axis_sink is not None:
                        axis_sink(k, cols[2], cols[3])
                    if code == RZQ:
                        _mix(cols, 0, 1, C[row[k]], S[row[k]], buf, buf2)
                    else:
                        np.multiply(cols[2], Qt[k], out=buf)
                        cols[3] += buf
                elif code == RX:
                    _mix(cols, 1, 2, a, b, buf, buf2)
                elif code == RZ:
                    _mix(cols, 0, 1, a, b, buf, buf2)
                elif code == TX:
                    np.multiply(cols[0], a, out=buf)
                    cols[3] += buf
                elif code == TZ:
                    np.multiply(cols[2], a, out=buf)
                    cols[3] += buf
                else:
                    cols = _times_constant(cols, a)
            if frame_sink is not None:
                frame_sink(k, cols)
        return cols

    @staticmethod
    def _write(out, cols):
        """Columns (3, N) → out[:, :3, :] of an (N, 4, 4) array (bottom row set by the caller)."""
        out[:, :3, :] = np.stack(cols).transpose(2, 1, 0)

    # ---- public batch algorithms ----------------------------------------------------------
    def frames(self, Q, stop):
        """(N, 4, 4): ^0_stop T for every row of Q."""
        out = _homogeneous_empty(Q.shape[0])
        for lo, hi in _chunks(Q.shape[0]):
            self._write(out[lo:hi], self._run(Q[lo:hi], stop))
        return out

    def all_frames(self, Q):
        """(N, n+1, 4, 4): every link frame ^0_i T, i = 0..n."""
        N = Q.shape[0]
        out = np.zeros((N, self.n + 1, 4, 4))
        out[:, :, 3, 3] = 1.0
        out[:, 0] = np.eye(4)
        for lo, hi in _chunks(N):
            def sink(k, cols, view=out[lo:hi]):
                self._write(view[:, k + 1], cols)
            self._run(Q[lo:hi], self.n, frame_sink=sink)
        return out

    def axes_and_frames(self, Q, stop):
        """Joint axes Ẑ (N, stop, 3), axis points P (N, stop, 3) and ^0_stop T (N, 4, 4), in {B}."""
        N = Q.shape[0]
        Z = np.empty((N, stop, 3))
        P = np.empty((N, stop, 3))
        T = _homogeneous_empty(N)
        for lo, hi in _chunks(N):
            def sink(k, z, p, lo=lo, hi=hi):
                Z[lo:hi, k] = z.T
                P[lo:hi, k] = p.T
            self._write(T[lo:hi], self._run(Q[lo:hi], stop, axis_sink=sink))
        return Z, P, T

    def jacobians(self, Q, stop, tip_offset):
        """F22 in batch: (N, 6, n) Jacobians [v; ω] in {B} of the point ^0_stop T · tip_offset.

        Joints after `stop` do not move the tip: their columns are zero.
        """
        Z, P, T = self.axes_and_frames(Q, stop)
        tip = T @ tip_offset
        J = np.zeros((Q.shape[0], 6, self.n))
        revolute = self.is_revolute[:stop]
        r = tip[:, None, :3, 3] - P                         # (N, stop, 3) axis point → tip
        lin = np.where(revolute[None, :, None], np.cross(Z, r), Z)
        J[:, :3, :stop] = lin.transpose(0, 2, 1)
        J[:, 3:, :stop] = (Z * revolute[None, :, None]).transpose(0, 2, 1)
        return J, tip


def _snap(v):
    """cos/sin of a quarter turn: entries within 1e-15 of 0 or ±1 are taken as exact."""
    if abs(v) < 1e-15:
        return 0.0
    if abs(abs(v) - 1.0) < 1e-15:
        return float(np.sign(v))
    return float(v)


def _mix(cols, i, j, c, s, buf, buf2):
    """Right-multiply by a rotation in the (i, j) plane.

    col_i ← c·col_i + s·col_j, col_j ← c·col_j − s·col_i; in place, or by swapping for a quarter turn.
    """
    if isinstance(c, float):
        if s == 0.0:
            if c == -1.0:
                np.negative(cols[i], out=cols[i])
                np.negative(cols[j], out=cols[j])
            return
        if c == 0.0:
            cols[i], cols[j] = cols[j], cols[i]
            np.negative(cols[j] if s == 1.0 else cols[i], out=cols[j] if s == 1.0 else cols[i])
            return
    x, y = cols[i], cols[j]
    np.multiply(x, s, out=buf)
    x *= c
    np.multiply(y, s, out=buf2)
    x += buf2
    y *= c
    y -= buf


def _times_constant(cols, M):
    """Right-multiply the columns by a constant 4×4 transform, skipping zeros and ±1 factors."""
    new = []
    for k in range(4):
        acc = cols[3] if k == 3 else None
        for j in range(3):
            m = M[j, k]
            if m == 0.0:
                continue
            term = cols[j] if m == 1.0 else (-cols[j] if m == -1.0 else cols[j] * m)
            acc = term if acc is None else acc + term
        new.append(np.zeros_like(cols[0]) if acc is None else acc)
    return new


def _homogeneous_empty(N):
    out = np.empty((N, 4, 4))
    out[:, 3, :3] = 0.0
    out[:, 3, 3] = 1.0
    return out


def _chunks(N):
    return [(lo, min(lo + _CHUNK, N)) for lo in range(0, N, _CHUNK)] or [(0, 0)]
