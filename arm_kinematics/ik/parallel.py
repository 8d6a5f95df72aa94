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
    """

    def __init__(self, h, p, M, reversed_chain):
        self.reversed = reversed_chain
        self.h_list = [tuple(map(float, v)) for v in h]
        P = [tuple(map(float, v)) for v in p]
        self.M = np.array(M, dtype=float)
        self.p1, self.p12, self.p23 = P[0], _sub(P[1], P[0]), _sub(P[2], P[1])
        self.p34, self.p45, self.p56 = _sub(P[3], P[2]), _sub(P[4], P[3]), _sub(P[5], P[4])
        self.p6N = _sub(tuple(self.M[:3, 3]), P[5])
        self.RM = self.M[:3, :3]
        h1, h2, h3, h4, h5, h6 = self.h_list
        self.h = h2
        self.sigma3, self.sigma4 = math.copysign(1.0, _dot(h3, h2)), math.copysign(1.0, _dot(h4, h2))
        self.e1 = _harmonic_of_vector(h1, h2)               # vᵀ R_1 h = v·(e_a c1 + e_b s1 + e_c)
        a5, b5, c5 = _harmonic(h5, h2, self.p56)            # hᵀ R_5 p_56
        a5r, b5r, c5r = _harmonic(h5, h2, h6)               # hᵀ R_5 h_6
        self.d_position = _dot(h2, self.p12) + _dot(h2, self.p23) + _dot(h2, self.p34) + _dot(h2, self.p45)
        self.c5 = (c5, c5r)
        B = np.array([[-a5, -b5], [-a5r, -b5r]])
        U, sigma, Vt = np.linalg.svd(B)
        self.rank = 2 if sigma[1] > RANK_TOLERANCE * sigma[0] else (1 if sigma[0] > RANK_TOLERANCE else 0)
        self.B = B
        self.u_null, self.u_other = tuple(U[:, 1]), tuple(U[:, 0])
        self.B_other = tuple(U[:, 0] @ B)                    # uᵀ B for the row that keeps x_5
        self.B_inverse = np.linalg.inv(B) if self.rank == 2 else None
        x = _cross(h2, (1.0, 0.0, 0.0))
        if _dot(x, x) < 1e-6:
            x = _cross(h2, (0.0, 1.0, 0.0))
        norm = math.sqrt(_dot(x, x))
        self.x_perp = (x[0] / norm, x[1] / norm, x[2] / norm)  # a direction ⟂ h, for q_2 + q_3 + q_4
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
        R06 = (Rg @ self.RM.T).tolist()                       # R_1 … R_6
        p = tuple(pg.tolist())
        h1, h, h3, h4, h5, h6 = self.h_list
        r6 = _matvec(R06, self.p6N)
        p16 = (p[0] - self.p1[0] - r6[0], p[1] - self.p1[1] - r6[1], p[2] - self.p1[2] - r6[2])
        out = []
        for q1, q5 in self._q1_q5(p16, _matvec(R06, h6)):
            c1, s1, c5, s5 = math.cos(q1), math.sin(q1), math.cos(q5), math.sin(q5)
            R1h = _rotate(h1, c1, s1, h)
            q6 = _sp1(h6, _tmatvec(R06, R1h), _rotate(h5, c5, -s5, h), seed[5])
            c6, s6 = math.cos(q6), math.sin(q6)
            # R_234 x = R_1ᵀ R_06 R_6ᵀ R_5ᵀ x for x ⟂ h: its angle about h is q_2 + σ3 q_3 + σ4 q_4
            y = _rotate(h5, c5, -s5, self.x_perp)
            y = _matvec(R06, _rotate(h6, c6, -s6, y))
            y = _rotate(h1, c1, -s1, y)
            phi234 = math.atan2(_dot(h, _cross(self.x_perp, y)), _dot(self.x_perp, y))
            c234, s234 = math.cos(phi234), math.sin(phi234)
            tail = _rotate(h, c234, s234, _sub(self.p45, (0.0, 0.0, 0.0)))
            tail56 = _rotate(h, c234, s234, _rotate(h5, c5, s5, self.p56))
            local = _rotate(h1, c1, -s1, p16)
            delta = (local[0] - self.p12[0] - tail[0] - tail56[0],
                     local[1] - self.p12[1] - tail[1] - tail56[1],
                     local[2] - self.p12[2] - tail[2] - tail56[2])
            for q2, q3 in self._planar(delta, seed):
                q4 = self.sigma4 * (phi234 - q2 - self.sigma3 * q3)
                q = [q1, q2, q3, q4, q5, q6]
                out.append([-v for v in reversed(q)] if self.reversed else q)
        return out

    def _planar(self, delta, seed):
        """Subproblems 3 and 1: R_2 (p_23 + R_3 p_34) = δ about h → (q_2, q_3) pairs."""
        h, p23, p34 = self.h, self.p23, self.p34

        def perp(v):
            a = _dot(h, v)
            return (v[0] - a * h[0], v[1] - a * h[1], v[2] - a * h[2])

        a, b, d = perp(p23), perp(p34), perp(delta)
        # 2 aᵀ rot(h, φ) b = |d|² − |a|² − |b|², φ = σ3 q_3
        A, B, C = _harmonic(h, a, b)
        K = 0.5 * (_dot(d, d) - _dot(a, a) - _dot(b, b)) - C
        out = []
        for phi3 in _cos_sin_solutions(A, B, K):
            v = _sub(a, (0.0, 0.0, 0.0))
            rb = _rotate(h, math.cos(phi3), math.sin(phi3), b)
            v = (v[0] + rb[0], v[1] + rb[1], v[2] + rb[2])
            out.append((_sp1(h, v, d, seed[1]), self.sigma3 * phi3))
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
