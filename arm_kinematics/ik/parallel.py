"""Closed-form IK of 6R arms with three consecutive parallel axes (the UR family), F16 by subproblems.

Subproblem decomposition (Paden–Kahan; Elias & Wen's IK-Geo, Ostermeier's EAIK) in the
product-of-exponentials form of the model at q = 0: joint i turns about the unit axis h_i
through the point p_i (both in {B}), {N} sits at M, and

    R_06 = R_1 … R_6,   p = p_1 + R_1 p_12 + R_1 R_2 p_23 + … + R_1 … R_6 p_6N,   R_i = rot(h_i, q_i).

With h_2 ∥ h_3 ∥ h_4 (= ±h) the product R_2 R_3 R_4 turns about h, so hᵀ R_2 R_3 R_4 = hᵀ and
two scalar equations in q_1 and q_5 alone remain (p_16 = p − p_1 − R_06 p_6N):

    hᵀ R_1ᵀ p_16   − hᵀ R_5 p_56 = hᵀ (p_12 + p_23 + p_34 + p_45)      (position)
    hᵀ R_1ᵀ R_06 h_6 − hᵀ R_5 h_6 = 0                                  (orientation)

Each side is a cos q + b sin q + c (Rodrigues), so with x_i = (cos q_i, sin q_i) the pair reads
A x_1 + B x_5 = r, where B holds only constants of the model. If B has rank 1 (the UR arms: the
4-5-6 offsets make hᵀ R_5 p_56 constant), a row combination without x_5 gives q_1 by
subproblem 4 (two solutions), then q_5 by subproblem 4 (two); if B is invertible,
‖B⁻¹(r − A x_1)‖ = 1 is a quartic in tan(q_1/2) (subproblem 6). Then q_6 by subproblem 1
(R_6 R_06ᵀ R_1 h = R_5ᵀ h), q_2 + q_3 + q_4 from R_2 R_3 R_4 = R_1ᵀ R_06 R_6ᵀ R_5ᵀ, and the planar
remainder R_2 (p_23 + R_3 p_34) = R_1ᵀ p_16 − p_12 − R_234 (p_45 + R_5 p_56) by subproblem 3 (q_3,
two solutions) and subproblem 1 (q_2): up to 8 solutions. An arm with axes 3, 4, 5 parallel is
solved as the chain read backwards (T⁻¹, axes R_Mᵀ h_i through M⁻¹ p_i, q → −q), where they are
axes 2, 3, 4. Pure Python floats: at this size a numpy call costs more than the arithmetic.

This is the textbook formulation. solve_ik runs its compiled port
(arm_kinematics/_native/analytic_ik_parallel.hpp, built from this solver's constants by
:mod:`arm_kinematics.ik.native`) unless the kernel is not built; the tests compare the two
(test/kinematics/test_ik_native.py).
"""
import math

import numpy as np

from arm_kinematics.ik.pieper import _cos_sin_solutions, _polish_real_roots

PARALLEL_TOLERANCE = 1e-9     # |h_i × h_j| below this: parallel axes
RANK_TOLERANCE = 1e-9         # σ_min / σ_max of B below this: rank 1
SINGULAR = 1e-18              # squared length below which a projection is undefined (singular)


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _rotate(k, c, s, v):
    """rot(k, q) v for a unit axis k and c = cos q, s = sin q (Rodrigues)."""
    kx, ky, kz = k
    w = (kx * v[0] + ky * v[1] + kz * v[2]) * (1.0 - c)
    return (v[0] * c + (ky * v[2] - kz * v[1]) * s + kx * w,
            v[1] * c + (kz * v[0] - kx * v[2]) * s + ky * w,
            v[2] * c + (kx * v[1] - ky * v[0]) * s + kz * w)


def _matvec(R, v):
    return (R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2],
            R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
            R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2])


def _tmatvec(R, v):
    return (R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2])


def _harmonic(k, fixed, w):
    """(a, b, c) with fixedᵀ rot(k, q) w = a cos q + b sin q + c."""
    along = _dot(k, fixed) * _dot(k, w)
    return _dot(fixed, w) - along, _dot(fixed, _cross(k, w)), along


def _harmonic_of_vector(k, fixed):
    """Constant vectors (e_a, e_b, e_c) with vᵀ rot(k, q) fixed = vᵀ(e_a cos q + e_b sin q + e_c)."""
    kf = _dot(k, fixed)
    e_c = (k[0] * kf, k[1] * kf, k[2] * kf)
    return _sub(fixed, e_c), _cross(k, fixed), e_c


def _sp1(k, p, q, fallback):
    """Subproblem 1: the angle that turns p onto q about k (fallback when p ⟂ k vanishes)."""
    kp, kq = _dot(k, p), _dot(k, q)
    pp = (p[0] - kp * k[0], p[1] - kp * k[1], p[2] - kp * k[2])
    qq = (q[0] - kq * k[0], q[1] - kq * k[1], q[2] - kq * k[2])
    if _dot(pp, pp) < SINGULAR or _dot(qq, qq) < SINGULAR:
        return fallback
    return math.atan2(_dot(k, _cross(pp, qq)), _dot(pp, qq))


class ParallelAxesSolver:
    """Every closed-form solution of a 6R arm with axes 2, 3, 4 (or 3, 4, 5) parallel.

    Build with :func:`parallel_axes_solver`; :meth:`solve` takes ^B_N T and returns lists of
    joint values (not yet wrapped into the limits nor FK-checked: the caller does both).
    Everything is stored in the "h frame", {B} turned so that h = ẑ: joint angles do not depend
    on the coordinates, and there a rotation about h is a plane rotation of (x, y) and the
    subproblems about h are two-dimensional.
    """

    def __init__(self, h, p, M, reversed_chain):
        self.reversed = reversed_chain
        h2 = np.asarray(h[1], float)
        x = np.cross(h2, [1.0, 0.0, 0.0])
        if x @ x < 1e-6:
            x = np.cross(h2, [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        C = np.array([x, np.cross(h2, x), h2])          # rows: the h frame's axes in {B}
        M = np.asarray(M, float)
        self.C, self.RM_C = C, M[:3, :3].T @ C.T         # R_06' = C R_goal R_Mᵀ Cᵀ
        to_h = [tuple((C @ np.asarray(v, float)).tolist()) for v in h]
        P = [tuple((C @ np.asarray(v, float)).tolist()) for v in p]
        p_N = tuple((C @ M[:3, 3]).tolist())
        self.h_list = to_h
        self.p1, self.p12, self.p23 = P[0], _sub(P[1], P[0]), _sub(P[2], P[1])
        self.p34, self.p45, self.p56 = _sub(P[3], P[2]), _sub(P[4], P[3]), _sub(P[5], P[4])
        self.p6N = _sub(p_N, P[5])
        h1, z, h3, h4, h5, h6 = to_h
        self.h = z
        self.sigma3, self.sigma4 = math.copysign(1.0, h3[2]), math.copysign(1.0, h4[2])
        self.e1 = _harmonic_of_vector(h1, z)                # vᵀ R_1 h = v·(e_a c1 + e_b s1 + e_c)
        a5, b5, c5 = _harmonic(h5, z, self.p56)             # hᵀ R_5 p_56
        a5r, b5r, c5r = _harmonic(h5, z, h6)                # hᵀ R_5 h_6
        self.d_position = self.p12[2] + self.p23[2] + self.p34[2] + self.p45[2]
        self.c5 = (c5, c5r)
        B = np.array([[-a5, -b5], [-a5r, -b5r]])
        U, sigma, _ = np.linalg.svd(B)
        self.rank = 2 if sigma[1] > RANK_TOLERANCE * sigma[0] else (1 if sigma[0] > RANK_TOLERANCE else 0)
        self.u_null, self.u_other = tuple(U[:, 1]), tuple(U[:, 0])
        self.B_other = tuple(U[:, 0] @ B)                    # uᵀ B for the row that keeps x_5
        self.B_inverse = np.linalg.inv(B) if self.rank == 2 else None
        # subproblem 3 in the plane: 2 a·rot(φ) b = |d|² − |a|² − |b|², a = p_23, b = p_34 (x, y)
        (ax, ay, _), (bx, by, _) = self.p23, self.p34
        self.sp3 = (ax * bx + ay * by, ay * bx - ax * by, 0.5 * (ax * ax + ay * ay + bx * bx + by * by))
        self.case = "parallel axes 3-4-5 (reversed)" if reversed_chain else "parallel axes 2-3-4"

    # ---- q_1, q_5 ---------------------------------------------------------------------------
    def _q1_q5(self, v_position, v_rotation):
        ea, eb, ec = self.e1
        A = ((_dot(v_position, ea), _dot(v_position, eb)), (_dot(v_rotation, ea), _dot(v_rotation, eb)))
        r = (self.d_position + self.c5[0] - _dot(v_position, ec), self.c5[1] - _dot(v_rotation, ec))
        out = []
        if self.rank == 1:
            u, w = self.u_null, self.u_other
            alpha = u[0] * A[0][0] + u[1] * A[1][0]
            beta = u[0] * A[0][1] + u[1] * A[1][1]
            gamma = u[0] * r[0] + u[1] * r[1]
            m, n = self.B_other
            for q1 in _cos_sin_solutions(alpha, beta, gamma):
                c1, s1 = math.cos(q1), math.sin(q1)
                g = (w[0] * (r[0] - A[0][0] * c1 - A[0][1] * s1)
                     + w[1] * (r[1] - A[1][0] * c1 - A[1][1] * s1))
                out.extend((q1, q5) for q5 in _cos_sin_solutions(m, n, g))
            return out
        # rank 2: x_5 = Bi (r − A x_1), |x_5|² = 1 → x_1ᵀ P x_1 − 2 fᵀ x_1 + (rᵀ G r − 1) = 0
        Bi = self.B_inverse
        An = np.array(A)
        G = Bi.T @ Bi
        P = An.T @ G @ An
        f = An.T @ G @ np.array(r)
        k = float(np.array(r) @ G @ np.array(r)) - 1.0
        # c = (1 − t²)/(1 + t²), s = 2t/(1 + t²), times (1 + t²)²
        poly = np.array([P[0, 0] + 2.0 * f[0] + k,
                         -4.0 * P[0, 1] - 4.0 * f[1],
                         -2.0 * P[0, 0] + 4.0 * P[1, 1] + 2.0 * k,
                         4.0 * P[0, 1] - 4.0 * f[1],
                         P[0, 0] - 2.0 * f[0] + k])
        q1s = [2.0 * math.atan(t) for t in _polish_real_roots(poly, np.roots(poly))]
        if abs(P[0, 0] + 2.0 * f[0] + k) < 1e-12:      # the t⁴ term vanished: q_1 = π is a root
            q1s.append(math.pi)
        for q1 in q1s:
            x1 = np.array([math.cos(q1), math.sin(q1)])
            x5 = Bi @ (np.array(r) - An @ x1)
            out.append((q1, math.atan2(x5[1], x5[0])))
        return out

    # ---- the rest ------------------------------------------------------------------------------
    def solve(self, B_N_T, seed):
        """F16. All solutions (lists of 6 joint values) placing {N} at B_N_T."""
        T = np.asarray(B_N_T, dtype=float)
        if self.reversed:
            seed = [-s for s in reversed(seed)]
            Rg, pg = T[:3, :3].T, -(T[:3, :3].T @ T[:3, 3])
        else:
            Rg, pg = T[:3, :3], T[:3, 3]
        C = self.C
        R06 = (C @ Rg @ self.RM_C).tolist()                   # R_1 … R_6 in the h frame
        p = (C @ pg).tolist()
        h1, _, _, _, h5, h6 = self.h_list
        r6 = _matvec(R06, self.p6N)
        p16 = (p[0] - self.p1[0] - r6[0], p[1] - self.p1[1] - r6[1], p[2] - self.p1[2] - r6[2])
        p12, p45, p56 = self.p12, self.p45, self.p56
        out, first = [], {}
        for q1, q5 in self._q1_q5(p16, _matvec(R06, h6)):
            shared = first.get(q1)
            if shared is None:                 # what depends on q_1 only (two q_5 share a q_1)
                c1, s1 = math.cos(q1), math.sin(q1)
                shared = first[q1] = (c1, s1, _tmatvec(R06, _rotate(h1, c1, s1, (0.0, 0.0, 1.0))),
                                      _rotate(h1, c1, -s1, p16))
            c1, s1, R06t_R1h, local = shared
            c5, s5 = math.cos(q5), math.sin(q5)
            q6 = _sp1(h6, R06t_R1h, _rotate(h5, c5, -s5, (0.0, 0.0, 1.0)), seed[5])
            c6, s6 = math.cos(q6), math.sin(q6)
            # R_234 = R_1ᵀ R_06 R_6ᵀ R_5ᵀ turns about z by q_2 + σ3 q_3 + σ4 q_4: its first column
            y = _rotate(h6, c6, -s6, _rotate(h5, c5, -s5, (1.0, 0.0, 0.0)))
            y = _rotate(h1, c1, -s1, _matvec(R06, y))
            phi234 = math.atan2(y[1], y[0])
            c234, s234 = math.cos(phi234), math.sin(phi234)
            t = _rotate(h5, c5, s5, p56)
            tx, ty = p45[0] + t[0], p45[1] + t[1]
            dx = local[0] - p12[0] - (c234 * tx - s234 * ty)
            dy = local[1] - p12[1] - (s234 * tx + c234 * ty)
            for q2, q3 in self._planar(dx, dy, seed):
                q4 = self.sigma4 * (phi234 - q2 - self.sigma3 * q3)
                q = [q1, q2, q3, q4, q5, q6]
                out.append([-v for v in reversed(q)] if self.reversed else q)
        return out

    def _planar(self, dx, dy, seed):
        """Subproblems 3 and 1 in the plane ⟂ h: rot(q_2) (p_23 + rot(φ_3) p_34) = (dx, dy)."""
        A, B, half_sum = self.sp3
        (ax, ay, _), (bx, by, _) = self.p23, self.p34
        out = []
        for phi3 in _cos_sin_solutions(A, B, 0.5 * (dx * dx + dy * dy) - half_sum):
            c, s = math.cos(phi3), math.sin(phi3)
            vx, vy = ax + c * bx - s * by, ay + s * bx + c * by
            if vx * vx + vy * vy < SINGULAR or dx * dx + dy * dy < SINGULAR:
                q2 = seed[1]                                     # the wrist point on axis 2
            else:
                q2 = math.atan2(vx * dy - vy * dx, vx * dx + vy * dy)
            out.append((q2, self.sigma3 * phi3))
        return out


def _poe(model):
    """(axes h_i, points p_i, M = ^B_N T(0)) of the model at q = 0, in {B}."""
    frames = model.link_frames_dh_product(np.zeros(model.n))
    axes = [frames[i] @ model.pre[i] for i in range(model.n)]
    return [A[:3, 2] for A in axes], [A[:3, 3] for A in axes], frames[model.n]


def _parallel(a, b):
    return float(np.linalg.norm(np.cross(a, b))) <= PARALLEL_TOLERANCE


def parallel_axes_solver(model):
    """(ParallelAxesSolver, None) when `model` is a 6R arm with axes 2, 3, 4 or 3, 4, 5 parallel.

    >>> from arm_kinematics import RobotModel
    >>> m = RobotModel.from_yaml("config/robots/ur5.yaml")
    >>> s, _ = parallel_axes_solver(m)
    >>> s.case, s.rank, len(s.solve(m.fk([0.1, -0.5, -1.0, 0.3, 0.6, 0.2], "wrist"), [0.0] * 6))
    ('parallel axes 2-3-4', 1, 8)
    """
    if model.n != 6 or not all(model.is_revolute):
        return None, "subproblem decomposition here needs six revolute joints"
    h, p, M = _poe(model)
    if all(_parallel(h[1], h[i]) for i in (2, 3)) and not _parallel(h[1], h[4]):
        solver = ParallelAxesSolver(h, p, M, False)
    elif all(_parallel(h[2], h[i]) for i in (3, 4)) and not _parallel(h[2], h[1]):
        Mi = np.linalg.inv(M)          # the chain backwards: axes R_Mᵀ h_i through M⁻¹ p_i, q → −q
        hr = [Mi[:3, :3] @ v for v in reversed(h)]
        pr = [Mi[:3, :3] @ v + Mi[:3, 3] for v in reversed(p)]
        solver = ParallelAxesSolver(hr, pr, Mi, True)
    else:
        return None, "no three consecutive parallel axes (2-3-4 or 3-4-5)"
    if solver.rank == 0 or _parallel(solver.h_list[0], solver.h):
        return None, "the parallel axes leave joints 1 and 5 undetermined (four parallel axes)"
    return solver, None
